cmake_minimum_required(VERSION 3.25)
project(camsim VERSION 0.1.0 LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
# The static libraries also link into the Python module, a shared object. Position-independent
# code without semantic interposition inlines as the executable's code did.
set(CMAKE_POSITION_INDEPENDENT_CODE ON)
if(CMAKE_CXX_COMPILER_ID STREQUAL "GNU" OR CMAKE_CXX_COMPILER_ID MATCHES "Clang")
  add_compile_options(-fno-semantic-interposition)
endif()
# Debian's python3 (with numpy, OpenCV, pytest), not the one first on PATH.
if(NOT Python_EXECUTABLE AND EXISTS /usr/bin/python3)
  set(Python_EXECUTABLE /usr/bin/python3)
endif()
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE Release)
endif()

option(CAMSIM_WERROR "Treat warnings as errors" ON)
option(CAMSIM_BUILD_TESTS "Build the GoogleTest suites" ON)
option(CAMSIM_BUILD_BENCH "Build the benchmarks" ON)
option(CAMSIM_SANITIZE "Build with AddressSanitizer and UndefinedBehaviorSanitizer" OFF)
option(CAMSIM_FUZZ "Build the libFuzzer config fuzzer (fuzz/; needs clang)" OFF)
option(CAMSIM_WITH_PYTHON "Build the Python module (pybind11, for /usr/bin/python3)" ON)
option(CAMSIM_WITH_LIBCAMERA "Build the real-device backend of the frame interface with libcamera (if pkg-config finds it)" ON)
# camsim is built where it runs (scripts/install-deps + cmake), so by default it uses the
# machine's vector units; set CAMSIM_MARCH to "" (or x86-64) for a portable binary.
set(CAMSIM_MARCH "native" CACHE STRING "Value for -march (empty: compiler default)")

# ccache when present; the build works without it. Paths under the source tree are hashed
# relative to the build folder (CCACHE_BASEDIR), so build folders side by side share results.
find_program(CCACHE_PROGRAM ccache)
if(CCACHE_PROGRAM)
  set(CMAKE_CXX_COMPILER_LAUNCHER ${CMAKE_COMMAND} -E env CCACHE_BASEDIR=${CMAKE_SOURCE_DIR} ${CCACHE_PROGRAM})
endif()

find_package(embree 3 REQUIRED)
find_package(TBB REQUIRED)
find_package(OpenCV 4 REQUIRED COMPONENTS core imgproc imgcodecs)
find_package(OpenEXR 3 REQUIRED)
find_package(glm REQUIRED)
find_package(yaml-cpp REQUIRED)
find_package(nlohmann_json 3 REQUIRED)
find_package(CLI11 REQUIRED)
find_package(fmt REQUIRED)
find_package(spdlog REQUIRED)
find_package(tinyobjloader REQUIRED)
find_package(TinyGLTF REQUIRED)  # Debian's libtinygltf-dev: glTF 2.0 assets
find_package(TIFF REQUIRED)
find_package(ZLIB REQUIRED)
find_path(RANDOM123_INCLUDE_DIR Random123/philox.h REQUIRED)
# OpenVDB (Debian's libopenvdb-dev) for heterogeneous media: its CMake module wants Boost
# components Debian splits off, so the header and library are found directly. Only
# scene/vdb_grid.cpp (and the test that writes grids) include it: its headers are heavy.
find_path(OPENVDB_INCLUDE_DIR openvdb/openvdb.h REQUIRED)
find_library(OPENVDB_LIBRARY openvdb REQUIRED)
set(CAMSIM_HAVE_LIBCAMERA OFF)
if(CAMSIM_WITH_LIBCAMERA)
  find_package(PkgConfig)
  if(PkgConfig_FOUND)
    pkg_check_modules(LIBCAMERA IMPORTED_TARGET libcamera)
  endif()
  if(LIBCAMERA_FOUND)
    set(CAMSIM_HAVE_LIBCAMERA ON)
    message(STATUS "camsim: frame interface with libcamera ${LIBCAMERA_VERSION}")
  else()
    message(STATUS "camsim: libcamera not found; the frame interface's real-device backend is left out")
  endif()
endif()

# -Wno-restrict: GCC 12 reports false positives in std::string concatenation (GCC bug 105329).
add_compile_options(-Wall -Wextra -Wpedantic -Wno-missing-field-initializers)
if(CMAKE_CXX_COMPILER_ID STREQUAL "GNU")
  add_compile_options(-Wno-restrict)
endif()
# camsim never reads errno from maths functions; without it sqrt vectorises.
add_compile_options(-fno-math-errno)
if(CAMSIM_MARCH)
  add_compile_options(-march=${CAMSIM_MARCH})
endif()
if(CAMSIM_WERROR)
  add_compile_options(-Werror)
endif()
if(CAMSIM_SANITIZE)
  # Every error is fatal, so ctest sees it; -O1 keeps the suite fast enough for CI.
  # GCC 12 reports false -Wmaybe-uninitialized under the sanitizers (GCC bug 105562).
  add_compile_options(-fsanitize=address,undefined -fno-sanitize-recover=all -fno-omit-frame-pointer -O1 -g
                      -Wno-maybe-uninitialized)
  add_link_options(-fsanitize=address,undefined -fno-sanitize-recover=all)
endif()
if(CAMSIM_FUZZ)
  if(NOT CMAKE_CXX_COMPILER_ID MATCHES "Clang")
    message(FATAL_ERROR "CAMSIM_FUZZ needs clang (CXX=clang++)")
  endif()
  # Everything instrumented for coverage and checked by ASan and UBSan; fuzz_config adds libFuzzer's main.
  add_compile_options(-fsanitize=fuzzer-no-link,address,undefined -fno-sanitize-recover=all -fno-omit-frame-pointer -g)
  add_link_options(-fsanitize=address,undefined)
endif()

# The built-in default scene: configs/default.yaml embedded as a string literal.
set(CAMSIM_DEFAULT_YAML ${CMAKE_SOURCE_DIR}/configs/default.yaml)
set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS ${CAMSIM_DEFAULT_YAML})
file(READ ${CAMSIM_DEFAULT_YAML} CAMSIM_DEFAULT_YAML_TEXT)
configure_file(cmake/default_config.cpp.in ${CMAKE_BINARY_DIR}/generated/default_config.cpp @ONLY)
configure_file(cmake/version.h.in ${CMAKE_BINARY_DIR}/generated/version.h @ONLY)

add_subdirectory(core)
add_subdirectory(scene)
add_subdirectory(optics)
add_subdirectory(sensor)
add_subdirectory(render)
add_subdirectory(sim)

include(cmake/layers.cmake)
include(cmake/install.cmake)

add_subdirectory(examples)
if(CAMSIM_FUZZ)
  add_subdirectory(fuzz)
endif()

if(CAMSIM_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
# The Python module: not under the sanitizers (the interpreter would need their runtime preloaded).
if(CAMSIM_WITH_PYTHON AND NOT CAMSIM_SANITIZE AND NOT CAMSIM_FUZZ)
  add_subdirectory(python)
endif()
if(CAMSIM_BUILD_BENCH)
  add_subdirectory(bench)
endif()
