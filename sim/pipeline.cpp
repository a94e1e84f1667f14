#include "sim/pipeline.h"

#include <chrono>
#include <fmt/format.h>
#include <fstream>
#include <nlohmann/json.hpp>
#include <spdlog/spdlog.h>

#include "generated/version.h"
#include "optics/camera.h"
#include "optics/diffraction.h"
#include "core/photometry.h"
#include "scene/scene.h"
#include "sim/exr_io.h"
#include "sim/output_dir.h"
#include "sim/preview.h"
#include "sim/raw_preview.h"
#include "sensor/sensor.h"
#include "sim/render.h"

namespace camsim {

using nlohmann::json;

namespace {

class StageClock {
 public:
  explicit StageClock(json& stages) : stages_(stages) {}
  template <class F>
  auto run(const std::string& name, F&& f) {
    const auto t0 = std::chrono::steady_clock::now();
    if constexpr (std::is_void_v<decltype(f())>) {
      f();
      record(name, t0);
    } else {
      auto r = f();
      record(name, t0);
      return r;
    }
  }
  void add(const std::string& name, double seconds) { stages_.push_back({{"stage", name}, {"seconds", seconds}}); }

 private:
  void record(const std::string& name, std::chrono::steady_clock::time_point t0) {
    add(name, std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count());
  }
  json& stages_;
};

std::unique_ptr<OutputDir> openOutput(const std::string& dir) {
  try {
    return std::make_unique<OutputDir>(dir);
  } catch (const std::runtime_error& e) {
    throw ConfigError(fmt::format("--out {}: {}", dir, e.what()));
  }
}

void commitOutput(OutputDir& out, const std::string& dir) {
  try {
    out.commit();
  } catch (const std::runtime_error& e) {
    throw ConfigError(fmt::format("--out {}: {}", dir, e.what()));
  }
}

// Writes metadata.json (timed, with the run's wall time) and moves every output into place.
void finishRun(json& meta, StageClock& clock, OutputDir& out, const RunOptions& opts,
               std::chrono::steady_clock::time_point t0) {
  clock.run("metadata", [&] {
    meta["wall_seconds"] = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count() + opts.configSeconds;
    std::ofstream f(out.stage("metadata.json"));
    f << meta.dump(2) << "\n";
    if (!f) throw std::runtime_error("cannot write metadata.json");
  });
  commitOutput(out, opts.outDir);
}

// The sensor stage on band irradiance E: raw.png, preview.png, electrons.exr, metadata.
void runSensorStage(const Config& cfg, const float* E, const WavelengthGrid& grid, int threads,
                    OutputDir& out, StageClock& clock, json& meta, json& outputs,
                    std::unique_ptr<Sensor> prebuilt = nullptr) {
  const FocalPlaneDesc& full = cfg.focalPlane;
  CameraDesc roiCamera;
  FocalPlaneDesc fp;
  cropToRoi(cfg.camera, full, roiCamera, fp);
  const uint64_t frameSeed = cfg.sensor.frameSeed.value_or(cfg.render.seed);
  std::unique_ptr<Sensor> sensor = std::move(prebuilt);
  if (!sensor)
    clock.run("sensor_setup", [&] {
      sensor = std::make_unique<Sensor>(cfg.sensor, grid, fp.width, fp.height, fp.pixelPitchX_m * fp.pixelPitchY_m,
                                        full.roiX0, full.roiY0, full.width);
    });
  std::vector<float> meanE;
  const RawFrame raw = clock.run("sensor_expose", [&] {
    return sensor->expose(E, frameSeed, threads, cfg.output.electronsExr ? &meanE : nullptr);
  });
  if (cfg.output.rawPng) {
    clock.run("write_raw", [&] { writeRawPng(out.stage("raw.png"), raw); });
    outputs.push_back("raw.png");
  }
  ColourRendering cr;
  if (cfg.output.previewPng) {
    clock.run("preview", [&] {
      cr = colourRendering(*sensor, grid);
      writeRawPreview(out.stage("preview.png"), raw, *sensor, cr);
    });
    outputs.push_back("preview.png");
  }
  if (cfg.output.electronsExr) {
    clock.run("write_electrons", [&] {
      writeScalarExr(out.stage("electrons.exr"), fp.width, fp.height, meanE, "electrons",
                     "expected electrons per pixel before noise (photo + dark), e-");
    });
    outputs.push_back("electrons.exr");
  }
  const SensorDesc& d = cfg.sensor;
  double sum = 0.0;
  for (uint16_t v : raw.dn) sum += v;
  const size_t saturated = raw.saturated;
  const double scale16 = std::ldexp(1.0, 16 - d.adcBits);
  const int black16 = static_cast<int>(std::lround(d.blackLevel_DN * scale16));
  meta["sensor"] = {
      {"model", "EMVA 1288 linear camera: mu_y = K(eta mu_p + mu_d) + black"},
      {"exposure_time_s", d.exposureTime_s},
      {"cfa", cfaName(d.cfa)},
      {"system_gain_DN_per_e", d.systemGain_DN_per_e},
      {"analogue_gain", d.analogueGain},
      {"K_DN_per_e", d.K()},
      {"black_level_DN", d.blackLevel_DN},
      {"adc_bits", d.adcBits},
      {"full_well_e", d.fullWell_e},
      {"read_noise_e", d.readNoise_e},
      {"read_noise_shape", d.readNoiseTukey ? "tukey_lambda" : "gaussian"},
      {"row_noise_e", d.rowNoise_e},
      {"column_noise_e", d.columnNoise_e},
      {"dsnu_e", d.dsnu_e},
      {"prnu_percent", d.prnu * 100.0},
      {"dark_current_e_per_s", d.darkCurrentAtTemperature_e_per_s()},
      {"temperature_C", d.temperature_C},
      {"mean_dark_electrons", sensor->meanDarkElectrons()},
      {"frame_seed", frameSeed},
      {"sensor_seed", d.seed},
      {"stages", sensor->stages()},
      {"white_balance_gains", cr.whiteBalance},
      {"colour_matrix_camera_to_srgb", cr.cameraToSrgb},
      {"raw_convention", "raw.png: 16-bit greyscale PNG, DN in the low adc_bits bits (not shifted), rows top to bottom"},
      {"mean_DN", raw.dn.empty() ? 0.0 : sum / raw.dn.size()},
      {"saturated_fraction", raw.dn.empty() ? 0.0 : static_cast<double>(saturated) / raw.dn.size()},
      {"saturated_means", "clipped at the full well or at the ADC's top code"}};
  // The same state under libcamera's control names and units.
  meta["libcamera_controls"] = {
      {"ExposureTime", static_cast<int64_t>(std::llround(d.exposureTime_s * 1e6))},
      {"AnalogueGain", d.analogueGain},
      {"SensorBlackLevels", {black16, black16, black16, black16}},
      {"ColourGains", {cr.whiteBalance[0], cr.whiteBalance[2]}},
      {"SensorTemperature", d.temperature_C}};
}

WavelengthGrid chooseGrid(const Config& cfg) {
  int bands = cfg.render.bands;
  if (bands == 0) bands = sceneIsGrey(cfg.scene) ? 1 : 16;
  return WavelengthGrid(cfg.render.wavelengthMin_nm, cfg.render.wavelengthMax_nm, bands);
}

}  // namespace

PreparedRender prepareRender(const Config& cfg, int threads) {
  PreparedRender p;
  p.grid = chooseGrid(cfg);
  // Scene build errors (unreadable meshes, textures) are user errors: nothing is written yet.
  try {
    p.scene = std::make_unique<Scene>(cfg.scene, p.grid);
  } catch (const std::runtime_error& e) {
    throw ConfigError(fmt::format("{}: {}", cfg.source, e.what()));
  }
  // A region of interest renders only its pixels, with the principal point moved accordingly.
  CameraDesc camDesc;
  cropToRoi(cfg.camera, cfg.focalPlane, camDesc, p.plane);
  p.camera = std::make_unique<Camera>(camDesc, p.plane, p.grid);
  RenderSettings& rs = p.settings;
  rs.spp = cfg.render.spp;
  rs.seed = cfg.render.seed;
  rs.threads = threads;
  rs.tileSize = cfg.render.tileSize_px;
  rs.integrator.maxBounces = resolveMaxBounces(cfg);
  rs.integrator.rouletteDepth = cfg.render.rouletteDepth;
  rs.roiX0 = cfg.focalPlane.roiX0;
  rs.roiY0 = cfg.focalPlane.roiY0;
  rs.roiFullWidth = cfg.focalPlane.width;
  rs.targetRelativeError = cfg.render.targetRelativeError;
  rs.maxSpp = cfg.render.maxSpp;
  rs.maxSeconds = cfg.render.maxSeconds;
  return p;
}

std::unique_ptr<Sensor> attachNoiseBudget(const Config& cfg, PreparedRender& prep, NoiseBudget& budget) {
  if (cfg.render.noiseBudget <= 0.0) return nullptr;
  const FocalPlaneDesc& plane = prep.plane;
  auto sensor = std::make_unique<Sensor>(cfg.sensor, prep.grid, plane.width, plane.height,
                                         plane.pixelPitchX_m * plane.pixelPitchY_m, cfg.focalPlane.roiX0,
                                         cfg.focalPlane.roiY0, cfg.focalPlane.width);
  budget.fraction = cfg.render.noiseBudget;
  budget.sensor = sensor.get();
  prep.settings.noiseBudget = &budget;
  return sensor;
}

void applyFocalPlaneOptics(const Config& cfg, const PreparedRender& prep, IrradianceImage& img) {
  // The Airy pattern of the stop at the working f-number, per band (off unless asked for).
  if (!cfg.camera.diffraction) return;
  applyDiffraction(img.E, img.width, img.height, prep.grid, prep.camera->workingFNumber(), prep.plane.pixelPitchX_m,
                   prep.plane.pixelPitchY_m);
}

RunSummary runRender(const Config& cfg, const RunOptions& opts) {
  const auto t0 = std::chrono::steady_clock::now();
  json meta;
  meta["camsim_version"] = CAMSIM_VERSION;
  meta["config_source"] = cfg.source;
  json& stages = meta["stages"] = json::array();
  StageClock clock(stages);
  clock.add("config", opts.configSeconds);

  PreparedRender prep = clock.run("scene_build", [&] { return prepareRender(cfg, opts.threads); });
  const WavelengthGrid& grid = prep.grid;
  const Camera& camera = *prep.camera;
  const FocalPlaneDesc& plane = prep.plane;
  RenderSettings& rs = prep.settings;
  std::unique_ptr<Scene>& scene = prep.scene;

  std::unique_ptr<OutputDir> outPtr = openOutput(opts.outDir);
  OutputDir& out = *outPtr;
  RenderStats stats;
  const int tileCount = ((plane.width + rs.tileSize - 1) / rs.tileSize) * ((plane.height + rs.tileSize - 1) / rs.tileSize);
  // A noise budget needs the sensor before the render: its noise sets how long to sample.
  std::unique_ptr<Sensor> budgetSensor;
  NoiseBudget budget;
  if (cfg.render.noiseBudget > 0.0) clock.run("sensor_setup", [&] { budgetSensor = attachNoiseBudget(cfg, prep, budget); });
  Progress progress("render", static_cast<uint64_t>(tileCount), Progress::stderrIsTty());
  rs.progress = &progress;
  IrradianceImage img = clock.run("render", [&] { return renderIrradiance(*scene, camera, rs, stats); });
  progress.finish();
  rs.progress = nullptr;
  if (cfg.camera.diffraction) {
    // The Airy pattern of the stop at the working f-number, per band (off unless asked for).
    clock.run("diffraction", [&] { applyFocalPlaneOptics(cfg, prep, img); });
  }
  const BandValues photopic = photopicWeights(grid);
  json outputs = json::array();
  if (cfg.output.irradianceExr) {
    clock.run("write_exr", [&] { writeIrradianceExr(out.stage("irradiance.exr"), img, grid, photopic, rs.threads); });
    outputs.push_back("irradiance.exr");
  }
  if (cfg.sensorEnabled) {
    runSensorStage(cfg, img.E.data(), grid, rs.threads, out, clock, meta, outputs, std::move(budgetSensor));
  } else if (cfg.output.previewPng) {
    clock.run("preview", [&] { writePreviewPng(out.stage("preview.png"), img, grid); });
    outputs.push_back("preview.png");
  }
  outputs.push_back("metadata.json");

  // Summary of the image itself.
  double sumE = 0.0, maxE = 0.0, sumY = 0.0;
  for (size_t p = 0; p < img.pixels(); ++p) {
    const double e = img.totalIrradiance(p);
    sumE += e;
    maxE = std::max(maxE, e);
    for (int b = 0; b < img.bands; ++b) sumY += photopic[b] * img.E[p * img.bands + b];
  }
  const double npx = static_cast<double>(img.pixels());

  const Intrinsics& K = camera.intrinsics();
  meta["resolved_config"] = *cfg.resolved;
  meta["intrinsics"] = {
      {"convention", "OpenCV: pixel centres at integer coordinates, x right, y down, z forward"},
      {"width", K.width}, {"height", K.height}, {"fx", K.fx}, {"fy", K.fy}, {"cx", K.cx}, {"cy", K.cy},
      {"roi_px", cfg.focalPlane.hasRoi() ? json{cfg.focalPlane.roiX0, cfg.focalPlane.roiY0, cfg.focalPlane.roiWidth,
                                                cfg.focalPlane.roiHeight}
                                          : json{0, 0, cfg.focalPlane.width, cfg.focalPlane.height}},
      {"camera_matrix", {{K.fx, 0.0, K.cx}, {0.0, K.fy, K.cy}, {0.0, 0.0, 1.0}}},
      {"distortion_model", [&] {
         switch (cfg.camera.distortion.model) {
           case DistortionDesc::Model::BrownConrady: return "brown_conrady (cv::projectPoints)";
           case DistortionDesc::Model::KannalaBrandt: return "kannala_brandt (cv::fisheye::projectPoints)";
           default: return "none";
         }
       }()},
      {"distortion", cfg.camera.distortion.model == DistortionDesc::Model::KannalaBrandt
                         ? json{cfg.camera.distortion.k1, cfg.camera.distortion.k2, cfg.camera.distortion.k3, cfg.camera.distortion.k4}
                         : json{cfg.camera.distortion.k1, cfg.camera.distortion.k2, cfg.camera.distortion.p1,
                                cfg.camera.distortion.p2, cfg.camera.distortion.k3}}};
  meta["camera"] = {{"model", camera.samplesAperture() ? "thin_lens" : "pinhole"},
                    {"focal_length_m", cfg.camera.focalLength_m},
                    {"f_number", camera.fNumber()},
                    {"pixel_pitch_m", {cfg.focalPlane.pixelPitchX_m, cfg.focalPlane.pixelPitchY_m}},
                    {"fill_factor", cfg.focalPlane.fillFactor},
                    {"image_distance_m", camera.imageDistance_m()}};
  if (camera.samplesAperture()) {
    // Depth of field for a circle of confusion of two pixel pitches.
    const double coc = 2.0 * std::max(cfg.focalPlane.pixelPitchX_m, cfg.focalPlane.pixelPitchY_m);
    json& c = meta["camera"];
    c["focus_distance_m"] = std::isinf(camera.focusDistance_m()) ? json("infinity") : json(camera.focusDistance_m());
    c["magnification"] = camera.magnification();
    c["working_f_number"] = camera.workingFNumber();
    c["aperture_diameter_m"] = camera.apertureDiameter_m();
    c["aperture_shape"] = cfg.camera.aperture == CameraDesc::Aperture::Polygon ? fmt::format("{}-blade polygon", cfg.camera.blades) : "circle";
    c["circle_of_confusion_m"] = coc;
    c["hyperfocal_distance_m"] = camera.hyperfocal_m(coc);
    c["irradiance"] = "E = integral over the stop of L*T*cos^4(theta)/v^2 dA (Monte Carlo); the stop follows the sine condition, sin(alpha) = 1/(2N(1+m))";
  } else {
    meta["camera"]["camera_equation"] = "E = pi*L*T*cos^4(theta)/(4*N^2)";
  }
  meta["camera"]["diffraction"] = cfg.camera.diffraction
                                      ? json("Airy PSF of a circular stop at the working f-number, per band centre, FFT convolution")
                                      : json(false);
  json lower = json::array(), upper = json::array();
  for (int b = 0; b < grid.bands(); ++b) {
    lower.push_back(grid.lower_nm(b));
    upper.push_back(grid.upper_nm(b));
  }
  meta["wavelength_grid"] = {{"bands", grid.bands()},
                             {"reason", cfg.render.bands ? "render.bands" : (grid.bands() == 1 ? "every spectrum is flat" : "the scene has non-flat spectra")},
                             {"lower_nm", lower},
                             {"upper_nm", upper}};
  meta["sampling"] = {{"spp", rs.spp},
                      {"seed", rs.seed},
                      {"threads", rs.threads},
                      {"max_bounces", rs.integrator.maxBounces},
                      {"max_bounces_source", cfg.render.maxBounces < 0 ? "auto" : "render.max_bounces"},
                      {"mis", scene->hasSampledEmitters()},
                      {"indirect", rs.integrator.maxBounces > 0}};
  if (!img.spp.empty()) {
    uint32_t lo = ~0u, hi = 0;
    double mean = 0.0;
    for (uint32_t k : img.spp) {
      lo = std::min(lo, k);
      hi = std::max(hi, k);
      mean += k;
    }
    mean /= std::max<size_t>(1, img.spp.size());
    size_t reached = 0;
    for (size_t p = 0; p < img.pixels(); ++p) {
      const double m = img.totalIrradiance(p);
      if (m == 0.0 || std::sqrt(img.variance[p]) <= rs.targetRelativeError * m) ++reached;
    }
    const double renderSeconds = stats.seconds;
    meta["sampling"]["adaptive"] = {{"criterion", rs.noiseBudget ? "noise budget" : "target relative error"},
                                    {"noise_budget", cfg.render.noiseBudget},
                                    {"target_relative_error", rs.targetRelativeError},
                                    {"estimated_seconds_at_fixed_spp_max", mean > 0 ? renderSeconds * hi / mean : 0.0},
                                    {"estimated_seconds_saved", mean > 0 ? renderSeconds * (hi / mean - 1.0) : 0.0},
                                    {"time_saved_basis", "a fixed-spp render needs spp_max in every pixel to meet the same criterion everywhere"},
                                    {"max_spp", rs.maxSpp},
                                    {"max_seconds", rs.maxSeconds},
                                    {"stopped_by", stats.adaptiveStop},
                                    {"spp_min", lo}, {"spp_mean", mean}, {"spp_max", hi},
                                    {"fraction_of_pixels_at_target", rs.noiseBudget || !img.pixels() ? json(nullptr) : json(static_cast<double>(reached) / img.pixels())},
                                    {"spp_map", "irradiance.exr channel spp"}};
  }
  meta["rays"] = {{"camera", stats.rays.camera},
                  {"shadow", stats.rays.shadow},
                  {"bounce", stats.rays.bounce},
                  {"aov", stats.aovRays},
                  {"total", stats.rays.total() + stats.aovRays},
                  {"per_second", stats.seconds > 0 ? (stats.rays.total() + stats.aovRays) / stats.seconds : 0.0}};
  json err = {{"quantity", "total focal-plane irradiance per pixel"},
              {"estimator", "sample variance of the pixel mean (conservative for stratified samples)"},
              {"pixels_with_signal", stats.pixelsWithSignal}};
  if (rs.spp > 1) {
    err["mean_relative_std_error"] = stats.meanRelativeStdError;
    err["p95_relative_std_error"] = stats.p95RelativeStdError;
    err["frame_relative_std_error"] = stats.frameRelativeStdError;
  } else {
    err["mean_relative_std_error"] = nullptr;
    err["note"] = "not estimated: one sample per pixel has no sample variance";
  }
  meta["error"] = err;
  meta["irradiance"] = {{"mean_W_per_m2", npx > 0 ? sumE / npx : 0.0},
                        {"max_W_per_m2", maxE},
                        {"mean_illuminance_lux", npx > 0 ? sumY / npx : 0.0}};
  meta["outputs"] = outputs;

  finishRun(meta, clock, out, opts, t0);

  RunSummary s;
  s.width = img.width;
  s.height = img.height;
  s.bands = img.bands;
  s.spp = rs.spp;
  if (!img.spp.empty()) {
    double m = 0.0;
    for (uint32_t k : img.spp) m += k;
    s.adaptiveMeanSpp = m / img.spp.size();
  }
  s.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  s.rays = stats.rays.total() + stats.aovRays;
  s.meanRelativeStdError = stats.meanRelativeStdError;
  s.outDir = out.dir();
  return s;
}

RunSummary runExpose(const Config& cfg, const std::string& exrPath, const RunOptions& opts) {
  const auto t0 = std::chrono::steady_clock::now();
  json meta;
  meta["camsim_version"] = CAMSIM_VERSION;
  meta["config_source"] = cfg.source;
  meta["irradiance_source"] = exrPath;
  json& stages = meta["stages"] = json::array();
  StageClock clock(stages);
  clock.add("config", opts.configSeconds);
  ExrChannels exr;
  clock.run("read_exr", [&] {
    try {
      exr = readExr(exrPath);
    } catch (const std::exception& e) {
      throw ConfigError(fmt::format("{}: cannot read the irradiance EXR: {}", exrPath, e.what()));
    }
  });
  // The EXR must be one of ours and fit the configured sensor.
  const auto lowerIt = exr.floatVectorAttributes.find("camsim.band_lower_nm");
  const auto upperIt = exr.floatVectorAttributes.find("camsim.band_upper_nm");
  if (lowerIt == exr.floatVectorAttributes.end() || upperIt == exr.floatVectorAttributes.end() ||
      lowerIt->second.empty() || lowerIt->second.size() != upperIt->second.size())
    throw ConfigError(fmt::format("{}: not a camsim irradiance EXR (no camsim.band_lower_nm/upper_nm attributes)", exrPath));
  const int bands = static_cast<int>(lowerIt->second.size());
  for (int b = 0; b < bands; ++b)
    if (!exr.channels.count(fmt::format("E.b{:02d}", b)))
      throw ConfigError(fmt::format("{}: channel E.b{:02d} is missing (the header lists {} bands)", exrPath, b, bands));
  if (exr.channels.count(fmt::format("E.b{:02d}", bands)))
    throw ConfigError(fmt::format("{}: more E.bNN channels than the {} bands its header lists", exrPath, bands));
  const int expectW = cfg.focalPlane.hasRoi() ? cfg.focalPlane.roiWidth : cfg.focalPlane.width;
  const int expectH = cfg.focalPlane.hasRoi() ? cfg.focalPlane.roiHeight : cfg.focalPlane.height;
  if (exr.width != expectW || exr.height != expectH)
    throw ConfigError(fmt::format("{}: the image is {}x{} px but sensor.{} is [{}, {}]", exrPath, exr.width, exr.height,
                                  cfg.focalPlane.hasRoi() ? "roi_px size" : "resolution_px", expectW, expectH));
  const WavelengthGrid grid(lowerIt->second.front(), upperIt->second.back(), bands);
  for (int b = 0; b < bands; ++b)
    if (std::abs(grid.lower_nm(b) - lowerIt->second[b]) > 1e-3 || std::abs(grid.upper_nm(b) - upperIt->second[b]) > 1e-3)
      throw ConfigError(fmt::format("{}: the bands are not an even split of {}–{} nm", exrPath,
                                    lowerIt->second.front(), upperIt->second.back()));
  const size_t n = static_cast<size_t>(exr.width) * exr.height;
  std::vector<float> E(n * bands);
  for (int b = 0; b < bands; ++b) {
    const auto& ch = exr.channels.at(fmt::format("E.b{:02d}", b));
    for (size_t p = 0; p < n; ++p) {
      if (!(ch[p] >= 0.0f) || !std::isfinite(ch[p]))
        throw ConfigError(fmt::format("{}: channel E.b{:02d} holds a negative or non-finite irradiance at pixel ({}, {})",
                                      exrPath, b, p % exr.width, p / exr.width));
      E[p * bands + b] = ch[p];
    }
  }
  std::unique_ptr<OutputDir> outPtr = openOutput(opts.outDir);
  OutputDir& out = *outPtr;
  json outputs = json::array();
  Config sensorCfg = cfg;
  sensorCfg.sensorEnabled = true;
  runSensorStage(sensorCfg, E.data(), grid, opts.threads, out, clock, meta, outputs);
  outputs.push_back("metadata.json");
  meta["resolved_config"] = *cfg.resolved;
  meta["wavelength_grid"] = {{"bands", bands}, {"lower_nm", lowerIt->second}, {"upper_nm", upperIt->second},
                             {"reason", "from the irradiance EXR"}};
  meta["outputs"] = outputs;
  finishRun(meta, clock, out, opts, t0);
  RunSummary s;
  s.width = exr.width;
  s.height = exr.height;
  s.bands = bands;
  s.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  s.outDir = out.dir();
  return s;
}

}  // namespace camsim
