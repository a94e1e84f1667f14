#include "core/cpus.h"
#include "render/adaptive.h"

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>
#include <tbb/task_arena.h>

#include <algorithm>
#include <cmath>

namespace camsim {

namespace {

// The samples pixel p needs for its target from the pilot: the relative standard error σ/(μ√n)
// at most the target, or under a noise budget the standard error in expected electrons at most
// fraction·√(μe + μd + σr²). σ² is pooled over the pixel and those of its 3×3 neighbours alike
// in mean and in relative variance (the same side of an edge): a variance from the pilot's
// samples alone is too uncertain to size a quota by (its relative spread is √(2/(k − 1)), 25 %
// at 32 samples, and more for the heavy tails of paths). For the relative target the pool gives
// σ²/μ² as Σσ²/Σμ².
// The pilot's count is fixed before it is drawn, so its variance carries no selection bias.
double samplesNeeded(const Accumulator& pilot, size_t p, int width, int height, const SamplingSettings& settings,
                     const NoiseBudget* budget) {
  const std::vector<Welford>& w = budget ? pilot.electrons : pilot.welford;
  const double own = w[p].mean;
  const double ownVar = w[p].n > 1 ? w[p].m2 / (w[p].n - 1.0) : 0.0;
  // Neighbours pool when their mean is within 2× of the pixel's and their σ²/μ² within 3× (the
  // spread of two 32-sample variances' ratio is about that; a pixel that straddles an edge
  // has far more variance than its neighbours and keeps its own).
  constexpr double kMeanRatio = 2.0, kRelativeVarianceRatio = 3.0;
  const int px = static_cast<int>(p % static_cast<size_t>(width)), py = static_cast<int>(p / static_cast<size_t>(width));
  double varSum = 0.0, mean2Sum = 0.0, samples = 0.0;
  int pooled = 0;
  for (int dy = -1; dy <= 1; ++dy)
    for (int dx = -1; dx <= 1; ++dx) {
      const int x = px + dx, y = py + dy;
      if (x < 0 || y < 0 || x >= width || y >= height) continue;
      const size_t q = static_cast<size_t>(y) * width + x;
      const Welford& a = w[q];
      if (a.n < 2) continue;
      const double v = a.m2 / (a.n - 1.0);
      const double rq = v * own * own, rp = ownVar * a.mean * a.mean;  // σq²/μq² : σp²/μp², times μp²μq²
      const bool similar = q == p || (own > 0.0 ? a.mean * kMeanRatio >= own && a.mean <= kMeanRatio * own &&
                                                      rq <= kRelativeVarianceRatio * rp && rp <= kRelativeVarianceRatio * rq
                                                : a.mean == own);
      if (!similar) continue;
      varSum += v;
      mean2Sum += a.mean * a.mean;
      samples += a.n;
      ++pooled;
    }
  if (pooled == 0) return 0.0;
  // E[σ²/s²] = (K − m)/(K − m − 2) for a variance from K normal samples about m means: a
  // quota of s²/allowed would fall short by that on average, so it is scaled up by it.
  const double dof = samples - pooled;
  const double var = varSum / pooled * (dof > 4.0 ? dof / (dof - 2.0) : 3.0);
  if (budget) {
    const double allowed = budget->fraction * budget->fraction * (std::max(0.0, own) + budget->darkElectrons + budget->readVariance_e2);
    return allowed > 0.0 ? var / allowed : (var > 0.0 ? 1e30 : 0.0);
  }
  // No signal in the pilot: the least quota where it saw nothing at all, the most (1e30, capped
  // at max_spp) where it saw spread around a mean ≤ 0 (not radiance: it cannot be negative).
  if (!(own > 0.0)) return var > 0.0 ? 1e30 : 0.0;
  const double t = settings.targetRelativeError;
  return var / (mean2Sum / pooled) / (t * t);
}

}  // namespace

int leastQuota(const SamplingSettings& settings) { return std::max(2, std::min(settings.spp, settings.maxSpp)); }

int pilotSamples(const SamplingSettings& settings) { return std::min(std::max(kLeastPilot, settings.spp), settings.maxSpp); }

const char* sampleAdaptively(const TileRenderer& renderer, const std::vector<Tile>& tiles, const SamplingSettings& settings,
                             const NoiseBudget* budget, int threads, Accumulator& acc, std::vector<RayCounts>& counts,
                             std::chrono::steady_clock::time_point start) {
  const size_t n = acc.active.size();
  tbb::task_arena arena(usableThreads(threads));  // never more than the CPUs the process may use
  // Each phase with its own strata rotation: the quota must not depend on where in the pixel
  // the second phase's samples fall.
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
  // Phase 1, the pilot: every pixel's first pilotN samples (indices 0 … pilotN − 1, its own
  // strata rotation). Its samples only decide how many the pixel takes: averaged with the
  // quota's, they would bias it (a pixel whose pilot happened high would get a smaller quota and
  // so more weight on its high pilot).
  const int pilotN = pilotSamples(settings);
  const int bands = static_cast<int>(acc.sum.size() / std::max<size_t>(1, n));
  int width = 0, height = 0;
  for (const Tile& t : tiles) width = std::max(width, t.x1), height = std::max(height, t.y1);
  Accumulator pilot(n, bands, budget != nullptr);  // its variances: Welford's
  pilot.active = acc.active;
  pass(pilot, 0, pilotN, 0, 0);
  const bool timeUp = settings.maxSeconds > 0.0 && elapsed() * 2.0 > settings.maxSeconds;
  // Phase 2: each pixel's quota of fresh samples (indices from max_spp on), as many as the
  // pilot's variance says the target needs, at least the pilot's and at most max_spp; the
  // estimate averages these only, whose number does not depend on their values.
  acc.quotaStart = settings.maxSpp;
  acc.quota.assign(n, 0);
  bool capped = false;
  uint32_t most = 0;
  for (size_t p = 0; p < n; ++p) {
    const double need = std::ceil(samplesNeeded(pilot, p, width, height, settings, budget));
    capped |= need > settings.maxSpp;
    acc.quota[p] = static_cast<uint32_t>(std::clamp<double>(need, leastQuota(settings), settings.maxSpp));
    most = std::max(most, acc.quota[p]);
  }
  // In passes of doubling size; a time cap ends them between passes (what it cuts short depends
  // on the clock, not on the samples, so the estimate stays unbiased).
  int done = 0, batch = leastQuota(settings);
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
