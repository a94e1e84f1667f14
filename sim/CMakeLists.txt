add_library(camsim_sim STATIC
  config.cpp
  config/camera_section.cpp
  config/lights_section.cpp
  config/materials_section.cpp
  config/media_section.cpp
  config/objects_section.cpp
  config/output_section.cpp
  config/reader.cpp
  config/render_section.cpp
  config/rig_section.cpp
  config/sequence_section.cpp
  config/sensor_section.cpp
  config/sweep_file.cpp
  config/values.cpp
  cam/camera.cpp
  cam/controls.cpp
  cam/formats.cpp
  cam/sim_camera.cpp
  characterize.cpp
  converge.cpp
  dng.cpp
  exr_io.cpp
  finite_json.cpp
  output_dir.cpp
  plot.cpp
  pipeline.cpp
  frame.cpp
  preview.cpp
  progress.cpp
  png16.cpp
  raw_preview.cpp
  sequence.cpp
  sfr.cpp
  spectral_reach.cpp
  sweep.cpp
  ${CMAKE_BINARY_DIR}/generated/default_config.cpp
)
# The config's section parsers compile as one translation unit: each includes the YAML reader
# with yaml-cpp and nlohmann::json, which cost more to compile than the parsers themselves.
set_target_properties(camsim_sim PROPERTIES UNITY_BUILD ON UNITY_BUILD_MODE GROUP)
file(GLOB CAMSIM_CONFIG_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/config/*.cpp)
set_source_files_properties(${CAMSIM_CONFIG_SOURCES} config.cpp PROPERTIES UNITY_GROUP config)
target_include_directories(camsim_sim PUBLIC $<BUILD_INTERFACE:${CMAKE_SOURCE_DIR}> $<BUILD_INTERFACE:${CMAKE_BINARY_DIR}>)
# Sensor presets given by a relative path are also looked up in the shipped configs/, then in
# the installed copy (cmake/install.cmake).
include(GNUInstallDirs)
target_compile_definitions(camsim_sim PRIVATE CAMSIM_CONFIG_DIR="${CMAKE_SOURCE_DIR}/configs"
                           CAMSIM_INSTALLED_CONFIG_DIR="${CMAKE_INSTALL_FULL_DATADIR}/camsim/configs")
target_link_libraries(camsim_sim
  PUBLIC camsim_render camsim_sensor nlohmann_json::nlohmann_json
  PRIVATE yaml-cpp fmt::fmt spdlog::spdlog TBB::tbb OpenEXR::OpenEXR TIFF::TIFF ZLIB::ZLIB opencv_core opencv_imgcodecs opencv_imgproc)

if(CAMSIM_HAVE_LIBCAMERA)
  # libcamera's headers and define reach only the two files that use them (and, in tests/, the
  # frame-interface test): every other file compiles with the same flags with or without
  # libcamera, so a compiler cache shares them between the two builds CI makes.
  target_sources(camsim_sim PRIVATE cam/real_libcamera.cpp cam/libcamera_interop.cpp)
  get_target_property(CAMSIM_LIBCAMERA_INCLUDES PkgConfig::LIBCAMERA INTERFACE_INCLUDE_DIRECTORIES)
  set(CAMSIM_LIBCAMERA_INCLUDES "${CAMSIM_LIBCAMERA_INCLUDES}" PARENT_SCOPE)
  set_source_files_properties(cam/real_libcamera.cpp cam/libcamera_interop.cpp PROPERTIES
    INCLUDE_DIRECTORIES "${CAMSIM_LIBCAMERA_INCLUDES}")
  target_link_libraries(camsim_sim PUBLIC "$<LINK_ONLY:PkgConfig::LIBCAMERA>")
else()
  target_sources(camsim_sim PRIVATE cam/real_none.cpp)
endif()

add_executable(camsim main.cpp)
target_link_libraries(camsim PRIVATE camsim_sim CLI11::CLI11 fmt::fmt spdlog::spdlog)
