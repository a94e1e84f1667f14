#include "render/adaptive.h"

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>
#include <tbb/task_arena.h>

#include <algorithm>
#include <cmath>

namespace camsim {

namespace {

// The samples pixel p needs for its target, from a pilot's mean and variance: the relative
// standard error σ/(μ√n) at most the target, or under a noise budget the standard error in
// expected electrons at most fraction·√(μe + μd + σr²).
double samplesNeeded(const Accumulator& pilot, size_t p, const SamplingSettings& settings, const NoiseBudget* budget) {
  if (budget) {
    const Welford& w = pilot.electrons[p];
    const double var = w.n > 1 ? w.m2 / (w.n - 1.0) : 0.0;
    const double allowed = budget->fraction * budget->fraction *
                           (std::max(0.0, w.mean) + budget->darkElectrons + budget->readVariance_e2);
    return allowed > 0.0 ? var / allowed : (var > 0.0 ? 1e30 : 0.0);
  }
  const Welford& w = pilot.welford[p];
  const double var = w.n > 1 ? w.m2 / (w.n - 1.0) : 0.0;
  if (!(w.mean > 0.0)) return var > 0.0 ? 1e30 : 0.0;  // no signal in the pilot: the minimum
  const double t = settings.targetRelativeError * w.mean;
  return var / (t * t);
}

}  // namespace

int pilotSamples(const SamplingSettings& settings) { return std::max(2, std::min(settings.spp, settings.maxSpp)); }

bool pixelConverged(const Accumulator& acc, size_t p, const SamplingSettings& settings, const NoiseBudget* budget) {
  const Welford& w = budget ? acc.electrons[p] : acc.welford[p];
  const double se = std::sqrt(w.varianceOfMean());
  if (budget) return se <= budget->fraction * std::sqrt(std::max(0.0, w.mean) + budget->darkElectrons + budget->readVariance_e2);
  return (w.mean > 0.0 && se <= settings.targetRelativeError * w.mean) || (w.mean == 0.0 && se == 0.0);
}

const char* sampleAdaptively(const TileRenderer& renderer, const std::vector<Tile>& tiles, const SamplingSettings& settings,
                             const NoiseBudget* budget, int threads, Accumulator& acc, std::vector<RayCounts>& counts,
                             std::chrono::steady_clock::time_point start) {
  const size_t n = acc.active.size();
  tbb::task_arena arena(std::max(1, threads));
  // Each phase with its own strata rotation: the quota must not depend on where in the pixel
  // (or the stop) the second phase's samples fall.
  auto pass = [&](Accumulator& into, int begin, int end) {
    const uint32_t stream = &into == &acc ? 1u : 0u;
    arena.execute([&] {
      tbb::parallel_for(tbb::blocked_range<size_t>(0, tiles.size(), 1), [&](const auto& r) {
        for (size_t i = r.begin(); i != r.end(); ++i) renderer.renderPass(tiles[i], begin, end, into, counts[i], stream);
      });
    });
  };
  auto elapsed = [&] { return std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count(); };
  // Phase 1, the pilot: samples 0 … max_spp − 1 in passes of doubling size, each pixel until its
  // own running estimate meets the target. Its samples only decide how many the pixel takes:
  // averaged, they would be biased low (pixels whose early samples happen to be low stop early).
  const int pilotN = pilotSamples(settings);
  Accumulator pilot(n, static_cast<int>(acc.sum.size() / std::max<size_t>(1, n)), budget != nullptr);
  bool timeUp = false;
  for (int done = 0, batch = pilotN; done < settings.maxSpp;) {
    const int end = std::min(settings.maxSpp, done + batch);
    pass(pilot, done, end);
    done = end;
    size_t active = 0;
    for (size_t p = 0; p < n; ++p) {
      if (!pilot.active[p]) continue;
      if (pixelConverged(pilot, p, settings, budget))
        pilot.active[p] = 0;
      else
        ++active;
    }
    if (active == 0) break;
    // Leave the second phase as long again: stop when the next pass would pass half the cap.
    if (settings.maxSeconds > 0.0 && elapsed() * 4.0 > settings.maxSeconds) {
      timeUp = true;
      break;
    }
    batch = done;
  }
  // Phase 2: each pixel's quota of fresh samples (indices from max_spp on), as many as the
  // pilot's variance says the target needs, at least the pilot's first pass and at most
  // max_spp; the estimate averages these only, whose number does not depend on their values.
  acc.quotaStart = settings.maxSpp;
  acc.quota.assign(n, 0);
  bool capped = false;
  uint32_t most = 0;
  for (size_t p = 0; p < n; ++p) {
    const double need = std::ceil(samplesNeeded(pilot, p, settings, budget));
    capped |= need > settings.maxSpp;
    acc.quota[p] = static_cast<uint32_t>(std::clamp<double>(need, pilotN, settings.maxSpp));
    most = std::max(most, acc.quota[p]);
  }
  // In passes of doubling size; a time cap ends them between passes (what it cuts short depends
  // on the clock, not on the samples, so the estimate stays unbiased).
  int done = 0, batch = pilotN;
  while (done < static_cast<int>(most)) {
    const int end = std::min(static_cast<int>(most), done + batch);
    pass(acc, settings.maxSpp + done, settings.maxSpp + end);
    done = end;
    for (size_t p = 0; p < n; ++p)
      if (acc.active[p] && static_cast<int>(acc.quota[p]) <= done) acc.active[p] = 0;
    if (done < static_cast<int>(most) && settings.maxSeconds > 0.0 && elapsed() * 2.0 > settings.maxSeconds) return "max_seconds";
    batch = done;  // doubling
  }
  if (timeUp) return "max_seconds";
  return capped ? "max_spp" : "target reached";
}

}  // namespace camsim
