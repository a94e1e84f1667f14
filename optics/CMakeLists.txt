add_library(camsim_optics STATIC camera.cpp camera_metadata.cpp diffraction.cpp distortion.cpp thin_lens.cpp)
target_link_libraries(camsim_optics PUBLIC camsim_core glm::glm nlohmann_json::nlohmann_json PRIVATE fmt::fmt opencv_core)
