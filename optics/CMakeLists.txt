add_library(camsim_optics STATIC camera.cpp diffraction.cpp distortion.cpp thin_lens.cpp)
target_link_libraries(camsim_optics PUBLIC camsim_core glm::glm PRIVATE opencv_core)
