#include "sim/pipeline.h"

#include <chrono>
#include <fmt/format.h>
#include <fstream>
#include <nlohmann/json.hpp>
#include <spdlog/spdlog.h>

#include "generated/version.h"
#include "core/photometry.h"
#include "render/frame_job.h"
#include "sensor/sensor.h"
#include "sim/exr_io.h"
#include "sim/frame.h"
#include "sim/output_dir.h"
#include "sim/preview.h"
#include "sim/progress.h"
#include "sim/raw_preview.h"
#include "sim/stage_clock.h"

namespace camsim {

using nlohmann::json;

namespace {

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
void runSensorStage(const Config& cfg, const IrradianceImage& image, const WavelengthGrid& grid, int threads,
                    OutputDir& out, StageClock& clock, json& meta, json& outputs,
                    std::shared_ptr<const Sensor> sensor = nullptr) {
  const uint64_t frameSeed = frameSeedOf(cfg);
  if (!sensor)
    clock.run("sensor_setup", [&] { sensor = std::make_shared<const Sensor>(cfg.sensor, cfg.pixels, grid); });
  const ExposedFrame exposed = clock.run("sensor_expose", [&] {
    return exposeFrame(*sensor, image, frameSeed, threads, cfg.output.electronsExr);
  });
  const RawFrame& raw = exposed.raw;
  const std::vector<float>& meanE = exposed.electrons;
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
      writeScalarExr(out.stage("electrons.exr"), raw.width, raw.height, meanE, "electrons",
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

}  // namespace

RunSummary runRender(const Config& cfg, const RunOptions& opts) {
  const auto t0 = std::chrono::steady_clock::now();
  json meta;
  meta["camsim_version"] = CAMSIM_VERSION;
  meta["config_source"] = cfg.source;
  json& stages = meta["stages"] = json::array();
  StageClock clock(stages);
  clock.add("config", opts.configSeconds);

  // The render job; with a noise budget also the sensor, before the render.
  std::shared_ptr<const Sensor> budgetSensor;
  const FrameJob job = makeFrameJob(cfg, &clock, &budgetSensor);
  const WavelengthGrid& grid = job.grid();
  const Camera& camera = *job.camera;
  const SamplingSettings& rs = job.sampling;

  std::unique_ptr<OutputDir> outPtr = openOutput(opts.outDir);
  OutputDir& out = *outPtr;
  Progress progress("render", static_cast<uint64_t>(job.tileCount()), Progress::stderrIsTty());
  const RenderedFrame frame = renderFrame(job, opts.threads, [&](uint64_t tiles, uint64_t samples) {
    progress.advance(tiles, samples);
  });
  progress.finish();
  clock.add(frame.stages);
  const IrradianceImage& img = frame.image;
  const RenderStats& stats = frame.stats;
  const BandValues photopic = photopicWeights(grid);
  json outputs = json::array();
  if (cfg.output.irradianceExr) {
    clock.run("write_exr", [&] { writeIrradianceExr(out.stage("irradiance.exr"), img, grid, photopic, opts.threads); });
    outputs.push_back("irradiance.exr");
  }
  if (cfg.sensorEnabled) {
    runSensorStage(cfg, img, grid, opts.threads, out, clock, meta, outputs, std::move(budgetSensor));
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
      {"roi_px", cfg.pixels.hasRoi() ? json{cfg.pixels.roiX0, cfg.pixels.roiY0, cfg.pixels.roiWidth,
                                                cfg.pixels.roiHeight}
                                          : json{0, 0, cfg.pixels.width, cfg.pixels.height}},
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
                    {"pixel_pitch_m", {cfg.pixels.pitchX_m, cfg.pixels.pitchY_m}},
                    {"fill_factor", cfg.pixels.fillFactor},
                    {"image_distance_m", camera.imageDistance_m()}};
  if (camera.samplesAperture()) {
    // Depth of field for a circle of confusion of two pixel pitches.
    const double coc = 2.0 * std::max(cfg.pixels.pitchX_m, cfg.pixels.pitchY_m);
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
                      {"threads", opts.threads},
                      {"max_bounces", rs.integrator.maxBounces},
                      {"max_bounces_source", cfg.render.maxBounces < 0 ? "auto" : "render.max_bounces"},
                      {"mis", job.scene->hasSampledEmitters()},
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
    meta["sampling"]["adaptive"] = {{"criterion", job.noiseBudget.enabled() ? "noise budget" : "target relative error"},
                                    {"noise_budget", cfg.render.noiseBudget},
                                    {"target_relative_error", rs.targetRelativeError},
                                    {"estimated_seconds_at_fixed_spp_max", mean > 0 ? renderSeconds * hi / mean : 0.0},
                                    {"estimated_seconds_saved", mean > 0 ? renderSeconds * (hi / mean - 1.0) : 0.0},
                                    {"time_saved_basis", "a fixed-spp render needs spp_max in every pixel to meet the same criterion everywhere"},
                                    {"max_spp", rs.maxSpp},
                                    {"max_seconds", rs.maxSeconds},
                                    {"stopped_by", stats.adaptiveStop},
                                    {"spp_min", lo}, {"spp_mean", mean}, {"spp_max", hi},
                                    {"fraction_of_pixels_at_target", job.noiseBudget.enabled() || !img.pixels() ? json(nullptr) : json(static_cast<double>(reached) / img.pixels())},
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
  const int expectW = cfg.pixels.hasRoi() ? cfg.pixels.roiWidth : cfg.pixels.width;
  const int expectH = cfg.pixels.hasRoi() ? cfg.pixels.roiHeight : cfg.pixels.height;
  if (exr.width != expectW || exr.height != expectH)
    throw ConfigError(fmt::format("{}: the image is {}x{} px but sensor.{} is [{}, {}]", exrPath, exr.width, exr.height,
                                  cfg.pixels.hasRoi() ? "roi_px size" : "resolution_px", expectW, expectH));
  const WavelengthGrid grid(lowerIt->second.front(), upperIt->second.back(), bands);
  for (int b = 0; b < bands; ++b)
    if (std::abs(grid.lower_nm(b) - lowerIt->second[b]) > 1e-3 || std::abs(grid.upper_nm(b) - upperIt->second[b]) > 1e-3)
      throw ConfigError(fmt::format("{}: the bands are not an even split of {}–{} nm", exrPath,
                                    lowerIt->second.front(), upperIt->second.back()));
  const size_t n = static_cast<size_t>(exr.width) * exr.height;
  IrradianceImage image;
  image.width = exr.width;
  image.height = exr.height;
  image.bands = bands;
  std::vector<float>& E = image.E;
  E.resize(n * bands);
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
  runSensorStage(sensorCfg, image, grid, opts.threads, out, clock, meta, outputs);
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
