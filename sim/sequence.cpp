#include "sim/sequence.h"

#include <fmt/format.h>

#include <stdexcept>

#include "sim/frame.h"

namespace camsim {

namespace {
// The camera pose of a Camera: its centre and the rotation whose columns are its axes.
Pose poseOf(const Camera& c) { return {c.position(), Quat::fromColumns(c.right(), c.down(), c.axis())}; }
}  // namespace

SequenceRenderer::SequenceRenderer(const Config& cfg, StageClock* clock) : cfg_(cfg) {
  auto build = [&] {
    try {
      return std::make_shared<Scene>(cfg.scene, wavelengthGridOf(cfg));
    } catch (const std::runtime_error& e) {
      throw ConfigError(fmt::format("{}: {}", cfg.source, e.what()));
    }
  };
  scene_ = clock ? clock->run("scene_build", build) : build();
}

int SequenceRenderer::rows() const { return cfg_.pixels.hasRoi() ? cfg_.pixels.roiHeight : cfg_.pixels.height; }

double SequenceRenderer::rowShift_s() const { return cfg_.sensor.readout.rolling ? cfg_.sensor.readout.lineTime_s : 0.0; }

int SequenceRenderer::movingObjects() const {
  int n = 0;
  for (const auto& s : cfg_.scene.shapes) n += s.motion.empty() ? 0 : 1;
  return n;
}

SequenceFrame SequenceRenderer::prepare(int index, StageClock* clock) {
  return prepare(index, cfg_.sequence.frameStart_s(index), cfg_.sensor.exposureTime_s, clock);
}

SequenceFrame SequenceRenderer::prepare(int index, double start, double exposure, StageClock* clock) {
  SequenceFrame f;
  f.index = index;
  f.start_s = start;
  f.exposure_s = exposure;
  f.span_s = exposure + rowShift_s() * (rows() - 1);
  f.mid_s = start + 0.5 * f.span_s;
  Config& ck = f.config;
  ck = cfg_;
  ck.sensor.exposureTime_s = exposure;
  ck.render.seed = cfg_.render.seed + static_cast<uint64_t>(index);
  ck.sensor.frameSeed = frameSeedOf(cfg_) + static_cast<uint64_t>(index);
  if (cfg_.cameraMotion) {
    const Pose p = cfg_.cameraMotion->at(f.mid_s);
    ck.camera.position_m = p.t;
    ck.camera.lookAt_m = p.t + p.q.rotate({0, 0, 1});
    ck.camera.up = -p.q.rotate({0, 1, 0});
  }
  if (scene_->hasMovingObjects()) {
    auto place = [&] { scene_->setShutter(start, start + f.span_s); };
    if (clock)
      clock->run("place_moving_objects", place);
    else
      place();
  }
  f.job = makeFrameJob(ck, clock, &f.budgetSensor, scene_);
  auto timing = std::make_shared<FrameTiming>();
  timing->start_s = start;
  timing->span_s = f.span_s;
  timing->exposure_s = exposure;
  timing->lineTime_s = rowShift_s();
  timing->motionBlur = cfg_.sequence.motionBlur;
  timing->camera = cfg_.cameraMotion;
  timing->cameraReference = f.pose = poseOf(*f.job.camera);
  timing->cameraMoves = cfg_.cameraMotion && cfg_.cameraMotion->movesDuring(start, start + f.span_s);
  f.job.sampling.timing = timing;
  return f;
}

double sequenceFrameDuration_s(const Config& cfg, int k) {
  const SequenceDesc& seq = cfg.sequence;
  if (k + 1 < seq.frames) return seq.frameStart_s(k + 1) - seq.frameStart_s(k);
  if (seq.frames > 1) return seq.frameStart_s(k) - seq.frameStart_s(k - 1);
  const int rows = cfg.pixels.hasRoi() ? cfg.pixels.roiHeight : cfg.pixels.height;
  return seq.frameTimes_s.empty() ? 1.0 / seq.fps : cfg.sensor.exposureTime_s + rows * cfg.sensor.readout.lineTime_s;
}

}  // namespace camsim
