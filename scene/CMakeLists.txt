add_library(camsim_scene STATIC
  embree.cpp
  gltf.cpp
  integrator.cpp
  light.cpp
  light_units.cpp
  material.cpp
  medium.cpp
  metals.cpp
  microfacet.cpp
  mesh_obj.cpp
  motion.cpp
  scene.cpp
  sky.cpp
  mipmap.cpp
  texture.cpp
  vdb_grid.cpp
)
target_link_libraries(camsim_scene
  PUBLIC camsim_core embree glm::glm
  PRIVATE TinyGLTF::TinyGLTF nlohmann_json::nlohmann_json ${OPENVDB_LIBRARY} Imath::Imath fmt::fmt spdlog::spdlog tinyobjloader::tinyobjloader opencv_core opencv_imgcodecs)
