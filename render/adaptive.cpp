#include "core/cpus.h"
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
// The variance comes from the pilot's second half, `check`, whose samples did not decide when
// the pilot stopped: the half that did (`stop`) ends on a low estimate more often than not, and
// a quota from it would leave the render's noise above the target (1.8× the budget's variance
// on a dim flat field). The mean is both halves'.
double samplesNeeded(const Accumulator& stop, const Accumulator& check, size_t p, const SamplingSettings& settings,
                     const NoiseBudget* budget) {
  const Welford& a = budget ? stop.electrons[p] : stop.welford[p];
  const Welford& w = budget ? check.electrons[p] : check.welford[p];
  // E[σ²/s²] = (k − 1)/(k − 3) for a variance s² from k normal samples: a quota of s²/allowed
  // would fall short by that on average, so it is scaled up by it (k ≤ 4: by 3).
  const double k = static_cast<double>(w.n);
  const double var = w.n > 1 ? w.m2 / (k - 1.0) * (k > 4 ? (k - 1.0) / (k - 3.0) : 3.0) : 0.0;
  const double mean = a.n + w.n > 0 ? (a.mean * a.n + w.mean * w.n) / (a.n + w.n) : 0.0;
  if (budget) {
    const double allowed = budget->fraction * budget->fraction *
                           (std::max(0.0, mean) + budget->darkElectrons + budget->readVariance_e2);
    return allowed > 0.0 ? var / allowed : (var > 0.0 ? 1e30 : 0.0);
  }
  if (!(mean > 0.0)) return var > 0.0 ? 1e30 : 0.0;  // no signal in the pilot: the minimum
  const double t = settings.targetRelativeError * mean;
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
  tbb::task_arena arena(usableThreads(threads));  // never more than the CPUs the process may use
  // Each phase with its own strata rotation: the quota must not depend on where in the pixel
  // (or the stop) the second phase's samples fall.
  // Each phase's Sobol sequences start at index 0 (indexBase: the phase's first sample).
  auto pass = [&](Accumulator& into, int begin, int end, uint32_t stream, int indexBase) {
    arena.execute([&] {
      tbb::parallel_for(tbb::blocked_range<size_t>(0, tiles.size(), 1), [&](const auto& r) {
        for (size_t i = r.begin(); i != r.end(); ++i) {
          checkInterrupt(settings);
          renderer.renderPass(tiles[i], begin, end, into, counts[i], stream, indexBase);
        }
      });
    });
  };
  auto elapsed = [&] { return std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count(); };
  // Phase 1, the pilot: samples 0 … max_spp − 1 in passes of doubling size, each pixel until its
  // own running estimate meets the target. Its samples only decide how many the pixel takes:
  // averaged, they would be biased low (pixels whose early samples happen to be low stop early).
  // A second half of the pilot takes as many samples per pixel, from indices 2·max_spp on (its
  // own random numbers and strata rotation), and gives the variance the quota is set from.
  const int pilotN = pilotSamples(settings);
  const int bands = static_cast<int>(acc.sum.size() / std::max<size_t>(1, n));
  Accumulator pilot(n, bands, budget != nullptr), check(n, bands, budget != nullptr);  // their variances: Welford's
  bool timeUp = false;
  for (int done = 0, batch = pilotN; done < settings.maxSpp;) {
    const int end = std::min(settings.maxSpp, done + batch);
    check.active = pilot.active;
    pass(pilot, done, end, 0, 0);
    pass(check, 2 * settings.maxSpp + done, 2 * settings.maxSpp + end, 2, 2 * settings.maxSpp);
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
    const double need = std::ceil(samplesNeeded(pilot, check, p, settings, budget));
    capped |= need > settings.maxSpp;
    acc.quota[p] = static_cast<uint32_t>(std::clamp<double>(need, pilotN, settings.maxSpp));
    most = std::max(most, acc.quota[p]);
  }
  // In passes of doubling size; a time cap ends them between passes (what it cuts short depends
  // on the clock, not on the samples, so the estimate stays unbiased).
  int done = 0, batch = pilotN;
  while (done < static_cast<int>(most)) {
    const int end = std::min(static_cast<int>(most), done + batch);
    pass(acc, settings.maxSpp + done, settings.maxSpp + end, 1, settings.maxSpp);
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
