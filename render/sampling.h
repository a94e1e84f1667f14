// The render stage's settings and statistics: how a frame is sampled and what the render cost.
#pragma once

#include <atomic>
#include <cstdint>
#include <memory>
#include <stdexcept>
#include <string>

#include "scene/integrator.h"
#include "scene/motion.h"

namespace camsim {

/// \brief When a frame's rays happen (a sequence's frame). Ray time 0…1 spans [start_s,
/// start_s + span_s]: from the first row's exposure start to the last row's exposure end. Row y
/// exposes over [start_s + y·lineTime_s, … + exposure_s] (lineTime_s = 0: a global shutter).
struct FrameTiming {
  double start_s = 0.0, span_s = 0.0, exposure_s = 0.0, lineTime_s = 0.0;
  /// Integrate over each row's exposure (stratified ray times); false: every ray of a row at its
  /// mid-exposure.
  bool motionBlur = true;
  /// The camera's motion (null: it stands still) and the pose the frame's Camera was built at:
  /// a ray at time t is the Camera's ray moved by pose(t)·reference⁻¹.
  std::shared_ptr<const Trajectory> camera;
  Pose cameraOffset;  ///< a rig camera's place on the moving rig: its pose is camera(t)·cameraOffset
  Pose cameraReference;
  /// True when the camera moves during this frame's span.
  bool cameraMoves = false;
  /// Ray time of row y's exposure at fraction u ∈ [0, 1] of it.
  float rayTime(double y, double u) const {
    if (!(span_s > 0.0)) return 0.0f;
    const double t = (y * lineTime_s + u * exposure_s) / span_s;
    return static_cast<float>(t < 0.0 ? 0.0 : t > 1.0 ? 1.0 : t);
  }
  /// The rigid motion from the reference pose to the camera's pose at ray time τ.
  Pose cameraDelta(float tau) const {
    const Pose p = camera->at(start_s + static_cast<double>(tau) * span_s) * cameraOffset;
    Pose d;
    d.q = p.q * cameraReference.q.conj();
    d.t = p.t - d.q.rotate(cameraReference.t);
    return d;
  }
};

/// \brief How the render samples each pixel (from the config's render section).
struct SamplingSettings {
  int spp = 16;       ///< samples per pixel; with adaptive sampling, the first pass
  uint64_t seed = 1;  ///< keys every random number, with the full sensor's pixel index and the sample
  int tileSize = 16;  ///< tiles are the unit of parallel work
  IntegratorSettings integrator;
  /// Filtered textures averaged over each sample's footprint (its stratum of the pixel, carried
  /// by a ray cone); false: looked up at the sample's point (bilinear).
  bool textureFootprint = true;
  /// The sequence of the camera's and the integrator's draws: Owen-scrambled Sobol points in
  /// two independent replicates (true), or pixel, lens and time strata with independent
  /// (Philox) draws beyond them (false).
  bool sobol = true;
  /// Adaptive sampling (when > 0): each pixel takes the samples a pilot says bring its relative
  /// standard error to this (render/adaptive.h), up to maxSpp samples and maxSeconds (0: no cap).
  /// A frame job's noise budget samples adaptively too, with the same caps.
  double targetRelativeError = 0.0;
  int maxSpp = 1024;
  double maxSeconds = 0.0;
  /// When set and true, the render stops at its next tile by throwing RenderInterrupted (an
  /// embedding's Ctrl-C: the Python module sets it from the interpreter's signal check).
  const std::atomic<bool>* interrupt = nullptr;
  /// A sequence frame's timing (motion blur, rolling shutter, a moving camera); null: a still
  /// frame, every ray at time 0.
  std::shared_ptr<const FrameTiming> timing;
};

/// \brief Thrown out of a render whose SamplingSettings::interrupt was set.
class RenderInterrupted : public std::runtime_error {
 public:
  RenderInterrupted() : std::runtime_error("the render was interrupted") {}
};
/// Throws RenderInterrupted when the settings' interrupt flag is set.
inline void checkInterrupt(const SamplingSettings& s) {
  if (s.interrupt && s.interrupt->load(std::memory_order_relaxed)) throw RenderInterrupted();
}

/// \brief What a render cost and how accurate it is.
struct RenderStats {
  RayCounts rays;
  uint64_t aovRays = 0;
  double seconds = 0.0;
  double meanRelativeStdError = 0.0;  ///< over pixels with signal
  double p95RelativeStdError = 0.0;
  double frameRelativeStdError = 0.0; ///< of the frame's total irradiance
  size_t pixelsWithSignal = 0;
  std::string adaptiveStop;           ///< adaptive sampling: "target reached", "max_spp" or "max_seconds"
};

}  // namespace camsim
