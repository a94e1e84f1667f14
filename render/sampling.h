// The render stage's settings and statistics: how a frame is sampled and what the render cost.
#pragma once

#include <atomic>
#include <cstdint>
#include <stdexcept>
#include <string>

#include "scene/integrator.h"

namespace camsim {

/// \brief How the render samples each pixel (from the config's render section).
struct SamplingSettings {
  int spp = 16;       ///< samples per pixel; with adaptive sampling, the first pass
  uint64_t seed = 1;  ///< keys every random number, with the full sensor's pixel index and the sample
  int tileSize = 16;  ///< tiles are the unit of parallel work
  IntegratorSettings integrator;
  /// Adaptive sampling (when > 0): sample each pixel until its relative standard error is at
  /// most this, starting with `spp` and doubling, up to maxSpp samples and maxSeconds (0: no cap).
  /// A frame job's noise budget samples adaptively too, with the same caps.
  double targetRelativeError = 0.0;
  int maxSpp = 1024;
  double maxSeconds = 0.0;
  /// When set and true, the render stops at its next tile by throwing RenderInterrupted (an
  /// embedding's Ctrl-C: the Python module sets it from the interpreter's signal check).
  const std::atomic<bool>* interrupt = nullptr;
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
