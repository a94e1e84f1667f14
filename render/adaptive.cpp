#include "render/adaptive.h"

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>
#include <tbb/task_arena.h>

#include <algorithm>
#include <cmath>

namespace camsim {

bool pixelConverged(const Accumulator& acc, size_t p, int done, const SamplingSettings& settings,
                    const NoiseBudget* budget) {
  if (budget) {
    // The render's standard error in expected electrons within `fraction` of the pixel's
    // temporal noise √(shot + dark + read²).
    const double me = std::max(0.0, acc.electrons[p].mean);
    const double see = std::sqrt(acc.electrons[p].m2 / (done - 1.0) / done);
    return see <= budget->fraction * std::sqrt(me + budget->darkElectrons + budget->readVariance_e2);
  }
  // Relative standard error at target; or no signal at all after a full batch.
  const double mean = acc.welford[p].mean;
  const double se = std::sqrt(acc.welford[p].m2 / (done - 1.0) / done);
  return (mean > 0.0 && se <= settings.targetRelativeError * mean) || (mean == 0.0 && se == 0.0);
}

const char* sampleAdaptively(const TileRenderer& renderer, const std::vector<Tile>& tiles, const SamplingSettings& settings,
                             const NoiseBudget* budget, int threads, Accumulator& acc, std::vector<RayCounts>& counts,
                             std::chrono::steady_clock::time_point start) {
  const size_t n = acc.active.size();
  tbb::task_arena arena(std::max(1, threads));
  int done = 0, batch = std::max(2, std::min(settings.spp, settings.maxSpp));
  while (done < settings.maxSpp) {
    const int end = std::min(settings.maxSpp, done + batch);
    arena.execute([&] {
      tbb::parallel_for(tbb::blocked_range<size_t>(0, tiles.size(), 1), [&](const auto& r) {
        for (size_t i = r.begin(); i != r.end(); ++i) renderer.renderPass(tiles[i], done, end, acc, counts[i]);
      });
    });
    done = end;
    size_t active = 0;
    for (size_t p = 0; p < n; ++p) {
      if (!acc.active[p]) continue;
      if (pixelConverged(acc, p, done, settings, budget))
        acc.active[p] = 0;
      else
        ++active;
    }
    if (active == 0) break;
    const double elapsed = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    if (done >= settings.maxSpp) return "max_spp";
    if (settings.maxSeconds > 0.0 && elapsed * 2.0 > settings.maxSeconds) return "max_seconds";  // the next pass would double the time
    batch = done;  // doubling
  }
  return "target reached";
}

}  // namespace camsim
