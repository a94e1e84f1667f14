# examples/capture: a libcamera-style application on camsim's frame interface.
add_executable(camsim_capture capture.cpp)
target_link_libraries(camsim_capture PRIVATE camsim_sim CLI11::CLI11 fmt::fmt opencv_core opencv_imgcodecs)
# examples/render_frame: one frame rendered and exposed in memory through the library.
add_executable(camsim_render_frame render_frame.cpp)
target_link_libraries(camsim_render_frame PRIVATE camsim_sim opencv_core opencv_imgcodecs)
