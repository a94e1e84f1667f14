// Adaptive sampling: passes of doubling size over the pixels that have not yet converged, to a
// target relative error or to a noise budget.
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

/// The samples of the pilot's first pass, and the least any pixel's quota holds: max(2, min(spp, max_spp)).
int pilotSamples(const SamplingSettings& settings);

/// \brief Whether a pixel of `acc` meets its target on its own samples: relative standard error
/// at most settings.targetRelativeError (or no signal at all), or under a noise budget a
/// standard error in expected electrons at most fraction·√(μe + μd + σr²).
bool pixelConverged(const Accumulator& acc, size_t p, const SamplingSettings& settings, const NoiseBudget* budget);

/// \brief Samples the tiles adaptively into `acc`, without bias, in two phases.
/// 1. A pilot (its own accumulators, then discarded): samples 0 … max_spp − 1 in passes of
///    doubling size from max(2, spp), each pixel until pixelConverged on those samples; beside
///    them as many again per pixel from indices 2·max_spp on, which give the variance (the
///    stopping half's variance is biased low by its own stopping).
/// 2. Each pixel's quota of fresh samples (indices max_spp on): as many as the pilot's second
///    half's variance says the target needs, at least the pilot's first pass and at most
///    max_spp, in passes of doubling size. The estimate averages the quota's samples only; their
///    number does not depend on their values (stopping on the running estimate itself had
///    biased it low). The cost is about three times the samples of that biased rule.
/// A max_seconds cap ends either phase between passes. Strata are sized for 2·max_spp samples;
/// random numbers stay keyed by (pixel, sample index), so without a time cap the result is
/// deterministic. Returns why it stopped: "target reached", "max_spp" (some pixel needed more)
/// or "max_seconds".
const char* sampleAdaptively(const TileRenderer& renderer, const std::vector<Tile>& tiles, const SamplingSettings& settings,
                             const NoiseBudget* budget, int threads, Accumulator& acc, std::vector<RayCounts>& counts,
                             std::chrono::steady_clock::time_point start);

}  // namespace camsim
