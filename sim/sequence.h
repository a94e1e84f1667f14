// Sequences: the frames of a config with a `sequence` section, each a frame job at its own
// time. The scene (and the BVH of its still parts) is built once; each frame places the moving
// objects over its exposure, puts the camera at its mid-exposure pose and gives every ray a
// time (sim/pipeline.cpp writes the frames, sim/cam the frame interface streams them).
#pragma once

#include <memory>
#include <vector>

#include "render/frame_job.h"
#include "scene/motion.h"
#include "sim/config.h"
#include "sim/stage_clock.h"

namespace camsim {

/// \brief One frame of a sequence, ready to render: its config (the camera at its pose, its
/// seeds), its job (with the frame timing) and its times.
struct SequenceFrame {
  int index = 0;
  Config config;
  FrameJob job;
  std::shared_ptr<const Sensor> budgetSensor;  ///< with a noise budget
  double start_s = 0.0, mid_s = 0.0, exposure_s = 0.0, span_s = 0.0;
  Pose pose;  ///< the camera at mid_s (camera to world, OpenCV's axes)
  const FrameTiming& timing() const { return *job.sampling.timing; }
};

/// \brief Builds a sequence's scene once and prepares its frames one at a time.
class SequenceRenderer {
 public:
  /// Builds the scene (stage "scene_build" on `clock`); scene errors are ConfigErrors.
  explicit SequenceRenderer(const Config& cfg, StageClock* clock = nullptr);
  /// The scene of `cfg`, mutable for the frames to place its moving objects (stage "scene_build").
  static std::shared_ptr<Scene> buildScene(const Config& cfg, StageClock* clock = nullptr);
  /// A rig camera's frames (`cfg` its config) over another camera's scene: the camera rides the
  /// rig, its pose the rig frame's (cfg.cameraMotion) times `offset`.
  SequenceRenderer(const Config& cfg, std::shared_ptr<Scene> scene, const Pose& offset);

  /// \brief Frame `index`, exposing for `exposure_s` from `start_s` (the config's: frameStart_s
  /// and the sensor's exposure). Moves the scene's objects to this frame: render it before
  /// preparing the next.
  SequenceFrame prepare(int index, double start_s, double exposure_s, StageClock* clock = nullptr);
  /// prepare() at the config's own start time and exposure.
  SequenceFrame prepare(int index, StageClock* clock = nullptr);

  /// \brief The forward optical flow of frame `f` (the last one prepared) to a frame that starts
  /// at `nextStart_s` with f's exposure: for each pixel centre, the surface its chief ray sees at
  /// the row's mid-exposure, carried with its object to the time the next frame sees it (that
  /// row's mid-exposure; with a rolling shutter found by iterating on the row) and projected by
  /// the camera of that time (its intrinsics and distortion). Pixels that see nothing, or whose
  /// point falls behind the next camera, have flow 0 and valid 0.
  struct Flow {
    int width = 0, height = 0;
    std::vector<float> u, v, valid, depthNext;  ///< px, px, 0/1, m (the point's depth in the next frame)
  };
  Flow flow(const SequenceFrame& f, double nextStart_s, int threads) const;

  /// Time from one row's exposure start to the next's: the line time with a rolling shutter, 0 with a global one.
  double rowShift_s() const;
  int rows() const;
  int movingObjects() const;
  const Config& config() const { return cfg_; }
  const std::shared_ptr<Scene>& scene() const { return scene_; }

 private:
  const Config& cfg_;
  std::shared_ptr<Scene> scene_;
  Pose offset_;
};

/// The camera frame (x right, y down, z forward) a camera description places (lookAtPose).
inline Pose cameraPoseOf(const CameraDesc& c) { return lookAtPose(c.position_m, c.lookAt_m, c.up); }

/// A rig camera's placement on the rig frame (`rig`'s camera section pose): the offset its
/// SequenceRenderer composes with the rig's motion.
inline Pose rigOffsetOf(const Config& rig, const RigCamera& rc) {
  const Pose frame = cameraPoseOf(rig.camera);
  return Pose{-frame.q.unrotate(frame.t), frame.q.conj()} * cameraPoseOf(rc.config->camera);
}

/// Frame k's duration: to the next frame's start (the last frame: from the previous one's; one
/// frame: the period 1/fps, or exposure plus readout).
double sequenceFrameDuration_s(const Config& cfg, int k);

}  // namespace camsim
