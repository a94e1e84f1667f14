// Adaptive sampling: a pilot sets each pixel's quota of fresh samples for a target relative
// error or a noise budget.
#pragma once

#include <chrono>
#include <vector>

#include "core/irradiance_image.h"
#include "core/noise_budget.h"
#include "render/accumulator.h"
#include "render/sample_loop.h"
#include "render/sampling.h"
#include "render/tiles.h"

namespace camsim {

/// The pilot's samples per pixel: max(spp, kLeastPilot), at most max_spp. Fewer would size
/// quotas by too uncertain a variance (√(2/31) = 25 % relative spread at 32 samples).
inline constexpr int kLeastPilot = 32;
int pilotSamples(const SamplingSettings& settings);
/// The least quota of fresh samples any pixel takes: max(2, min(spp, max_spp)).
int leastQuota(const SamplingSettings& settings);

/// \brief Samples the tiles adaptively into `acc`, without bias, in two phases.
/// 1. A pilot (its own accumulator, then discarded): samples 0 … pilotSamples − 1 of every
///    pixel, a count fixed before they are drawn, so their variance is not biased by any
///    stopping rule.
/// 2. Each pixel's quota of fresh samples (indices max_spp on): as many as the pilot's variance,
///    pooled over the 3×3 pixels of similar mean and relative variance, says the target needs, at
///    least leastQuota and at most max_spp, in passes of doubling size. The estimate averages the quota's
///    samples only; their number does not depend on their values (stopping on the running
///    estimate itself had biased it low). The cost is the quota plus the pilot's samples.
/// A max_seconds cap ends the second phase between passes. Strata are sized for 2·max_spp samples;
/// random numbers stay keyed by (pixel, sample index), so without a time cap the result is
/// deterministic. Returns why it stopped: "target reached", "max_spp" (some pixel needed more)
/// or "max_seconds".
const char* sampleAdaptively(const TileRenderer& renderer, const std::vector<Tile>& tiles, const SamplingSettings& settings,
                             const NoiseBudget* budget, int threads, Accumulator& acc, std::vector<RayCounts>& counts,
                             std::chrono::steady_clock::time_point start);

}  // namespace camsim
