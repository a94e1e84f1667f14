#include "core/cpus.h"
#include "sim/sequence.h"

#include <fmt/format.h>
#include <glm/geometric.hpp>
#include <tbb/parallel_for.h>
#include <tbb/task_arena.h>

#include <algorithm>
#include <limits>

#include <stdexcept>

#include "sim/frame.h"

namespace camsim {

namespace {
// The camera pose of a Camera: its centre and the rotation whose columns are its axes.
Pose poseOf(const Camera& c) { return {c.position(), Quat::fromColumns(c.right(), c.down(), c.axis())}; }
}  // namespace

std::shared_ptr<Scene> SequenceRenderer::buildScene(const Config& cfg, StageClock* clock) {
  auto build = [&] {
    try {
      return std::make_shared<Scene>(cfg.scene, wavelengthGridOf(cfg));
    } catch (const std::runtime_error& e) {
      throw ConfigError(fmt::format("{}: {}", cfg.source, e.what()));
    }
  };
  return clock ? clock->run("scene_build", build) : build();
}

SequenceRenderer::SequenceRenderer(const Config& cfg, StageClock* clock) : cfg_(cfg), scene_(buildScene(cfg, clock)) {}

SequenceRenderer::SequenceRenderer(const Config& cfg, std::shared_ptr<Scene> scene, const Pose& offset)
    : cfg_(cfg), scene_(std::move(scene)), offset_(offset) {}

int SequenceRenderer::rows() const { return cfg_.pixels.hasRoi() ? cfg_.pixels.roiHeight : cfg_.pixels.height; }

double SequenceRenderer::rowShift_s() const { return cfg_.sensor.readout.rolling ? cfg_.sensor.readout.lineTime_s : 0.0; }

int SequenceRenderer::movingObjects() const {
  // Shapes and area lights: every object whose geometry is instanced with motion.
  int n = 0;
  for (size_t i = 0; i < scene_->objectCount(); ++i) n += scene_->objectMoves(static_cast<int>(i)) ? 1 : 0;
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
    const Pose p = cfg_.cameraMotion->at(f.mid_s) * offset_;
    ck.camera.position_m = p.t;
    ck.camera.lookAt_m = p.t + p.q.rotate({0, 0, 1});
    ck.camera.up = -p.q.rotate({0, 1, 0});
  }
  if (scene_->hasMovingObjects() || scene_->hasFlicker() || scene_->hasMovingLights()) {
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
  timing->cameraOffset = offset_;
  timing->cameraReference = f.pose = poseOf(*f.job.camera);
  timing->cameraMoves = cfg_.cameraMotion && cfg_.cameraMotion->movesDuring(start, start + f.span_s);
  f.job.sampling.timing = timing;
  return f;
}

SequenceRenderer::Flow SequenceRenderer::flow(const SequenceFrame& f, double nextStart, int threads) const {
  const Camera& cam = *f.job.camera;
  const Intrinsics& K = cam.intrinsics();
  const FrameTiming& tm = f.timing();
  Flow out;
  out.width = K.width;
  out.height = K.height;
  const size_t n = static_cast<size_t>(K.width) * K.height;
  out.u.assign(n, 0.0f);
  out.v.assign(n, 0.0f);
  out.valid.assign(n, 0.0f);
  out.depthNext.assign(n, 0.0f);
  const double shift = rowShift_s(), halfExposure = 0.5 * f.exposure_s;
  auto row = [&](int y) {
    for (int x = 0; x < K.width; ++x) {
      // The chief ray of this pixel at its row's mid-exposure, as the AOVs trace it.
      const float tau = tm.rayTime(y, 0.5);
      const CameraRay r = cam.chiefRay(x, y);
      glm::dvec3 o = r.origin, d = r.direction;
      if (tm.cameraMoves) {
        const Pose dp = tm.cameraDelta(tau);
        o = dp.point(o);
        d = dp.q.rotate(d);
      }
      SurfaceHit hit;
      if (!scene_->intersect(o, d, std::numeric_limits<double>::infinity(), hit, tau)) continue;
      if (scene_->hasBoundedMedia() && !scene_->firstSolid(d, tau, hit)) continue;  // past bare medium boundaries
      // The point in its object's frame: still objects (and lights) are their own frame.
      const bool moving = scene_->objectMoves(hit.object);
      const glm::dvec3 local = moving ? scene_->objectPose(hit.object, tau).inversePoint(hit.p) : hit.p;
      // Where the next frame sees it: the row it lands on sets the time (a fixed point in y).
      double yNext = y;
      glm::dvec2 px(0.0);
      double z = 0.0;
      bool ok = false;
      for (int it = 0; it < (shift > 0.0 ? 4 : 1); ++it) {
        const double t = nextStart + yNext * shift + halfExposure;
        const glm::dvec3 p = moving ? scene_->objectTrajectory(hit.object).at(t).point(local) : local;
        const Pose c = cfg_.cameraMotion ? cfg_.cameraMotion->at(t) * offset_ : f.pose;
        const glm::dvec3 pc = c.inversePoint(p);
        if (!(pc.z > 0.0)) {
          ok = false;
          break;
        }
        glm::dvec2 xn(pc.x / pc.z, pc.y / pc.z);
        if (cam.distortion().enabled()) xn = cam.distortion().distort(xn);
        px = {K.fx * xn.x + K.cx, K.fy * xn.y + K.cy};
        z = pc.z;
        ok = true;
        yNext = std::clamp(px.y, 0.0, static_cast<double>(K.height - 1));
      }
      if (!ok) continue;
      const size_t i = static_cast<size_t>(y) * K.width + x;
      out.u[i] = static_cast<float>(px.x - x);
      out.v[i] = static_cast<float>(px.y - y);
      out.valid[i] = 1.0f;
      out.depthNext[i] = static_cast<float>(z);
    }
  };
  tbb::task_arena arena(usableThreads(threads));  // never more than the CPUs the process may use
  arena.execute([&] { tbb::parallel_for(0, K.height, row); });
  return out;
}

double sequenceFrameDuration_s(const Config& cfg, int k) {
  const SequenceDesc& seq = cfg.sequence;
  if (k + 1 < seq.frames) return seq.frameStart_s(k + 1) - seq.frameStart_s(k);
  if (seq.frames > 1) return seq.frameStart_s(k) - seq.frameStart_s(k - 1);
  const int rows = cfg.pixels.hasRoi() ? cfg.pixels.roiHeight : cfg.pixels.height;
  return seq.frameTimes_s.empty() ? 1.0 / seq.fps : cfg.sensor.exposureTime_s + rows * cfg.sensor.readout.lineTime_s;
}

}  // namespace camsim
