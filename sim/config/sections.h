// Internal to the config parser: one parser per section of the config, each in its own file
// (render_section.cpp, camera_section.cpp, ...), and what they hand on to the checks that
// span sections (sim/config.cpp).
#pragma once

#include <glm/vec3.hpp>
#include <map>
#include <memory>
#include <optional>
#include <string>

#include "sim/config.h"
#include "sim/config/reader.h"
#include "scene/motion.h"

namespace camsim::config {

/// \brief Shared between the section parsers: the context, the materials by name (objects
/// refer to them), and the nodes that cross-section checks name in their errors.
struct ParseState {
  Context& ctx;
  std::map<std::string, int> materialIndex;
  std::map<std::string, int> mediumIndex;
  std::optional<int> interfaceMaterial;  ///< the `none` material of medium boundaries, once added
  CNode wavelengthMax;  ///< render.wavelength_max_nm, for grid errors
  std::optional<CNode> principalPoint, distortion, roi, noiseBudget, resolution, diffraction;
  double workingFNumber = 0.0;
  std::shared_ptr<const Trajectory> cameraMotion;  ///< camera.motion, when it moves
  std::optional<CNode> cameraMotionNode, objectMotionNode, flickerNode;  ///< the first motion (flicker) given, for errors
  /// A glTF asset's camera chosen by an object's `camera` key: the camera section takes its pose
  /// and its vertical field of view (the focal length once the sensor's height is known).
  struct ImportedCamera {
    glm::dvec3 position_m{0.0}, forward{0.0}, up{0.0};
    double yfov_rad = 0.0, aspectRatio = 0.0;
    std::string source;  ///< "objects.N: file: camera name"
    CNode node;          ///< the object's camera key
  };
  std::optional<ImportedCamera> importedCamera;
  double imageHeight_m = 0.0;  ///< the image's height on the sensor, when the sensor is read first
  double memoryLimit_MiB = 8192.0;  ///< render.memory_limit_MiB, for image textures  ///< N(1+m), for the diffraction kernel's size
};

void parseRenderSection(const CNode& n, json& out, RenderDesc& d, ParseState& st);
void parseMaterialsSection(const CNode& n, json& out, SceneDesc& scene, ParseState& st);
/// The media: named homogeneous media, one of which may fill the scene (sim/config/media_section.cpp).
void parseMediaSection(const CNode& n, json& out, SceneDesc& scene, ParseState& st);
void parseObjectsSection(const CNode& n, json& out, SceneDesc& scene, ParseState& st);
void parseLightsSection(const CNode& n, json& out, SceneDesc& scene, ParseState& st);
void parseCameraSection(const CNode& n, json& out, CameraDesc& c, ParseState& st);
void parseSensorSection(const CNode& n, json& out, PixelArray& pixels, SensorDesc& sd, bool& enabled, ParseState& st);
void parseOutputSection(const CNode& n, json& out, OutputDesc& o);
/// The rig: each camera parsed as the whole config (`root`) with its camera and sensor keys.
void parseRigSection(const CNode& n, json& out, const YAML::Node& root, Config& cfg, Context& ctx);
/// The sequence section (sim/config/sequence_section.cpp).
void parseSequenceSection(const CNode& n, json& out, SequenceDesc& d);
/// camera.motion: keyframes {t_s, position_m, look_at_m, up, hold} or {tum_file, time_offset_s};
/// null when absent or still (a still motion sets the camera's pose).
std::shared_ptr<const Trajectory> parseCameraMotion(const CNode& n, json& out, CameraDesc& c);
/// objects.N.motion: keyframes {t_s, translate_m, rotate_deg, hold} or {tum_file, time_offset_s}
/// into s.motion (still keyframes set the transform instead).
void parseObjectMotion(const CNode& n, json& out, ShapeDesc& s);
/// lights.N.motion (point, spot, directional): keyframes {t_s, position_m, direction, hold} or
/// {tum_file, time_offset_s} into
/// d.motion (still keyframes set the light's position and direction instead).
void parseLightMotion(const CNode& n, json& out, LightDesc& d);
/// The whole config (sim/config.cpp).
Config parseRoot(const YAML::Node& root, Context& ctx);

}  // namespace camsim::config
