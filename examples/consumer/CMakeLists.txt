# The examples built as an application outside camsim's tree would build them: against the
# installed package. scripts/check-install configures this with CMAKE_PREFIX_PATH=<prefix>.
cmake_minimum_required(VERSION 3.25)
project(camsim_consumer LANGUAGES CXX)
set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)

find_package(camsim 0.1 REQUIRED)
find_package(CLI11 REQUIRED)
find_package(fmt REQUIRED)
find_package(OpenCV 4 REQUIRED COMPONENTS core imgcodecs)

add_executable(capture ../capture.cpp)
target_link_libraries(capture PRIVATE camsim::camsim CLI11::CLI11 fmt::fmt opencv_core opencv_imgcodecs)
add_executable(simple_cam ../simple_cam.cpp)
target_link_libraries(simple_cam PRIVATE camsim::camsim)
add_executable(render_frame ../render_frame.cpp)
target_link_libraries(render_frame PRIVATE camsim::camsim opencv_core opencv_imgcodecs)
