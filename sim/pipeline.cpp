#include "sim/pipeline.h"

#include "scene/medium.h"

#include <chrono>
#include <cctype>
#include <cmath>
#include <fmt/format.h>
#include <glm/geometric.hpp>
#include <fstream>
#include <functional>
#include <set>
#include <nlohmann/json.hpp>
#include <spdlog/spdlog.h>

#include "generated/version.h"
#include "sim/dng.h"
#include "core/photometry.h"
#include "optics/camera_metadata.h"
#include "render/frame_job.h"
#include "render/render_metadata.h"
#include "scene/medium.h"
#include "sensor/sensor.h"
#include "sensor/sensor_metadata.h"
#include "sim/cam/controls.h"
#include "sim/exr_io.h"
#include "sim/frame.h"
#include "sim/finite_json.h"
#include "sim/output_dir.h"
#include "sim/preview.h"
#include "sim/progress.h"
#include "sim/raw_preview.h"
#include "sim/spectral_reach.h"
#include "sim/stage_clock.h"
#include "scene/motion.h"
#include "sim/sequence.h"

namespace camsim {

using nlohmann::json;

namespace {

// Where the grid's upper edge came from, the range radiometric inputs are totals over, and how
// much of each channel's signal lies outside the grid; a warning when that is more than 1 %.
void addSpectralReach(json& g, const Config& cfg, const WavelengthGrid& grid) {
  const RenderDesc& d = cfg.render;
  g["max_source"] = d.wavelengthMaxAuto ? "auto: as far as the sensor's QE × IR-cut (through the lens) sees the lights (at most 0.1 % of any light's signal beyond)"
                                        : "render.wavelength_max_nm";
  g["radiometric_reference_nm"] = {grid.referenceMin_nm(), grid.referenceMax_nm()};
  const SignalOutside out = signalOutsideGrid(cfg.scene, cfg.sensor, cfg.camera.transmittance, grid.min_nm(), grid.max_nm());
  const std::vector<std::string> names = cfg.sensor.qe.size() == 3 ? std::vector<std::string>{"R", "G", "B"}
                                                                    : std::vector<std::string>{"mono"};
  json f = json::object(), from = json::object();
  for (size_t c = 0; c < out.fraction.size() && c < names.size(); ++c) {
    f[names[c]] = out.fraction[c];
    if (!out.worst[c].empty()) from[names[c]] = out.worst[c];  // absent when nothing lies outside
    if (out.fraction[c] > 0.01)
      spdlog::warn("{:.1f} % of the {} channel's signal from {} falls outside the {:g}–{:g} nm wavelength grid and is not "
                   "simulated{}",
                   100.0 * out.fraction[c], names[c], out.worst[c], grid.min_nm(), grid.max_nm(),
                   d.wavelengthMaxAuto ? " (the automatic grid stops at 64 bands)" : ": raise render.wavelength_max_nm, or set it to auto");
  }
  g["signal_outside_grid"] = f;
  g["signal_outside_grid_from"] = from;
  g["signal_outside_grid_means"] =
      "per channel, the largest share of any light's signal (QE x IR-cut x lens transmittance x photons of its spectrum, 200-2500 nm, "
      "reflectances taken as flat) that lies outside the grid and is not simulated";
}

// Writes metadata (finite numbers only) as indented JSON to `path`, named `name` in errors.
void writeMetadataFile(const json& meta, const std::string& path, const std::string& name) {
  requireFiniteJson(meta, name);
  std::ofstream f(path);
  f << meta.dump(2, ' ', false, json::error_handler_t::replace) << "\n";
  if (!f) throw OutputWriteError("cannot write " + name);
}

// Writes metadata.json (timed, with the run's wall time) and moves every output into place.
void finishRun(json& meta, StageClock& clock, OutputDir& out, const RunOptions& opts,
               std::chrono::steady_clock::time_point t0) {
  clock.run("metadata", [&] {
    meta["wall_seconds"] = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count() + opts.configSeconds;
    writeMetadataFile(meta, out.stage("metadata.json"), "metadata.json");
  });
  commitOutputFolder(out, opts.outDir);
}

// The sensor's state under libcamera's control names and units (SensorBlackLevels on a 16-bit
// scale, ColourGains red and blue).
json libcameraControls(const SensorDesc& d, const ColourRendering& cr) {
  const int black16 = static_cast<int>(std::lround(d.blackLevel_DN * std::ldexp(1.0, 16 - d.adcBits)));
  return {{"ExposureTime", static_cast<int64_t>(std::llround(d.exposureTime_s * 1e6))},
          {"AnalogueGain", d.analogueGain},
          {"SensorBlackLevels", {black16, black16, black16, black16}},
          {"ColourGains", {cr.whiteBalance[0], cr.whiteBalance[2]}},
          {"SensorTemperature", d.temperature_C}};
}

// The first keys of metadata.json: the version and the config's source.
json metadataHeader(const Config& cfg) { return {{"camsim_version", CAMSIM_VERSION}, {"config_source", cfg.source}}; }

// The sensor's part of metadata.json: the sensor, its colour rendering, libcamera's view of it.
void addSensorMetadata(json& meta, const Config& cfg, const Sensor& sensor, uint64_t frameSeed, const RawFrame& raw,
                       const ColourRendering& cr) {
  json& sm = meta["sensor"] = sensorMetadata(sensor, frameSeed, raw);
  sm["white_balance_gains"] = cr.whiteBalance;
  sm["colour_matrix_camera_to_srgb"] = cr.cameraToSrgb;
  meta["libcamera_controls"] = libcameraControls(cfg.sensor, cr);
  // libcamera's properties of this frame: its pattern as seen from its first pixel.
  meta["libcamera_properties"] = {
      {"ColorFilterArrangement", cam::properties::colorFilterArrangementOf(sensor.frameCfa())},
      {"ColorFilterArrangement_name", cfaName(sensor.frameCfa())}};
}

// The sensor stage on band irradiance E: raw.png, preview.png, electrons.exr, metadata.
void runSensorStage(const Config& cfg, const IrradianceImage& image, const WavelengthGrid& grid, int threads,
                    OutputDir& out, StageClock& clock, json& meta, json& outputs,
                    std::shared_ptr<const Sensor> sensor = nullptr, const std::string& prefix = "") {
  const uint64_t frameSeed = frameSeedOf(cfg);
  if (!sensor)
    clock.run("sensor_setup", [&] { sensor = std::make_shared<const Sensor>(cfg.sensor, cfg.pixels, grid); });
  const ExposedFrame exposed = clock.run("sensor_expose", [&] {
    return exposeFrame(*sensor, image, frameSeed, threads, cfg.output.electronsExr);
  });
  const RawFrame& raw = exposed.raw;
  const std::vector<float>& meanE = exposed.electrons;
  if (cfg.output.rawPng) {
    clock.run("write_raw", [&] { writeRawPng(out.stage(prefix + "raw.png"), raw, *sensor); });
    outputs.push_back(prefix + "raw.png");
  }
  ColourRendering cr;
  if (cfg.output.previewPng) {
    clock.run("preview", [&] {
      cr = colourRendering(*sensor, grid);
      writeRawPreview(out.stage(prefix + "preview.png"), raw, *sensor, cr);
    });
    outputs.push_back(prefix + "preview.png");
  }
  json dngMeta;
  if (cfg.output.dng) {
    clock.run("write_dng", [&] {
      if (!cfg.output.previewPng) cr = colourRendering(*sensor, grid);
      const DngDescription dd = dngDescription(*sensor, grid, cr);
      writeDng(out.stage(prefix + "raw.dng"), raw, dd);
      dngMeta = {{"iso_saturation_speed", dd.isoSpeed},
                 {"as_shot_neutral", dd.asShotNeutral},
                 {"model", dd.model}};
      if (dd.cfa != Cfa::Mono) {
        dngMeta["color_matrix_1"] = dd.xyzToCamera;
        dngMeta["calibration_illuminant_1"] = "D65";
      }
    });
    outputs.push_back(prefix + "raw.dng");
  }
  if (cfg.output.electronsExr) {
    clock.run("write_electrons", [&] {
      writeScalarExr(out.stage(prefix + "electrons.exr"), raw.width, raw.height, meanE, "electrons",
                     "expected electrons per pixel before noise (photo + dark), e-");
    });
    outputs.push_back(prefix + "electrons.exr");
  }
  addSensorMetadata(meta, cfg, *sensor, frameSeed, raw, cr);
  if (!dngMeta.is_null()) meta["dng"] = dngMeta;
}

// Each medium's extinction at 550 nm and the meteorological visibility it gives (Koschmieder,
// 3.912/σ_ext), where it is, and the render's model of it.
json mediaMetadata(const SceneDesc& scene) {
  json arr = json::array();
  for (size_t i = 0; i < scene.media.size(); ++i) {
    const MediumDesc& m = scene.media[i];
    const double sa = m.sigmaA_per_m.eval(550.0), ss = m.sigmaS_per_m.eval(550.0), ext = sa + ss;
    json where = json::array();
    if (scene.sceneMedium == static_cast<int>(i)) where.push_back("the scene");
    for (const auto& s : scene.shapes)
      if (s.interior == static_cast<int>(i)) where.push_back("objects: " + s.name);
    const double v = koschmiederVisibility_m(ext);
    arr.push_back({{"name", m.name},
                   {"sigma_ext_550nm_per_m", ext},
                   {"albedo_550nm", ext > 0.0 ? json(ss / ext) : json(nullptr)},
                   {"visibility_m", std::isfinite(v) ? json(v) : json(nullptr)},
                   {"visibility_means", "meteorological visibility at 550 nm, 3.912 / sigma_ext (Koschmieder: a black "
                                        "object's contrast against the horizon falls to 2 %)"},
                   {"phase_function", {{"model", "Henyey-Greenstein"}, {"g", m.g}}},
                   {"fills", where},
                   {"tracking", m.density ? "heterogeneous: spectral delta tracking (Kutz et al. 2017) against the "
                                            "majorant; ratio tracking on shadow rays"
                                          : "homogeneous: free-flight sampling by one band's sigma_t, balance heuristic "
                                            "over the bands; exact transmittance on shadow rays"}});
    if (m.density) {
      arr.back()["density"] = {{"source", m.density->source},
                               {"voxels", {m.density->n[0], m.density->n[1], m.density->n[2]}},
                               {"voxel_size_m", m.density->voxelSize_m},
                               {"max", m.density->maxValue},
                               {"means", "the coefficients, sigma_ext and visibility are per unit density"}};
    }
  }
  return arr;
}

// What a rendered frame says about itself: the config, camera, grid, sampling, cost, error, ids.
void addRenderMetadata(json& meta, const Config& cfg, const FrameJob& job, const RenderedFrame& frame, int threads,
                       int requested) {
  const Camera& camera = *job.camera;
  const WavelengthGrid& grid = job.grid();
  meta["resolved_config"] = *cfg.resolved;
  meta["intrinsics"] = intrinsicsMetadata(camera);
  meta["pose"] = poseMetadata(camera);
  meta["camera"] = cameraMetadata(camera);
  meta["wavelength_grid"] = wavelengthGridMetadata(
      grid, cfg.render.bands ? "render.bands" : (grid.bands() == 1 ? "every spectrum is flat" : "the scene has non-flat spectra"));
  addSpectralReach(meta["wavelength_grid"], cfg, grid);
  meta["sampling"] = samplingMetadata(job, frame, threads, requested);
  meta["sampling"]["max_bounces_source"] = cfg.render.maxBounces < 0 ? "auto" : "render.max_bounces";
  meta["rays"] = raysMetadata(frame.stats);
  if (job.diffraction)
    meta["diffraction"] = {
        {"kernel_radius_px", frame.diffractionRadius_px},
        {"kernel_energy_min", frame.diffractionKernelEnergy},
        {"kernel_energy_means", "the least fraction of the PSF's energy a band's kernel held; the rest falls beyond it "
                                "(off the sensor, or beyond 10x the radius of 99 % of the Airy energy)"},
        {"roi_margin_px", {frame.diffractionMarginX_px, frame.diffractionMarginY_px}},
        {"roi_margin_means", "columns and rows rendered left of and above a region of interest so that light from "
                             "outside it diffracts in, as in a full frame (cropped off)"}};
  meta["error"] = errorMetadata(job, frame.stats);
  meta["irradiance"] = irradianceMetadata(frame.image, photopicWeights(grid));
  meta["ids"] = idsMetadata(*job.scene);
  if (!cfg.scene.media.empty()) meta["media"] = mediaMetadata(cfg.scene);
}

}  // namespace

namespace {

// One camera's frame into `out` (file names after `prefix`): render, irradiance.exr, the sensor
// stage, and its metadata (without `outputs`, which the caller completes).
RenderedFrame renderCameraInto(const Config& cfg, const FrameJob& job, std::shared_ptr<const Sensor> budgetSensor,
                               OutputDir& out, const std::string& prefix, const RunOptions& opts, json& meta,
                               StageClock& clock, json& outputs, const std::string& label) {
  const WavelengthGrid& grid = job.grid();
  Progress progress(label, static_cast<uint64_t>(job.tileCount()), Progress::stderrIsTty());
  RenderedFrame frame = renderFrame(job, opts.threads, [&](uint64_t tiles, uint64_t samples) {
    progress.advance(tiles, samples);
  });
  progress.finish();
  clock.add(frame.stages);
  const IrradianceImage& img = frame.image;
  if (cfg.output.irradianceExr) {
    clock.run("write_exr", [&] {
      writeIrradianceExr(out.stage(prefix + "irradiance.exr"), img, grid, photopicWeights(grid), opts.threads, job.camera.get());
    });
    outputs.push_back(prefix + "irradiance.exr");
  }
  if (cfg.sensorEnabled) {
    // The AOVs are in irradiance.exr (or not asked for) and nothing after reads them: freed
    // before the sensor's maps and frames are allocated, so that the two never add up in the peak.
    for (std::vector<float>* v : {&frame.image.depth_m, &frame.image.normal}) std::vector<float>().swap(*v);
    for (std::vector<uint32_t>* v : {&frame.image.objectId, &frame.image.materialId}) std::vector<uint32_t>().swap(*v);
    runSensorStage(cfg, img, grid, opts.threads, out, clock, meta, outputs, std::move(budgetSensor), prefix);
  } else if (cfg.output.previewPng) {
    clock.run("preview", [&] { writePreviewPng(out.stage(prefix + "preview.png"), img, grid); });
    outputs.push_back(prefix + "preview.png");
  }
  addRenderMetadata(meta, cfg, job, frame, opts.threads, opts.threadsRequested);
  return frame;
}

RunSummary summaryOf(const FrameJob& job, const RenderedFrame& frame, std::chrono::steady_clock::time_point t0,
                     const OutputDir& out) {
  const IrradianceImage& img = frame.image;
  RunSummary s;
  s.width = img.width;
  s.height = img.height;
  s.bands = img.bands;
  s.spp = job.sampling.spp;
  if (!img.spp.empty()) {
    double m = 0.0;
    for (uint32_t k : img.spp) m += k;
    s.adaptiveMeanSpp = m / img.spp.size();
  }
  s.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  s.rays = frame.stats.rays.total() + frame.stats.aovRays;
  s.meanRelativeStdError = frame.stats.meanRelativeStdError;
  s.outDir = out.dir();
  return s;
}

// The top metadata.json of a run of several frames (a rig's cameras, a sequence's frames)
// beside theirs, and every output moved into place; `s` with the run's wall time.
RunSummary finishCollection(json& top, const Config& cfg, json& outputs, StageClock& clock, OutputDir& out,
                            const RunOptions& opts, std::chrono::steady_clock::time_point t0, RunSummary s) {
  top["resolved_config"] = *cfg.resolved;
  outputs.push_back("metadata.json");
  top["outputs"] = outputs;
  finishRun(top, clock, out, opts, t0);
  s.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return s;
}

// A camera's axes (right, down, forward) and centre in the world.
struct CameraAxes {
  std::array<glm::dvec3, 3> axes;
  glm::dvec3 centre;
};

// Extrinsics from the rig's first camera to each: X_i = R·X_0 + t (OpenCV's stereoCalibrate R, T).
json rigExtrinsics(const Config& cfg, const std::vector<CameraAxes>& cams) {
  json extrinsics = json::array();
  // With R_i's rows camera i's axes in the world and C_i its centre: R = R_i·R_0ᵀ, t = R_i·(C_0 − C_i).
  const CameraAxes& c0 = cams[0];
  for (size_t i = 0; i < cams.size(); ++i) {
    const CameraAxes& ci = cams[i];
    std::array<std::array<double, 3>, 3> R{};
    std::array<double, 3> t{};
    for (int r = 0; r < 3; ++r) {
      for (int c = 0; c < 3; ++c) R[r][c] = glm::dot(ci.axes[r], c0.axes[c]);
      t[r] = glm::dot(ci.axes[r], c0.centre - ci.centre);
    }
    const double angle = std::acos(std::clamp((R[0][0] + R[1][1] + R[2][2] - 1.0) / 2.0, -1.0, 1.0)) * 180.0 / 3.14159265358979323846;
    extrinsics.push_back({{"from", cfg.rig[0].name}, {"to", cfg.rig[i].name}, {"R", R}, {"t_m", t},
                          {"baseline_m", glm::length(ci.centre - c0.centre)}, {"rotation_deg", angle}});
  }
  return extrinsics;
}

// A rig: the scene built once, then each camera into its own folder, with the rig's metadata
// (each camera's pose and the extrinsics between them) beside them.
RunSummary runRigRender(const Config& cfg, const RunOptions& opts) {
  const auto t0 = std::chrono::steady_clock::now();
  json top = metadataHeader(cfg);
  json& stages = top["stages"] = json::array();
  StageClock clock(stages);
  clock.add("config", opts.configSeconds);
  std::unique_ptr<OutputDir> outPtr = openOutputFolder(opts.outDir);
  OutputDir& out = *outPtr;
  std::shared_ptr<const Sensor> budget0;
  const FrameJob first = makeFrameJob(*cfg.rig[0].config, &clock, &budget0);
  json outputs = json::array(), cameras = json::array();
  RunSummary s;
  std::vector<std::shared_ptr<const Camera>> rigCameras;
  for (size_t i = 0; i < cfg.rig.size(); ++i) {
    const RigCamera& rc = cfg.rig[i];
    const Config& ci = *rc.config;
    const auto tc = std::chrono::steady_clock::now();
    json meta = metadataHeader(ci);
    json& camStages = meta["stages"] = json::array();
    StageClock camClock(camStages);
    std::shared_ptr<const Sensor> budget = i == 0 ? budget0 : nullptr;
    const FrameJob job = i == 0 ? first : makeFrameJob(ci, &camClock, &budget, first.scene);
    const std::string prefix = rc.name + "/";
    json camOutputs = json::array();
    const RenderedFrame frame =
        renderCameraInto(ci, job, budget, out, prefix, opts, meta, camClock, camOutputs, "render " + rc.name);
    meta["rig_camera"] = {{"name", rc.name}, {"index", i}, {"offset_m", rc.offset_m}, {"rotate_deg", rc.rotate_deg}};
    camOutputs.push_back(prefix + "metadata.json");
    meta["outputs"] = camOutputs;
    for (const auto& o : camOutputs) outputs.push_back(o);
    writeMetadataFile(meta, out.stage(prefix + "metadata.json"), prefix + "metadata.json");
    rigCameras.push_back(job.camera);
    cameras.push_back({{"name", rc.name}, {"folder", rc.name}, {"pose", meta["pose"]}, {"intrinsics", meta["intrinsics"]}});
    clock.add("camera " + rc.name, std::chrono::duration<double>(std::chrono::steady_clock::now() - tc).count());
    if (i == 0) s = summaryOf(job, frame, t0, out);
  }
  std::vector<CameraAxes> axes;
  for (const auto& c : rigCameras) axes.push_back({{c->right(), c->down(), c->axis()}, c->position()});
  const json extrinsics = rigExtrinsics(cfg, axes);
  top["rig"] = {{"cameras", cameras},
                {"extrinsics", extrinsics},
                {"convention", "X_to = R * X_from + t, camera frames as OpenCV's (x right, y down, z forward), metres; "
                               "cv::stereoCalibrate's R and T from the first camera to each"}};
  return finishCollection(top, cfg, outputs, clock, out, opts, t0, s);
}

// A sequence frame's timing in its metadata.json ("frame").
json frameTimingMetadata(const SequenceRenderer& frames, const SequenceFrame& f, double duration) {
  const SensorDesc::Readout& ro = frames.config().sensor.readout;
  const int rows = frames.rows();
  const double shift = frames.rowShift_s();
  return {{"index", f.index},
          {"start_s", f.start_s},
          {"mid_exposure_s", f.mid_s},
          {"frame_duration_s", duration},
          {"exposure_s", f.exposure_s},
          {"first_row_exposure_s", {f.start_s, f.start_s + f.exposure_s}},
          {"last_row_exposure_s", {f.start_s + shift * (rows - 1), f.start_s + shift * (rows - 1) + f.exposure_s}},
          {"shutter", ro.rolling ? "rolling" : "global"},
          {"line_time_s", ro.lineTime_s},
          {"readout_s", rows * ro.lineTime_s},
          {"motion_blur", frames.config().sequence.motionBlur},
          {"camera_moves", f.timing().cameraMoves},
          {"moving_objects", frames.movingObjects()},
          {"pose_tum", tumLine(f.mid_s, f.pose)},
          {"pose_means", "pose: the camera at mid_exposure_s; rays of row y at time t use the camera's pose at t"}};
}

// A sequence: the scene (and the BVH of its still parts) built once, then each frame with the
// moving objects placed over its exposure, the camera at its pose, and its own seeds, into
// frames/NNNNNN/; trajectory.txt (TUM) holds the camera's ground-truth pose at each frame's
// mid-exposure, metadata.json the sequence. A rig's cameras ride the moving rig frame, each into
// <name>/frames/NNNNNN/ with its own <name>/trajectory.txt, frame by frame.
RunSummary runSequenceRender(const Config& cfg, const RunOptions& opts) {
  const auto t0 = std::chrono::steady_clock::now();
  const SequenceDesc& seq = cfg.sequence;
  json top = metadataHeader(cfg);
  json& stages = top["stages"] = json::array();
  StageClock clock(stages);
  clock.add("config", opts.configSeconds);
  // One camera, or the rig's: each with its folder and its place on the rig (camera section) frame.
  struct SeqCamera {
    std::string prefix;
    std::unique_ptr<SequenceRenderer> frames;
    std::string trajectory;
    json list = json::array();
  };
  std::vector<SeqCamera> cams;
  if (cfg.rig.empty()) {
    cams.push_back({"", std::make_unique<SequenceRenderer>(cfg, &clock), "", json::array()});
  } else {
    const std::shared_ptr<Scene> scene = SequenceRenderer::buildScene(*cfg.rig[0].config, &clock);
    for (const RigCamera& rc : cfg.rig)
      cams.push_back({rc.name + "/", std::make_unique<SequenceRenderer>(*rc.config, scene, rigOffsetOf(cfg, rc)), "", json::array()});
  }
  std::unique_ptr<OutputDir> outPtr = openOutputFolder(opts.outDir);
  OutputDir& out = *outPtr;
  const SensorDesc::Readout& ro = cfg.sensor.readout;
  json outputs = json::array();
  RunSummary s;
  double span = 0.0;
  for (int k = 0; k < seq.frames; ++k) {
    const auto tf = std::chrono::steady_clock::now();
    for (SeqCamera& cam : cams) {
      SequenceRenderer& frames = *cam.frames;
      json frameStages = json::array();
      StageClock frameClock(frameStages);
      SequenceFrame f = frames.prepare(k, &frameClock);
      span = f.span_s;
      json meta = metadataHeader(f.config);
      meta["stages"] = frameStages;
      StageClock renderClock(meta["stages"]);
      const std::string folder = cam.prefix + fmt::format("frames/{:06d}", k), prefix = folder + "/";
      json frameOutputs = json::array();
      const RenderedFrame frame = renderCameraInto(f.config, f.job, f.budgetSensor, out, prefix, opts, meta, renderClock, frameOutputs,
                                                   fmt::format("{}frame {}/{}", cam.prefix, k + 1, seq.frames));
      const double duration = sequenceFrameDuration_s(frames.config(), k);
      if (seq.flowExr) {
        // Ground truth motion to the next frame (past the last: one frame duration on).
        renderClock.run("flow", [&] {
          const SequenceRenderer::Flow fl = frames.flow(f, f.start_s + duration, opts.threads);
          writeFloatChannelsExr(out.stage(prefix + "flow.exr"), fl.width, fl.height,
                                {{"flow.u", &fl.u}, {"flow.v", &fl.v}, {"flow.valid", &fl.valid}, {"sceneflow.Z", &fl.depthNext}},
                                "flow.u, flow.v: px to the next frame (x right, y down); flow.valid: 1 where the pixel sees a "
                                "surface in front of the next camera; sceneflow.Z: that point's depth in the next frame, m");
        });
        frameOutputs.push_back(prefix + "flow.exr");
      }
      meta["frame"] = frameTimingMetadata(frames, f, duration);
      frameOutputs.push_back(prefix + "metadata.json");
      meta["outputs"] = frameOutputs;
      for (const auto& o : frameOutputs) outputs.push_back(o);
      writeMetadataFile(meta, out.stage(prefix + "metadata.json"), prefix + "metadata.json");
      cam.trajectory += tumLine(f.mid_s, f.pose) + "\n";
      cam.list.push_back({{"index", k}, {"folder", folder}, {"start_s", f.start_s}, {"mid_exposure_s", f.mid_s},
                          {"frame_duration_s", duration}});
      if (k == 0 && &cam == &cams.front()) s = summaryOf(f.job, frame, t0, out);
    }
    clock.add(fmt::format("frame {}", k), std::chrono::duration<double>(std::chrono::steady_clock::now() - tf).count());
  }
  clock.run("write_trajectory", [&] {
    for (const SeqCamera& cam : cams) {
      std::ofstream f(out.stage(cam.prefix + "trajectory.txt"));
      f << "# camsim ground truth: the camera's pose at each frame's mid-exposure (the middle of its rows' exposures)\n"
           "# TUM format: timestamp tx ty tz qx qy qz qw; camera frame x right, y down, z forward (OpenCV), "
           "camera to world, metres, seconds\n"
        << cam.trajectory;
      if (!f) throw OutputWriteError("cannot write " + cam.prefix + "trajectory.txt");
      outputs.push_back(cam.prefix + "trajectory.txt");
    }
  });
  top["sequence"] = {
      {"frames", cams.front().list},
      {"frame_count", seq.frames},
      {"fps", seq.frameTimes_s.empty() ? json(seq.fps) : json("frame_times_s")},
      {"shutter", ro.rolling ? "rolling" : "global"},
      {"line_time_s", ro.lineTime_s},
      {"exposure_s", cfg.sensor.exposureTime_s},
      {"ray_time_span_s", span},
      {"motion_blur", seq.motionBlur},
      {"camera_motion", cfg.cameraMotion != nullptr},
      {"moving_objects", cams.front().frames->movingObjects()},
      {"still_geometry_built", "once, in stage scene_build; each frame places only the moving objects' instances"},
      {"trajectory", cams.front().prefix + "trajectory.txt"}};
  if (!cfg.rig.empty()) {
    // The cameras ride the rig rigidly: their extrinsics are those of the first frame.
    json cameras = json::array();
    std::vector<CameraAxes> axes;
    for (size_t i = 0; i < cams.size(); ++i) {
      const Pose p = cameraPoseOf(cfg.rig[i].config->camera);
      axes.push_back({{p.q.rotate({1, 0, 0}), p.q.rotate({0, 1, 0}), p.q.rotate({0, 0, 1})}, p.t});
      cameras.push_back({{"name", cfg.rig[i].name}, {"folder", cfg.rig[i].name}, {"frames", cams[i].list},
                         {"trajectory", cams[i].prefix + "trajectory.txt"}});
    }
    top["rig"] = {{"cameras", cameras},
                  {"extrinsics", rigExtrinsics(cfg, axes)},
                  {"convention", "X_to = R * X_from + t, camera frames as OpenCV's (x right, y down, z forward), metres; "
                                 "cv::stereoCalibrate's R and T from the first camera to each; fixed on the moving rig"}};
  }
  return finishCollection(top, cfg, outputs, clock, out, opts, t0, s);
}

}  // namespace

RunSummary runRender(const Config& cfg, const RunOptions& opts) {
  if (cfg.sequence.enabled) return runSequenceRender(cfg, opts);  // one camera or a rig
  if (!cfg.rig.empty()) return runRigRender(cfg, opts);
  const auto t0 = std::chrono::steady_clock::now();
  json meta = metadataHeader(cfg);
  json& stages = meta["stages"] = json::array();
  StageClock clock(stages);
  clock.add("config", opts.configSeconds);
  // The render job; with a noise budget also the sensor, before the render.
  std::shared_ptr<const Sensor> budgetSensor;
  const FrameJob job = makeFrameJob(cfg, &clock, &budgetSensor);
  std::unique_ptr<OutputDir> outPtr = openOutputFolder(opts.outDir);
  OutputDir& out = *outPtr;
  json outputs = json::array();
  const RenderedFrame frame = renderCameraInto(cfg, job, std::move(budgetSensor), out, "", opts, meta, clock, outputs, "render");
  outputs.push_back("metadata.json");
  meta["outputs"] = outputs;
  finishRun(meta, clock, out, opts, t0);
  return summaryOf(job, frame, t0, out);
}

IrradianceInput readIrradianceInput(const Config& cfg, const std::string& exrPath) {
  IrradianceInput in;
  ExrChannels exr;
  try {
    exr = readExr(exrPath, cfg.render.memoryLimit_MiB);
  } catch (const std::exception& e) {
    throw ConfigError(fmt::format("{}: cannot read the irradiance EXR: {}", exrPath, e.what()));
  }
  // The EXR must be one of ours and fit the configured sensor.
  const auto lowerIt = exr.floatVectorAttributes.find("camsim.band_lower_nm");
  const auto upperIt = exr.floatVectorAttributes.find("camsim.band_upper_nm");
  if (lowerIt == exr.floatVectorAttributes.end() || upperIt == exr.floatVectorAttributes.end() ||
      lowerIt->second.empty() || lowerIt->second.size() != upperIt->second.size())
    throw ConfigError(fmt::format("{}: not a camsim irradiance EXR (no camsim.band_lower_nm/upper_nm attributes)", exrPath));
  const int bands = static_cast<int>(lowerIt->second.size());
  if (bands > 64) throw ConfigError(fmt::format("{}: {} bands; camsim renders at most 64", exrPath, bands));
  // The band edges: finite, increasing, contiguous, inside the range a render may have.
  for (int b = 0; b < bands; ++b) {
    const float lo = lowerIt->second[b], hi = upperIt->second[b];
    if (!(std::isfinite(lo) && std::isfinite(hi) && lo < hi && lo >= 200.0f && hi <= 2500.0f))
      throw ConfigError(fmt::format("{}: band {} spans {}–{} nm; band edges must be finite, increasing and within "
                                    "200–2500 nm (camsim.band_lower_nm/upper_nm)",
                                    exrPath, b, lo, hi));
    if (b > 0 && std::abs(lo - upperIt->second[b - 1]) > 1e-3f)
      throw ConfigError(fmt::format("{}: band {} starts at {} nm but band {} ends at {} nm; the bands must be contiguous",
                                    exrPath, b, lo, b - 1, upperIt->second[b - 1]));
  }
  // The layers: the bands, and only what camsim writes beside them.
  static const std::set<std::string> kKnown = {"Y", "var.E", "depth.Z", "N.X", "N.Y", "N.Z", "id.object", "id.material", "spp"};
  for (const auto& [name, data] : exr.channels) {
    (void)data;
    const bool band = name.size() == 5 && name.rfind("E.b", 0) == 0 && std::isdigit(static_cast<unsigned char>(name[3])) &&
                      std::isdigit(static_cast<unsigned char>(name[4]));
    if (band ? std::stoi(name.substr(3)) >= bands : !kKnown.count(name))
      throw ConfigError(fmt::format("{}: unexpected channel '{}' (the header lists {} bands, E.b00…E.b{:02d})", exrPath,
                                    name, bands, bands - 1));
  }
  for (int b = 0; b < bands; ++b)
    if (!exr.channels.count(fmt::format("E.b{:02d}", b)))
      throw ConfigError(fmt::format("{}: channel E.b{:02d} is missing (the header lists {} bands)", exrPath, b, bands));
  const int expectW = cfg.pixels.hasRoi() ? cfg.pixels.roiWidth : cfg.pixels.width;
  const int expectH = cfg.pixels.hasRoi() ? cfg.pixels.roiHeight : cfg.pixels.height;
  if (exr.width != expectW || exr.height != expectH)
    throw ConfigError(fmt::format("{}: the image is {}x{} px but sensor.{} is [{}, {}]", exrPath, exr.width, exr.height,
                                  cfg.pixels.hasRoi() ? "roi_px size" : "resolution_px", expectW, expectH));
  in.grid = WavelengthGrid(lowerIt->second.front(), upperIt->second.back(), bands);
  const WavelengthGrid& grid = in.grid;
  for (int b = 0; b < bands; ++b)
    if (std::abs(grid.lower_nm(b) - lowerIt->second[b]) > 1e-3 || std::abs(grid.upper_nm(b) - upperIt->second[b]) > 1e-3)
      throw ConfigError(fmt::format("{}: the bands are not an even split of {}–{} nm", exrPath,
                                    lowerIt->second.front(), upperIt->second.back()));
  const size_t n = static_cast<size_t>(exr.width) * exr.height;
  IrradianceImage& image = in.image;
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
  in.lower_nm = lowerIt->second;
  in.upper_nm = upperIt->second;
  return in;
}

RunSummary runExpose(const Config& cfg, const std::string& exrPath, const RunOptions& opts) {
  const auto t0 = std::chrono::steady_clock::now();
  json meta = metadataHeader(cfg);
  meta["irradiance_source"] = exrPath;
  json& stages = meta["stages"] = json::array();
  StageClock clock(stages);
  clock.add("config", opts.configSeconds);
  IrradianceInput in;
  clock.run("read_exr", [&] { in = readIrradianceInput(cfg, exrPath); });
  const IrradianceImage& image = in.image;
  const WavelengthGrid& grid = in.grid;
  const int bands = image.bands;
  std::unique_ptr<OutputDir> outPtr = openOutputFolder(opts.outDir);
  OutputDir& out = *outPtr;
  json outputs = json::array();
  Config sensorCfg = cfg;
  sensorCfg.sensorEnabled = true;
  runSensorStage(sensorCfg, image, grid, opts.threads, out, clock, meta, outputs);
  outputs.push_back("metadata.json");
  meta["resolved_config"] = *cfg.resolved;
  meta["wavelength_grid"] = {{"bands", bands}, {"lower_nm", in.lower_nm}, {"upper_nm", in.upper_nm},
                             {"reason", "from the irradiance EXR"}};
  meta["outputs"] = outputs;
  finishRun(meta, clock, out, opts, t0);
  RunSummary s;
  s.width = image.width;
  s.height = image.height;
  s.bands = bands;
  s.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  s.outDir = out.dir();
  return s;
}

namespace {

// The sensor stage in memory: the raw frame, the expected electrons, the preview, metadata.
void exposeInto(InMemoryFrame& f, const Config& cfg, std::shared_ptr<const Sensor> sensor, int threads, json& meta) {
  const uint64_t frameSeed = frameSeedOf(cfg);
  if (!sensor) sensor = std::make_shared<const Sensor>(cfg.sensor, cfg.pixels, f.grid);
  ExposedFrame exposed = exposeFrame(*sensor, f.image, frameSeed, threads, true);
  const ColourRendering cr = colourRendering(*sensor, f.grid);
  f.previewBgr = rawPreviewBgr(exposed.raw, *sensor, cr);
  addSensorMetadata(meta, cfg, *sensor, frameSeed, exposed.raw, cr);
  f.raw = std::move(exposed.raw);
  f.electrons = std::move(exposed.electrons);
  f.sensorRan = true;
}

}  // namespace

namespace {

// A frame job rendered and exposed in memory, as renderCameraInto does to files; `extra` adds
// to the metadata and the frame before the metadata is sealed.
InMemoryFrame renderJobInMemory(const Config& cfg, FrameJob job, std::shared_ptr<const Sensor> budgetSensor, json meta,
                                int threads, const std::atomic<bool>* interrupt,
                                const std::function<void(json&, InMemoryFrame&)>& extra = {}) {
  const auto t0 = std::chrono::steady_clock::now();
  StageClock clock(meta["stages"]);
  job.sampling.interrupt = interrupt;
  RenderedFrame frame = renderFrame(job, threads);
  clock.add(frame.stages);
  addRenderMetadata(meta, cfg, job, frame, threads, threads);
  InMemoryFrame f;
  f.grid = job.grid();
  f.summary.width = frame.image.width;
  f.summary.height = frame.image.height;
  f.summary.bands = frame.image.bands;
  f.summary.spp = job.sampling.spp;
  f.summary.rays = frame.stats.rays.total() + frame.stats.aovRays;
  f.summary.meanRelativeStdError = frame.stats.meanRelativeStdError;
  f.image = std::move(frame.image);
  if (cfg.sensorEnabled) {
    clock.run("sensor", [&] { exposeInto(f, cfg, std::move(budgetSensor), threads, meta); });
  } else {
    clock.run("preview", [&] { f.previewBgr = previewBgr(f.image, f.grid); });
  }
  if (extra) extra(meta, f);
  meta["outputs"] = json::array();
  f.summary.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  meta["wall_seconds"] = f.summary.seconds;
  requireFiniteJson(meta, "metadata");
  f.metadataJson = meta.dump(-1, ' ', false, json::error_handler_t::replace);
  return f;
}

}  // namespace

InMemoryFrame renderInMemory(const Config& cfg, int threads, const std::atomic<bool>* interrupt) {
  if (cfg.sequence.enabled)
    throw ConfigError(fmt::format("{}: sequence: one frame is rendered in memory, and this config defines a sequence of {} "
                                  "frames; iterate it (camsim.Sequence in Python, SequenceInMemory in C++)",
                                  cfg.source, cfg.sequence.frames));
  json meta = metadataHeader(cfg);
  json& stages = meta["stages"] = json::array();
  StageClock clock(stages);
  std::shared_ptr<const Sensor> budgetSensor;
  FrameJob job = makeFrameJob(cfg, &clock, &budgetSensor);
  return renderJobInMemory(cfg, std::move(job), std::move(budgetSensor), std::move(meta), threads, interrupt);
}

struct SequenceInMemory::Impl {
  Config cfg;
  std::vector<std::string> names;                       // a rig's cameras; empty for one camera
  std::vector<std::unique_ptr<SequenceRenderer>> cams;  // one, or the rig's over one scene
  int threads;
  int next = 0;
  Impl(const Config& c, int t) : cfg(c), threads(t) {
    if (cfg.rig.empty()) {
      cams.push_back(std::make_unique<SequenceRenderer>(cfg));
      return;
    }
    const std::shared_ptr<Scene> scene = SequenceRenderer::buildScene(*cfg.rig[0].config);
    for (const RigCamera& rc : cfg.rig) {
      names.push_back(rc.name);
      cams.push_back(std::make_unique<SequenceRenderer>(*rc.config, scene, rigOffsetOf(cfg, rc)));
    }
  }
};

SequenceInMemory::SequenceInMemory(const Config& cfg, int threads) {
  if (!cfg.sequence.enabled) throw ConfigError(fmt::format("{}: sequence: the config defines no sequence", cfg.source));
  impl_ = std::make_unique<Impl>(cfg, threads);
}
SequenceInMemory::~SequenceInMemory() = default;
int SequenceInMemory::frames() const { return impl_->cfg.sequence.frames; }
int SequenceInMemory::next() const { return impl_->next; }
const std::vector<std::string>& SequenceInMemory::cameras() const { return impl_->names; }

InMemoryFrame SequenceInMemory::render(const std::atomic<bool>* interrupt) {
  if (!impl_->names.empty())
    throw std::logic_error("a rig's sequence renders every camera's frame at once: renderCameras()");
  return std::move(renderCameras(interrupt).front());
}

std::vector<InMemoryFrame> SequenceInMemory::renderCameras(const std::atomic<bool>* interrupt) {
  Impl& m = *impl_;
  if (m.next >= m.cfg.sequence.frames) throw std::out_of_range("the sequence has no more frames");
  std::vector<InMemoryFrame> out;
  for (size_t c = 0; c < m.cams.size(); ++c) {
    // Each camera in turn, over the one scene: prepare() places its moving objects for this frame.
    SequenceRenderer& frames = *m.cams[c];
    SequenceFrame f = frames.prepare(m.next);
    json meta = metadataHeader(f.config);
    meta["stages"] = json::array();
    if (!m.names.empty()) meta["rig_camera"] = {{"name", m.names[c]}, {"index", c}};
    const double duration = sequenceFrameDuration_s(frames.config(), f.index);
    out.push_back(renderJobInMemory(f.config, f.job, f.budgetSensor, std::move(meta), m.threads, interrupt,
                                    [&](json& md, InMemoryFrame& fr) {
                                      md["frame"] = frameTimingMetadata(frames, f, duration);
                                      if (m.cfg.sequence.flowExr) {
                                        SequenceRenderer::Flow fl = frames.flow(f, f.start_s + duration, m.threads);
                                        fr.flowU = std::move(fl.u);
                                        fr.flowV = std::move(fl.v);
                                        fr.flowValid = std::move(fl.valid);
                                        fr.flowDepthNext = std::move(fl.depthNext);
                                      }
                                    }));
  }
  ++m.next;
  return out;
}

InMemoryFrame exposeInMemory(const Config& cfg, IrradianceImage image, const WavelengthGrid& grid, int threads) {
  const auto t0 = std::chrono::steady_clock::now();
  json meta = metadataHeader(cfg);
  meta["irradiance_source"] = "memory";
  meta["stages"] = json::array();
  InMemoryFrame f;
  f.grid = grid;
  f.image = std::move(image);
  exposeInto(f, cfg, nullptr, threads, meta);
  meta["resolved_config"] = *cfg.resolved;
  std::vector<double> lo, hi;
  for (int b = 0; b < grid.bands(); ++b) lo.push_back(grid.lower_nm(b)), hi.push_back(grid.upper_nm(b));
  meta["wavelength_grid"] = {{"bands", grid.bands()}, {"lower_nm", lo}, {"upper_nm", hi}, {"reason", "given with the irradiance"}};
  meta["outputs"] = json::array();
  f.summary.width = f.image.width;
  f.summary.height = f.image.height;
  f.summary.bands = f.image.bands;
  f.summary.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  meta["wall_seconds"] = f.summary.seconds;
  requireFiniteJson(meta, "metadata");
  f.metadataJson = meta.dump(-1, ' ', false, json::error_handler_t::replace);
  return f;
}

}  // namespace camsim
