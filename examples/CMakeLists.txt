# examples/capture: a libcamera-style application on camsim's frame interface.
add_executable(camsim_capture capture.cpp)
target_link_libraries(camsim_capture PRIVATE camsim_sim CLI11::CLI11 fmt::fmt opencv_core opencv_imgcodecs)
# examples/render_frame: one frame rendered and exposed in memory through the library.
add_executable(camsim_render_frame render_frame.cpp)
target_link_libraries(camsim_render_frame PRIVATE camsim_sim opencv_core opencv_imgcodecs)
# examples/simple_cam: a libcamera app in simple-cam's style, built against camsim and, when
# libcamera is found, unchanged against libcamera too (only the include and namespace differ).
add_executable(camsim_simple_cam simple_cam.cpp)
target_link_libraries(camsim_simple_cam PRIVATE camsim_sim)
if(CAMSIM_HAVE_LIBCAMERA)
  add_executable(camsim_simple_cam_libcamera simple_cam.cpp)
  target_compile_definitions(camsim_simple_cam_libcamera PRIVATE SIMPLE_CAM_LIBCAMERA)
  target_include_directories(camsim_simple_cam_libcamera SYSTEM PRIVATE ${CAMSIM_LIBCAMERA_INCLUDES})
  target_link_libraries(camsim_simple_cam_libcamera PRIVATE PkgConfig::LIBCAMERA)
endif()
