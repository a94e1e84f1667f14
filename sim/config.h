// The typed, validated config: YAML (plus --set overrides) → structs in SI units.
#pragma once

#include <algorithm>
#include <array>
#include <cstdint>
#include <nlohmann/json_fwd.hpp>
#include <map>
#include <memory>
#include <stdexcept>
#include <string>
#include <vector>

#include "core/pixel_array.h"
#include "optics/camera_desc.h"
#include "scene/scene_desc.h"
#include "sensor/sensor.h"
#include "sim/errors.h"

namespace camsim {

/// The reference range's upper edge, and the automatic grid's least upper edge, nm.
inline constexpr double kAutoReferenceMax_nm = 730.0;

struct RenderDesc {
  int spp = 16;                 ///< samples per pixel
  int maxBounces = -1;          ///< -1: chosen from the scene (see resolveMaxBounces)
  int rouletteDepth = 3;
  uint64_t seed = 1;
  int bands = 0;                ///< 0: one band for a grey scene, else 16
  double wavelengthMin_nm = 380.0;
  double wavelengthMax_nm = 730.0;   ///< the grid's upper edge, resolved (see wavelengthMaxAuto)
  /// render.wavelength_max_nm: auto (the grid reaches as far as the sensor sees the lights,
  /// radiometric quantities being totals over [min, 730] nm) or given (grid and reference range).
  bool wavelengthMaxAuto = true;
  double referenceMax_nm = 730.0;    ///< upper edge of the radiometric reference range
  int tileSize_px = 16;
  double targetRelativeError = 0.0;  ///< adaptive sampling to this relative std. error (0: off)
  int maxSpp = 1024;                 ///< adaptive sampling: most samples per pixel
  double maxSeconds = 0.0;           ///< adaptive sampling: time cap (0: none)
  double noiseBudget = 0.0;          ///< adaptive sampling to a fraction of the sensor's noise (0: off)
  double memoryLimit_MiB = 8192.0;   ///< a frame whose estimated memory exceeds this is refused
  bool textureFootprint = true;      ///< render.texture_filter: footprint (true) or point
  bool sobol = true;                  ///< render.sampler: sobol (true) or stratified
  /// render.light_selection: auto (contribution above kAutoSelectLights selectable lights),
  /// all (one sample of every light at each vertex), contribution (one picked by its weight).
  enum class LightSelection { Auto, All, Contribution } lightSelection = LightSelection::Auto;
};

/// render.light_selection `auto` picks lights by contribution above this many selectable ones.
inline constexpr int kAutoSelectLights = 16;

/// Estimated peak memory of rendering and exposing `cfg`, in bytes (see docs/config.md).
double estimatedMemoryBytes(const struct Config& cfg);

struct OutputDesc {
  bool irradianceExr = true;
  bool previewPng = true;
  bool rawPng = true;         ///< the sensor's raw frame (when the sensor stage runs)
  bool electronsExr = false;  ///< mean electrons before noise, as ground truth
  bool dng = false;           ///< raw.dng: the raw frame as DNG 1.4 (when the sensor stage runs)
};

/// \brief An image sequence (`sequence:`): frame k starts its exposure (its first row's) at
/// start_s + k/fps, or at frameTimes_s[k].
struct SequenceDesc {
  bool enabled = false;  ///< a `sequence` section is present
  int frames = 1;
  double fps = 30.0;                 ///< when frameTimes_s is empty
  std::vector<double> frameTimes_s;  ///< explicit start times, increasing
  double start_s = 0.0;
  bool motionBlur = true;            ///< integrate each frame over its exposure
  bool flowExr = false;              ///< write each frame's forward optical flow (flow.exr)
  /// The start of frame k's exposure (s).
  double frameStart_s(int k) const { return frameTimes_s.empty() ? start_s + k / fps : frameTimes_s[k]; }
  /// The nominal frame period: 1/fps, or the least gap between explicit start times (0 for one).
  double framePeriod_s() const {
    if (frameTimes_s.empty()) return 1.0 / fps;
    double p = 0.0;
    for (size_t k = 1; k < frameTimes_s.size(); ++k) p = k == 1 ? frameTimes_s[1] - frameTimes_s[0] : std::min(p, frameTimes_s[k] - frameTimes_s[k - 1]);
    return p;
  }
};

struct Config;
class Trajectory;
/// \brief One camera of a multi-camera rig: its name (its output folder), its place in the rig
/// frame (the camera section's pose: x right, y down, z forward) and its whole config (the
/// camera and sensor sections with its own keys, its pose in the world).
struct RigCamera {
  std::string name;
  std::array<double, 3> offset_m{0, 0, 0}, rotate_deg{0, 0, 0};
  std::shared_ptr<const Config> config;
};

struct Config {
  std::string source;  ///< the config's file name, or "<built-in default>"
  RenderDesc render;
  CameraDesc camera;
  PixelArray pixels;  ///< the sensor's pixels, shared by the optics and the sensor
  SensorDesc sensor;
  bool sensorEnabled = true;  ///< run the sensor stage after the render
  SceneDesc scene;
  OutputDesc output;
  /// A multi-camera rig (`rig:`); empty for one camera. The rig's cameras share the scene.
  std::vector<RigCamera> rig;
  /// An image sequence, and the camera's motion over it (null: the camera stands at its pose).
  /// Poses map OpenCV's camera frame (x right, y down, z forward) to the world.
  SequenceDesc sequence;
  std::shared_ptr<const Trajectory> cameraMotion;
  /// The config as resolved: every key with the value used, defaults included, in config units.
  std::shared_ptr<nlohmann::json> resolved;
  /// Every numeric key read (lists and material names generalised: "lights.N.radius_m") and the
  /// range it is checked against, with the bound's reason; docs/config.md lists them.
  std::shared_ptr<const std::map<std::string, std::string>> bounds;
};

/// \brief One `--set key.path=value` override; the value is YAML.
struct Override {
  std::string path, value, text;
};
/// Parses "key.path=value"; throws ConfigError when malformed.
Override parseOverride(const std::string& arg);

/// \brief Parses config text. `name` labels errors; relative file paths resolve against baseDir.
Config parseConfig(const std::string& text, const std::string& name, const std::string& baseDir,
                   const std::vector<Override>& overrides);
/// Reads and parses a config file.
Config loadConfigFile(const std::string& path, const std::vector<Override>& overrides);

/// The bands the render will use: render.bands, or 1 for a grey scene, else 16.
int bandsOf(const Config& cfg);

/// Indirect bounces the scene needs when render.max_bounces is auto.
int resolveMaxBounces(const Config& cfg);

}  // namespace camsim
