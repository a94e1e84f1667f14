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

/// \brief Whether a pixel of `acc` has converged after `done` samples: its relative standard
/// error at most settings.targetRelativeError (or no signal after a full batch), or, under a
/// noise budget, its standard error in expected electrons at most fraction·√(μe + μd + σr²).
bool pixelConverged(const Accumulator& acc, size_t p, int done, const SamplingSettings& settings,
                    const NoiseBudget* budget);

/// \brief Samples the tiles adaptively into `acc` (strata sized for settings.maxSpp): a first
/// pass of max(2, spp) samples, then passes that double the count over the pixels still
/// active, until all have converged, or max_spp, or the next pass would pass max_seconds.
/// Random numbers stay keyed by (pixel, sample index), so without a time cap the result is
/// deterministic. Returns why it stopped: "target reached", "max_spp" or "max_seconds".
const char* sampleAdaptively(const TileRenderer& renderer, const std::vector<Tile>& tiles, const SamplingSettings& settings,
                             const NoiseBudget* budget, int threads, Accumulator& acc, std::vector<RayCounts>& counts,
                             std::chrono::steady_clock::time_point start);

}  // namespace camsim
