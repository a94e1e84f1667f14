# Hostile input, end to end through the camsim command: tests/hostile/test_hostile.cpp.
add_executable(camsim_hostile_tests test_hostile.cpp cases_output.cpp cases_file.cpp cases_sweep.cpp cases_overflow.cpp)
target_link_libraries(camsim_hostile_tests PRIVATE GTest::gtest_main)
target_compile_definitions(camsim_hostile_tests PRIVATE CAMSIM_EXE="$<TARGET_FILE:camsim>"
  $<$<BOOL:${CAMSIM_SANITIZE}>:CAMSIM_SANITIZE=1>)
add_dependencies(camsim_hostile_tests camsim)
gtest_discover_tests(camsim_hostile_tests DISCOVERY_TIMEOUT 60)
