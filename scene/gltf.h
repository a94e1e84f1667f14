// glTF 2.0 assets (read with tinygltf, Debian's libtinygltf-dev): triangle meshes, the node
// hierarchy, metallic-roughness materials with their textures, and KHR_lights_punctual lights.
//   The Khronos Group, "glTF 2.0 Specification" (2021), and the KHR_lights_punctual extension.
#pragma once

#include <glm/vec3.hpp>
#include <memory>
#include <stdexcept>
#include <string>
#include <vector>

#include "scene/scene_desc.h"

namespace camsim {

/// \brief What is wrong with a glTF file: the message names the file and, where the fault is in
/// the document, its JSON pointer (RFC 6901), e.g. "/meshes/0/primitives/1/attributes/POSITION".
struct GltfError : std::runtime_error {
  using std::runtime_error::runtime_error;
};

/// \brief A punctual light as the asset gives it, placed in the world; its photometric
/// intensity (cd for point and spot, lux for directional) still to be converted.
struct GltfLight {
  enum class Type { Point, Spot, Directional };
  Type type = Type::Point;
  std::string name;
  glm::dvec3 colour{1.0};  ///< linear RGB
  double intensity = 1.0;  ///< cd or lx
  glm::dvec3 position_m{0.0}, direction{0.0, 0.0, -1.0};
  double innerCone_rad = 0.0, outerCone_rad = 0.7853981633974483;
};

/// \brief A perspective camera as the asset places it: its node's origin, looking along the
/// node's −z with its +y up (in the world), and glTF's vertical field of view.
struct GltfCamera {
  std::string name;  ///< the camera's name, or its node's, or "camera<index>"
  glm::dvec3 position_m{0.0}, forward{0.0, 1.0, 0.0}, up{0.0, 0.0, 1.0};
  double yfov_rad = 0.8;
  double aspectRatio = 0.0;  ///< width/height, 0 when the asset gives none
};

/// \brief An asset ready for the scene: its materials, one mesh per glTF primitive in the
/// primitive's own frame, and each node's use of a mesh as a shape placed in the world.
struct GltfAsset {
  std::vector<MaterialDesc> materials;  ///< named "<object>/<material name or index>"
  std::vector<ShapeDesc> shapes;        ///< meshData shared between shapes that repeat a mesh; material indexes `materials`
  std::vector<GltfLight> lights;
  std::vector<GltfCamera> cameras;      ///< each camera node, in the order the hierarchy is walked
  size_t meshes = 0, triangles = 0;     ///< distinct meshes, and their triangles (each counted once)
};

/// Reads a .gltf (JSON, with external or data-URI buffers and images) or .glb file. `name`
/// prefixes material and shape names; `placement` (column-major 3 × 4) maps the asset's frame,
/// turned from glTF's +Y up to camsim's +Z up, into the world. Every vertex must lie within
/// kWorldExtent_m of the origin once placed. Throws GltfError.
GltfAsset loadGltf(const std::string& path, const std::string& name, const double placement[12]);

}  // namespace camsim
