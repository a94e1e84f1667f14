# The Python module `camsim` (pybind11), built for Debian's /usr/bin/python3 (the one with numpy
# and OpenCV), into <build>/python so that PYTHONPATH=<build>/python imports it. Its pytest
# suite (python/tests) runs under ctest.
set(PYBIND11_FINDPYTHON ON)
find_package(pybind11 CONFIG REQUIRED)
pybind11_add_module(camsim_python MODULE camsim_module.cpp frame_interface.cpp)
set_target_properties(camsim_python PROPERTIES OUTPUT_NAME camsim LIBRARY_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/python)
target_link_libraries(camsim_python PRIVATE camsim_sim)
# pybind11 hides the module's symbols; its headers warn under our -Wpedantic otherwise.
target_compile_options(camsim_python PRIVATE -Wno-pedantic)

if(CAMSIM_BUILD_TESTS)
  add_test(NAME python.pytest
           COMMAND ${Python_EXECUTABLE} -m pytest -q -p no:cacheprovider ${CMAKE_CURRENT_SOURCE_DIR}/tests)
  set_tests_properties(python.pytest PROPERTIES
    ENVIRONMENT "PYTHONPATH=${CMAKE_BINARY_DIR}/python;CAMSIM_EXE=$<TARGET_FILE:camsim>;CAMSIM_SOURCE_DIR=${CMAKE_SOURCE_DIR}"
    TIMEOUT 600)
endif()
