find_package(GTest REQUIRED)
include(GoogleTest)

add_executable(camsim_tests
  test_bad_input.cpp
  test_brdf.cpp
  test_calibration.cpp
  test_camera.cpp
  test_characterize.cpp
  test_cli.cpp
  test_config.cpp
  test_converge.cpp
  test_determinism.cpp
  test_diffraction.cpp
  test_distortion.cpp
  test_environment_map.cpp
  test_sky.cpp
  test_sobol.cpp
  test_cpus.cpp
  test_frame_interface.cpp
  test_layers.cpp
  test_light_selection.cpp
  test_light_units.cpp
  test_microfacet.cpp
  test_docs.cpp
  test_furnace.cpp
  test_gltf.cpp
  test_outputs.cpp
  test_pbr_render.cpp
  test_media.cpp
  test_media_vdb.cpp
  test_normal.cpp
  test_poisson.cpp
  test_radiometry.cpp
  test_raw_files.cpp
  test_rig.cpp
  test_scale.cpp
  test_sensor.cpp
  test_nir.cpp
  test_sensor_pipeline.cpp
  test_sequence.cpp
  test_sfr.cpp
  test_shadow_packets.cpp
  test_spectrum.cpp
  test_sweep.cpp
  test_textures.cpp
  test_thin_lens.cpp
)
target_link_libraries(camsim_tests PRIVATE camsim_sim ${OPENVDB_LIBRARY} Imath::Imath GTest::gtest_main fmt::fmt opencv_core opencv_imgcodecs opencv_imgproc opencv_calib3d opencv_features2d ZLIB::ZLIB)
target_compile_definitions(camsim_tests PRIVATE CAMSIM_SOURCE_DIR="${CMAKE_SOURCE_DIR}")
# The executables' paths (which name the build folder) go only to the files that run them, and
# libcamera only to the frame-interface test, so the other files are the same in every build.
set(CAMSIM_RUNS_EXECUTABLES test_bad_input.cpp test_characterize.cpp test_cli.cpp test_config.cpp test_cpus.cpp test_docs.cpp
    test_frame_interface.cpp test_sensor_pipeline.cpp test_sequence.cpp test_sfr.cpp test_sweep.cpp)
set_property(SOURCE ${CAMSIM_RUNS_EXECUTABLES} APPEND PROPERTY COMPILE_DEFINITIONS
  CAMSIM_EXE="$<TARGET_FILE:camsim>" CAMSIM_CAPTURE_EXE="$<TARGET_FILE:camsim_capture>")
set_property(SOURCE test_frame_interface.cpp APPEND PROPERTY COMPILE_DEFINITIONS
  CAMSIM_SIMPLE_CAM_EXE="$<TARGET_FILE:camsim_simple_cam>")
add_dependencies(camsim_tests camsim_simple_cam)
if(CAMSIM_HAVE_LIBCAMERA)
  set_property(SOURCE test_frame_interface.cpp APPEND PROPERTY COMPILE_DEFINITIONS
    CAMSIM_SIMPLE_CAM_LIBCAMERA_EXE="$<TARGET_FILE:camsim_simple_cam_libcamera>")
  add_dependencies(camsim_tests camsim_simple_cam_libcamera)
  set_property(SOURCE test_frame_interface.cpp APPEND PROPERTY COMPILE_DEFINITIONS CAMSIM_HAVE_LIBCAMERA=1)
  set_property(SOURCE test_frame_interface.cpp APPEND PROPERTY INCLUDE_DIRECTORIES "${CAMSIM_LIBCAMERA_INCLUDES}")
endif()
add_dependencies(camsim_tests camsim camsim_capture)
gtest_discover_tests(camsim_tests DISCOVERY_TIMEOUT 60)
add_subdirectory(stability)
add_subdirectory(hostile)
