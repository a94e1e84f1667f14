# The fuzzers: only with clang and CAMSIM_FUZZ=ON (see scripts/fuzz). One per input format:
# the config, the OBJ mesh, the EXR input of expose, the sweep file.
foreach(target fuzz_config fuzz_obj fuzz_exr fuzz_sweep)
  add_executable(${target} ${target}.cpp)
  target_link_libraries(${target} PRIVATE camsim_sim)
  target_link_options(${target} PRIVATE -fsanitize=fuzzer)
endforeach()
