// docs/config.md lists every config key: a config that uses every key the parser knows is
// resolved, and each key of the resolved tree must appear in the reference.
#include <gtest/gtest.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <nlohmann/json.hpp>
#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>
#include <set>
#include <sstream>

#include "sim/default_config.h"
#include "sim/exr_io.h"
#include "test_util.h"

namespace camsim {
namespace {

void collectKeys(const nlohmann::json& j, std::set<std::string>& keys, bool childrenAreNames = false) {
  if (j.is_object()) {
    for (auto it = j.begin(); it != j.end(); ++it) {
      if (!childrenAreNames) keys.insert(it.key());
      collectKeys(it.value(), keys, !childrenAreNames && it.key() == "materials");
    }
  } else if (j.is_array()) {
    for (const auto& e : j) collectKeys(e, keys);
  }
}

// Every key of every section, each spectrum and texture form, every light type.
const char* kKitchenSink = R"(
render: {spp: 2, max_bounces: 2, roulette_depth: 2, seed: 3, bands: 4, wavelength_min_nm: 400,
         wavelength_max_nm: 700, tile_size_px: 8}
camera: {model: pinhole, position_m: [0, -2, 1], look_at_m: [0, 0, 0], up: [0, 0, 1],
         focal_length_mm: 8, f_number: 4, transmittance: {tabulated: [[400, 0.9], [700, 0.95]]},
         principal_point_px: [10, 8]}
sensor: {resolution_px: [20, 16], sensor_size_mm: [1, 0.8], fill_factor: 0.5}
materials:
  a: {type: lambert, albedo: {checker: {a: {constant: 0.7}, b: 0.1, square_size_m: 0.1}}}
  b: {type: phong, albedo: 0.3, specular: 0.2, exponent: 50}
  c: {type: emissive, emission: {blackbody_K: 3000}, luminance_cd_per_m2: 10}
  d: {type: emissive, radiance_W_per_sr_m2: 1}
  e: {type: lambert, albedo: {slanted_edge: {a: 0.1, b: 0.7, angle_deg: 4}}}
  f: {type: lambert, albedo: {siemens_star: {a: 0.1, b: 0.7, spokes: 24}}}
  g: {type: lambert, albedo: {colour_chart: {surround: 0.02}}}
objects:
  - {name: s, shape: sphere, radius_m: 0.2, material: a, transform: {translate_m: [0, 0, 0.2], rotate_deg: [0, 0, 10], scale: 1}}
  - {shape: rectangle, size_m: [3, 3], material: b}
  - {shape: box, size_m: [0.2, 0.2, 0.2], material: c, transform: {scale: [1, 2, 1]}}
lights:
  - {type: point, position_m: [1, 1, 1], intensity_W_per_sr: 1}
  - {type: point, power_W: 1}
  - {type: point, intensity_cd: 1}
  - {type: point, power_lm: 1}
  - {type: spot, direction: [0, 0, -1], inner_angle_deg: 10, outer_angle_deg: 20, illuminance_lux: 5, distance_m: 2}
  - {type: directional, direction: [0, 1, -1], irradiance_W_per_m2: 1}
  - {type: directional, illuminance_lux: 1000, spectrum: {cie: D65}}
  - {type: sphere, name: bulb, position_m: [0, 0, 2], radius_m: 0.1, power_W: 1, spectrum: {cie: A}}
  - {type: sphere, radius_m: 0.1, radiance_W_per_sr_m2: 1}
  - {type: sphere, radius_m: 0.1, luminance_cd_per_m2: 1, spectrum: {monochromatic_nm: 555}}
  - {type: rectangle, size_m: [1, 1], power_lm: 100, transform: {rotate_deg: [180, 0, 0], translate_m: [0, 0, 3]}}
  - {type: environment, luminance_cd_per_m2: 1}
output: {irradiance_exr: true, preview_png: false}
)";

// A sequence with every key of time: keyframed camera and object motion, a rolling shutter.
constexpr const char* kSequence = R"(
sequence: {frames: 2, fps: 10, start_s: 0, motion_blur: true, flow_exr: true}
camera: {motion: [{t_s: 0, position_m: [0, -1.5, 0.5]}, {t_s: 1, position_m: [0.1, -1.5, 0.5], look_at_m: [0, 0, 0.2], up: [0, 0, 1], hold: false}]}
materials: {m: {type: lambert}}
objects: [{shape: sphere, radius_m: 0.1, material: m, motion: [{t_s: 0}, {t_s: 1, translate_m: [1, 0, 0], rotate_deg: [0, 0, 90]}]}]
sensor: {readout: {shutter: rolling, line_time_us: 10}}
lights: [{type: environment, radiance_W_per_sr_m2: 1, flicker: {frequency_Hz: 100, depth: 0.5, phase_deg: 90}},
         {type: spot, intensity_W_per_sr: 1, motion: [{t_s: 0}, {t_s: 1, position_m: [1, 0, 1], direction: [0, 1, -1], hold: true}]},
         {type: sphere, radius_m: 0.1, radiance_W_per_sr_m2: 1, motion: [{t_s: 0}, {t_s: 1, position_m: [1, 0, 1]}]},
         {type: rectangle, radiance_W_per_sr_m2: 1, motion: [{t_s: 0}, {t_s: 1, translate_m: [1, 0, 1], rotate_deg: [0, 10, 0]}]}]
)";

// The physically based materials, each key given.
constexpr const char* kMaterials = R"(
materials:
  gold: {type: conductor, metal: Au, roughness: [0.2, 0.4]}
  custom: {type: conductor, n: {tabulated: [[300, 1.2], [2500, 1.5]]}, k: 4, roughness: 0.3}
  glass: {type: dielectric, ior: {sellmeier: {B: [1.04, 0.23, 1.01], C_um2: [0.006, 0.02, 103.6]}}, roughness: 0}
  plastic: {type: plastic, albedo: 0.6, ior: 1.5, roughness: 0.1}
  painted: {type: metallic_roughness, base_color: 0.3, metallic: 0.2, roughness: 0.5}
media:
  haze: {sigma_a_per_m: 0.001, sigma_s_per_m: {tabulated: [[300, 0.02], [2500, 0.01]]}, g: 0.7, fills_scene: true}
  fog: {visibility_m: 30, albedo: 0.95}
objects:
  - {shape: box, material: none, interior_medium: fog}
)";

// Materials with maps, their image written to a temporary folder.
const std::string& materialMapsYaml() {
  static const std::string yaml = [] {
    const auto d = test::tempDir("docs", "maps");
    const std::string f = (d / "map.png").string();
    cv::imwrite(f, cv::Mat(4, 4, CV_8UC3, cv::Scalar(255, 128, 128)));
    // A one-triangle glTF asset, its buffer a data URI (three float32 vertices, base64).
    const std::string gltf = (d / "tri.gltf").string();
    std::ofstream(gltf) << R"({"asset": {"version": "2.0"}, "scene": 0, "scenes": [{"nodes": [0]}], "nodes": [{"mesh": 0}],
      "meshes": [{"primitives": [{"attributes": {"POSITION": 0}}]}],
      "accessors": [{"bufferView": 0, "componentType": 5126, "count": 3, "type": "VEC3", "min": [0, 0, 0], "max": [1, 1, 0]}],
      "bufferViews": [{"buffer": 0, "byteLength": 36}],
      "buffers": [{"byteLength": 36, "uri": "data:application/octet-stream;base64,AAAAAAAAAAAAAAAAAACAPwAAAAAAAAAAAAAAAAAAgD8AAAAA"}]})";
    return "objects: [{gltf: " + gltf + ", name: tri}]\n"
           "materials:\n  bumpy: {type: lambert, normal_map: {file: " + f + ", scale: 0.5}}\n"
           "  asset: {type: metallic_roughness, roughness_map: {file: " + f + ", channel: g}, metallic_map: {file: " + f + ", channel: b}}\n"
           "render: {texture_filter: point}\n";
  }();
  return yaml;
}

// An environment map, written to a temporary folder.
constexpr const char* kSky =
    "lights: [{type: sky, sun_elevation_deg: 30, sun_azimuth_deg: 10, turbidity: 3, ground_albedo: 0.2, sun: true, "
    "sampling: importance}]";

const std::string& environmentMapYaml() {
  static const std::string yaml = [] {
    const auto d = test::tempDir("docs", "envmap");
    std::vector<float> y(8 * 4, 1.0f);
    writeFloatChannelsExr((d / "sky.exr").string(), 8, 4, {{"Y", &y}}, "");
    return "lights: [{type: environment, radiance_W_per_sr_m2: 1, map: {file: " + (d / "sky.exr").string() +
           ", rotate_deg: 10}}, {type: directional, irradiance_W_per_m2: 1000, angular_diameter_deg: 0.533}]";
  }();
  return yaml;
}

}  // namespace

TEST(Docs, ConfigReferenceNamesEveryKey) {
  std::ifstream f(std::string(CAMSIM_SOURCE_DIR) + "/docs/config.md");
  std::stringstream ss;
  ss << f.rdbuf();
  const std::string doc = ss.str();
  std::set<std::string> keys;
  collectKeys(*test::configFrom(kKitchenSink).resolved, keys);
  collectKeys(*test::configFrom(defaultConfigYaml()).resolved, keys);
  collectKeys(*test::configFrom(R"(
camera: {model: thin_lens, focal_length_mm: 25, aperture_diameter_mm: 10, focus_distance_m: 2,
         aperture_shape: polygon, aperture_blades: 7, aperture_rotation_deg: 10,
         distortion: {model: brown_conrady, k1: -0.1, k2: 0.01, p1: 0.001, p2: 0.001, k3: 0}}
)").resolved, keys);
  collectKeys(*test::configFrom("camera: {distortion: {model: kannala_brandt, k1: 0.01, k2: 0, k3: 0, k4: 0}}").resolved, keys);
  collectKeys(*test::configFrom("sensor: {roi_px: [10, 20, 100, 50]}\ncamera: {diffraction: true}").resolved, keys);
  collectKeys(*test::configFrom(kSequence).resolved, keys);
  collectKeys(*test::configFrom("sequence: {frame_times_s: [0, 0.1]}\nsensor: {readout: {total_time_ms: 5}}").resolved, keys);
  collectKeys(*test::configFrom(kMaterials).resolved, keys);
  collectKeys(*test::configFrom(environmentMapYaml()).resolved, keys);
  collectKeys(*test::configFrom(materialMapsYaml()).resolved, keys);
  collectKeys(*test::configFrom(kSky).resolved, keys);
  EXPECT_GT(keys.size(), 60u);
  for (const auto& k : keys) {
    const bool listed = doc.find("`" + k + "`") != std::string::npos || doc.find("." + k + "`") != std::string::npos ||
                        doc.find("`" + k + ":") != std::string::npos || doc.find("{" + k + ":") != std::string::npos;
    EXPECT_TRUE(listed) << "docs/config.md does not list `" << k << "`";
  }
}

// Every numeric key the parser reads has a bound: the table in docs/config.md between the
// bounds markers is the parser's own list (CAMSIM_UPDATE_DOCS=1 rewrites it).
TEST(Docs, ConfigReferenceListsTheBoundOfEveryNumericKey) {
  const std::string path = std::string(CAMSIM_SOURCE_DIR) + "/docs/config.md";
  std::string doc;
  {
    std::ifstream f(path);
    std::stringstream ss;
    ss << f.rdbuf();
    doc = ss.str();
  }
  std::map<std::string, std::string> bounds;
  for (const char* yaml :
       {kKitchenSink, defaultConfigYaml(),
        "camera: {model: thin_lens, focal_length_mm: 25, aperture_diameter_mm: 10, focus_distance_m: 2, "
        "aperture_shape: polygon, distortion: {model: brown_conrady, k1: -0.1}}",
        "camera: {model: thin_lens, focus_distance_m: 2}",
        "camera: {distortion: {model: kannala_brandt, k1: 0.01}}",
        "render: {target_relative_error: 0.1, max_spp: 64, max_seconds: 10}\nsensor: {roi_px: [10, 20, 100, 50], read_noise_shape: tukey_lambda}",
        "render: {noise_budget: 0.1}\nsensor: {sensor_size_mm: [2, 1.5]}", kSequence,
        "sequence: {frame_times_s: [0, 0.1]}\nsensor: {readout: {total_time_ms: 5}}", kMaterials,
        environmentMapYaml().c_str(), materialMapsYaml().c_str(), kSky}) {
    const Config c = test::configFrom(yaml);
    for (const auto& [k, v] : *c.bounds) bounds[k] = v;
  }
  EXPECT_GT(bounds.size(), 70u);
  std::string table = "| key | range |\n|---|---|\n";
  for (const auto& [k, v] : bounds) table += "| `" + k + "` | " + v + " |\n";
  const std::string begin = "<!-- bounds: generated by Docs.ConfigReferenceListsTheBoundOfEveryNumericKey -->\n";
  const std::string end = "<!-- bounds: end -->";
  const size_t a = doc.find(begin), b = doc.find(end);
  ASSERT_NE(a, std::string::npos) << "docs/config.md has no bounds table";
  ASSERT_NE(b, std::string::npos);
  const std::string have = doc.substr(a + begin.size(), b - a - begin.size());
  if (have != table && std::getenv("CAMSIM_UPDATE_DOCS")) {
    std::ofstream(path) << doc.substr(0, a + begin.size()) + table + doc.substr(b);
    return;
  }
  EXPECT_EQ(have, table) << "docs/config.md's bounds table is stale; run with CAMSIM_UPDATE_DOCS=1";
}

}  // namespace camsim

namespace camsim {

// Every example config parses (and so does what README shows of them).
TEST(Docs, EveryExampleConfigIsValid) {
  int n = 0;
  for (const auto& e : std::filesystem::directory_iterator(std::string(CAMSIM_SOURCE_DIR) + "/configs/examples")) {
    if (e.path().extension() != ".yaml") continue;
    SCOPED_TRACE(e.path().string());
    EXPECT_NO_THROW(loadConfigFile(e.path().string(), {}));
    ++n;
  }
  EXPECT_GE(n, 3);
}

}  // namespace camsim
