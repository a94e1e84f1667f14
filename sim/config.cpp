// The config: the YAML text (and --set overrides) → a typed, validated Config in SI units. The
// YAML reader is sim/config/reader.h; each section has its parser in sim/config/; here are the
// order of the sections and the checks that span them.
#include "sim/config.h"

#include "sim/spectral_reach.h"

#include <unistd.h>
#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <filesystem>
#include <fmt/format.h>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>

#include "optics/camera.h"
#include "optics/diffraction.h"
#include "render/memory_model.h"
#include "scene/scene.h"
#include "sim/config/reader.h"
#include "sim/config/sections.h"

namespace camsim {

using nlohmann::json;

Override parseOverride(const std::string& arg) {
  const auto eq = arg.find('=');
  if (eq == std::string::npos || eq == 0)
    throw ConfigError(fmt::format("--set {}: expected key.path=value", arg));
  Override o{arg.substr(0, eq), arg.substr(eq + 1), "--set " + arg};
  if (o.path.front() == '.' || o.path.back() == '.' || o.path.find("..") != std::string::npos)
    throw ConfigError(fmt::format("--set {}: malformed key path '{}'", arg, o.path));
  return o;
}

namespace config {
namespace {

// After the sensor is known: the distortion must be invertible over the whole field.
void checkDistortion(const Config& cfg, const ParseState& st) {
  if (!st.distortion) return;
  try {
    PixelArray full = cfg.pixels;  // the whole field, whatever the region of interest
    full.roiX0 = full.roiY0 = full.roiWidth = full.roiHeight = 0;
    const Camera probe(cfg.camera, full, WavelengthGrid());
  } catch (const std::invalid_argument& e) {
    st.distortion->fail(e.what());
  }
}

// A frame too large for the memory limit is refused before anything is allocated.
// The diffraction kernel reaches 10× (a polygon 4×) the radius of 99 % of the Airy energy at the
// longest wavelength, within the sensor's diagonal: at large f-numbers it can dwarf the image,
// and a region of interest renders a margin that wide. Its memory and its evaluations are
// bounded before anything is computed.
void checkDiffractionSize(const Config& cfg, const ParseState& st, double limit) {
  if (!cfg.camera.diffraction || !st.diffraction) return;
  const double pitch = std::min(cfg.pixels.pitchX_m, cfg.pixels.pitchY_m);
  const double lambda = cfg.render.wavelengthMax_nm * 1e-9, N = st.workingFNumber;
  const bool polygon = cfg.camera.model == CameraDesc::Model::ThinLens && cfg.camera.aperture == CameraDesc::Aperture::Polygon;
  const StopShape stop{polygon ? cfg.camera.blades : 0, cfg.camera.bladeRotation_rad};
  const int core = airyRadius99(lambda, N, pitch);
  const int r = diffractionKernelRadius(lambda, N, pitch, stop, cfg.pixels.width, cfg.pixels.height);
  // What is rendered: the image, widened by the kernel around a region of interest.
  const PixelArray& px = cfg.pixels;
  const int W = px.hasRoi() ? std::min(px.width, px.roiX0 + px.roiWidth + r) - std::max(0, px.roiX0 - r) : px.width;
  const int H = px.hasRoi() ? std::min(px.height, px.roiY0 + px.roiHeight + r) - std::max(0, px.roiY0 - r) : px.height;
  const double bytes = estimatedFrameMemoryBytes(static_cast<size_t>(W) * H, bandsOf(cfg),
                                                 cfg.render.targetRelativeError > 0.0 || cfg.render.noiseBudget > 0.0) +
                       estimatedDiffractionBytes(W, H, r);
  const int tailSub = std::clamp(static_cast<int>(std::ceil(2.0 * std::max(px.pitchX_m, px.pitchY_m) / (lambda * N))), 2, 6);
  const double pmax = std::max(px.pitchX_m, px.pitchY_m);
  const int nearCore = static_cast<int>(std::ceil((2.0 * 2.44 * lambda * N + 2.0 * pmax) / pitch));
  const double evaluations = diffractionKernelEvaluations(nearCore, core, r, polygon, tailSub, bandsOf(cfg));
  // About 100 s on one core: f/64 at 3.45 µm and 16 bands took 7.8·10⁷ evaluations in 75 s.
  constexpr double kMaxEvaluations = 1e8;
  if (bytes > limit || evaluations > kMaxEvaluations)
    st.diffraction->fail(fmt::format(
        "at working f/{:.4g} the Airy pattern holds 99% of its energy within {} px ({:.3g} mm at {:g} nm): a kernel of "
        "{}×{} px{}, {:.1f} GiB with the {}×{} px rendered (render.memory_limit_MiB = {:g}) and {:.3g} PSF evaluations "
        "(at most {:.0e}); use a smaller f-number, a coarser pixel pitch or fewer bands",
        N, core, core * pitch * 1e3, cfg.render.wavelengthMax_nm, 2 * r + 1, 2 * r + 1,
        polygon ? fmt::format(" ({}-blade polygon)", cfg.camera.blades) : std::string(), bytes / 1073741824.0, W, H,
        cfg.render.memoryLimit_MiB, evaluations, kMaxEvaluations));
}

void checkMemory(const Config& cfg, const CNode& top, const ParseState& st) {
  const double bytes = estimatedMemoryBytes(cfg), limit = cfg.render.memoryLimit_MiB * 1048576.0;
  const CNode& at = st.resolution ? *st.resolution : top;
  // Nor more than this machine has: past its memory a render would be killed, not refused.
  const double physical = static_cast<double>(::sysconf(_SC_PHYS_PAGES)) * static_cast<double>(::sysconf(_SC_PAGE_SIZE));
  if (physical > 0 && bytes + kProgramMemoryBytes > 0.9 * physical && bytes <= limit)
    at.fail(fmt::format("a {}×{} frame needs about {:.1f} GiB ({} bands), more than 90 % of this machine's {:.1f} GiB; "
                        "use a region of interest (sensor.roi_px) or fewer bands",
                        cfg.pixels.width, cfg.pixels.height, bytes / 1073741824.0, bandsOf(cfg),
                        physical / 1073741824.0));
  if (bytes <= limit) {
    checkDiffractionSize(cfg, st, limit);
    return;
  }
  at.fail(fmt::format("a {}×{} frame needs about {:.1f} GiB ({} bands), more than render.memory_limit_MiB = {:g} "
                      "({:.1f} GiB); use a region of interest (sensor.roi_px), fewer bands, or raise the limit",
                      cfg.pixels.width, cfg.pixels.height, bytes / 1073741824.0, bandsOf(cfg),
                      cfg.render.memoryLimit_MiB, limit / 1073741824.0));
}

// After the sensor is known: the principal point must lie on it.
void checkPrincipalPoint(const Config& cfg, const ParseState& st) {
  if (!st.principalPoint || !cfg.camera.principalPoint_px) return;
  const glm::dvec2 p = *cfg.camera.principalPoint_px;
  const int W = cfg.pixels.width, H = cfg.pixels.height;
  if (p.x < -0.5 || p.x > W - 0.5 || p.y < -0.5 || p.y > H - 0.5)
    st.principalPoint->fail(fmt::format("({}, {}) lies outside the {}×{} sensor ([-0.5, {}] × [-0.5, {}] px)", p.x, p.y,
                                      W, H, W - 0.5, H - 0.5));
}

// The automatic grid's upper edge, in steps of the default band width (so that the visible bands
// keep their edges and extending the grid only adds bands); then every reflectance table must
// cover the grid, since a table is zero where it has no samples.
void resolveWavelengthGrid(Config& cfg, const ParseState& st) {
  RenderDesc& d = cfg.render;
  const double step = (d.referenceMax_nm - d.wavelengthMin_nm) / 16.0;
  if (d.wavelengthMaxAuto) {
    const double limit = std::min(kReachMax_nm, d.referenceMax_nm + (kMaxBands - 16) * step);
    d.wavelengthMax_nm = automaticWavelengthMax(cfg.scene, cfg.sensor, cfg.camera.transmittance, d.referenceMax_nm, step, limit);
  }
  const double lo = d.wavelengthMin_nm, hi = d.wavelengthMax_nm;
  for (const auto& t : st.ctx.reflectanceTables)
    if (t.lo > lo + 1e-9 || t.hi < hi - 1e-9)
      throw ConfigError(fmt::format(
          "{}: {}: the table covers {}–{} nm but the render's wavelength grid is {}–{} nm{}; a table is zero where it "
          "has no samples, which would blacken the surface there: extend the table{}",
          t.where, t.path, t.lo, t.hi, lo, hi,
          d.wavelengthMaxAuto && hi > d.referenceMax_nm
              ? fmt::format(" (render.wavelength_max_nm is auto and reaches {} nm because the sensor's QE × IR-cut "
                            "responds there to the lights)", hi)
              : "",
          d.wavelengthMaxAuto && hi > d.referenceMax_nm ? ", give sensor.ir_cut, or set render.wavelength_max_nm" : ""));
}

// The sequence against the rest: motion needs a sequence; exposure plus readout must fit the
// frame period, as a sensor driver requires (no overlap of one row's exposure with its readout).
void checkSequence(Config& cfg, const ParseState& st, const CNode& seq) {
  cfg.cameraMotion = st.cameraMotion;
  const SequenceDesc& d = cfg.sequence;
  if (!d.enabled) {
    if (st.cameraMotionNode) st.cameraMotionNode->fail("motion needs a `sequence:` section (the frames and their times)");
    if (st.objectMotionNode) st.objectMotionNode->fail("motion needs a `sequence:` section (the frames and their times)");
    if (st.flickerNode) st.flickerNode->fail("flicker needs a `sequence:` section (the frames and their exposure times)");
    return;
  }
  const int rows = cfg.pixels.hasRoi() ? cfg.pixels.roiHeight : cfg.pixels.height;
  const double exposure = cfg.sensor.exposureTime_s, readout = rows * cfg.sensor.readout.lineTime_s;
  const double period = d.framePeriod_s();
  if (d.frames > 1 && exposure + readout > period * (1.0 + 1e-12))
    seq.fail(fmt::format("sensor.exposure_time_ms ({:g} ms) plus the readout ({} rows × {:g} µs = {:g} ms) is {:g} ms, "
                         "longer than the {:g} ms frame period{}: a sensor cannot expose a row while it reads the last "
                         "frame out; shorten the exposure or the line time (sensor.readout), or lower the frame rate",
                         exposure * 1e3, rows, cfg.sensor.readout.lineTime_s * 1e6, readout * 1e3, (exposure + readout) * 1e3,
                         period * 1e3, d.frameTimes_s.empty() ? fmt::format(" at {:g} fps", d.fps) : std::string(" (the closest frame_times_s)")));
}

}  // namespace

Config parseRoot(const YAML::Node& root, Context& ctx) {
  ParseState st{ctx, {}, {}, {}, {}, {}, {}, {}};
  Config cfg;
  cfg.source = ctx.fileName;
  cfg.resolved = std::make_shared<json>(json::object());
  json& out = *cfg.resolved;
  CNode top;
  top.y.reset(root);
  top.ctx = &ctx;
  top.fallback = YAML::Mark();
  top.fallback.line = top.fallback.column = 0;
  if (!root.IsDefined() || root.IsNull()) top.y.reset(YAML::Node(YAML::NodeType::Map));
  if (!top.y.IsMap()) top.fail("the config must be a map of sections");
  MapReader r(top, out);
  parseRenderSection(r.child("render"), out["render"], cfg.render, st);
  parseMaterialsSection(r.child("materials"), out["materials"], cfg.scene, st);
  parseMediaSection(r.child("media"), out["media"], cfg.scene, st);
  parseObjectsSection(r.child("objects"), out["objects"], cfg.scene, st);
  parseLightsSection(r.child("lights"), out["lights"], cfg.scene, st);
  if (st.importedCamera) {
    // A glTF camera's field of view needs the image's height: the sensor first.
    parseSensorSection(r.child("sensor"), out["sensor"], cfg.pixels, cfg.sensor, cfg.sensorEnabled, st);
    st.imageHeight_m = cfg.pixels.imageHeight() * cfg.pixels.pitchY_m;
    parseCameraSection(r.child("camera"), out["camera"], cfg.camera, st);
  } else {
    parseCameraSection(r.child("camera"), out["camera"], cfg.camera, st);
    parseSensorSection(r.child("sensor"), out["sensor"], cfg.pixels, cfg.sensor, cfg.sensorEnabled, st);
  }
  resolveWavelengthGrid(cfg, st);
  checkPrincipalPoint(cfg, st);
  checkMemory(cfg, top, st);
  checkDistortion(cfg, st);
  if (st.noiseBudget && !cfg.sensorEnabled)
    st.noiseBudget->fail("a noise budget needs the sensor stage (sensor.enabled: true)");
  parseOutputSection(r.child("output"), out["output"], cfg.output);
  if (const CNode rig = r.child("rig"); rig.present()) parseRigSection(rig, out["rig"], root, cfg, ctx);
  // A sequence section, in the file or named by a --set (sequence.frames=10).
  const CNode seq = r.child("sequence");
  const bool seqSet = std::any_of(ctx.overrides.begin(), ctx.overrides.end(),
                                  [](const Override& o) { return o.path.rfind("sequence.", 0) == 0 || o.path == "sequence"; });
  if ((seq.present() && !seq.y.IsNull()) || seqSet) parseSequenceSection(seq, out["sequence"], cfg.sequence);
  checkSequence(cfg, st, r.child("sequence"));
  r.finish();
  for (size_t i = 0; i < ctx.overrides.size(); ++i)
    if (!ctx.used[i])
      throw ConfigError(fmt::format("{}: {}: unknown key: no config key has this path",
                                    ctx.overrides[i].text, ctx.overrides[i].path));
  cfg.bounds = std::make_shared<const std::map<std::string, std::string>>(ctx.bounds);
  return cfg;
}

}  // namespace config

Config parseConfig(const std::string& text, const std::string& name, const std::string& baseDir,
                   const std::vector<Override>& overrides) {
  config::Context ctx;
  ctx.fileName = name;
  ctx.baseDir = baseDir;
  ctx.overrides = overrides;
  ctx.used.assign(overrides.size(), false);
  for (const auto& o : overrides) {
    try {
      ctx.overrideNodes.push_back(YAML::Load(o.value));
    } catch (const YAML::Exception& e) {
      throw ConfigError(fmt::format("{}: {}: cannot parse the value: {}", o.text, o.path, e.msg));
    }
    if (!ctx.overrideNodes.back().IsDefined() || ctx.overrideNodes.back().IsNull())
      throw ConfigError(fmt::format("{}: {}: the value is empty", o.text, o.path));
  }
  YAML::Node root = config::loadYamlDocument(text, name);
  return config::parseRoot(root, ctx);
}

Config loadConfigFile(const std::string& path, const std::vector<Override>& overrides) {
  const std::string text = config::readConfigText(path, "config file");
  const std::string base = std::filesystem::path(path).parent_path().string();
  return parseConfig(text, path, base.empty() ? "." : base, overrides);
}

int resolveMaxBounces(const Config& cfg) {
  if (cfg.render.maxBounces >= 0) return cfg.render.maxBounces;
  // Indirect light matters when a reflecting surface can see another one (or itself). A single
  // convex shape cannot; anything more gets 3 bounces, after which Russian roulette decides. A
  // dielectric needs two bounces to be seen through and more for its inner reflections: 8.
  // A scattering medium: light scattered many times (fog's albedo is near 1) needs 16 bounces,
  // after which the roulette decides.
  for (const auto& m : cfg.scene.media)
    if (m.sigmaS_per_m.maxOver(cfg.render.wavelengthMin_nm, cfg.render.wavelengthMax_nm) > 0.0) return 16;
  int reflecting = 0;
  bool concave = false;
  for (const auto& s : cfg.scene.shapes) {
    const MaterialDesc::Type t = cfg.scene.materials[s.material].type;
    if (t == MaterialDesc::Type::Dielectric) return 8;
    if (t == MaterialDesc::Type::Emissive || t == MaterialDesc::Type::Interface) continue;
    ++reflecting;
    if (s.type == ShapeDesc::Type::Mesh) concave = true;
  }
  return (reflecting > 1 || concave) ? 3 : 0;
}

int bandsOf(const Config& cfg) {
  const RenderDesc& d = cfg.render;
  if (d.bands) return d.bands;
  if (sceneIsGrey(cfg.scene, d.wavelengthMin_nm, d.wavelengthMax_nm)) return 1;
  // 16 over the reference range, and as many more of the same width as the grid reaches beyond.
  const double step = (d.referenceMax_nm - d.wavelengthMin_nm) / 16.0;
  return std::min(kMaxBands, 16 + static_cast<int>(std::lround((d.wavelengthMax_nm - d.referenceMax_nm) / step)));
}

double estimatedMemoryBytes(const Config& cfg) {
  const bool adaptive = cfg.render.targetRelativeError > 0.0 || cfg.render.noiseBudget > 0.0;
  return estimatedFrameMemoryBytes(cfg.pixels.imagePixels(), bandsOf(cfg), adaptive);
}

}  // namespace camsim
