# Hostile input, end to end through the camsim command: tests/hostile/test_hostile.cpp.
# camsim_exr_forge writes the damaged EXR files some cases feed to `camsim expose`.
add_executable(camsim_exr_forge exr_forge.cpp)
target_link_libraries(camsim_exr_forge PRIVATE OpenEXR::OpenEXR)
add_executable(camsim_hostile_tests test_hostile.cpp cases_output.cpp cases_file.cpp cases_sweep.cpp cases_overflow.cpp)
target_link_libraries(camsim_hostile_tests PRIVATE GTest::gtest_main)
target_compile_definitions(camsim_hostile_tests PRIVATE CAMSIM_EXE="$<TARGET_FILE:camsim>"
  CAMSIM_EXR_FORGE="$<TARGET_FILE:camsim_exr_forge>" $<$<BOOL:${CAMSIM_SANITIZE}>:CAMSIM_SANITIZE=1>)
add_dependencies(camsim_hostile_tests camsim camsim_exr_forge)
gtest_discover_tests(camsim_hostile_tests DISCOVERY_TIMEOUT 60)
