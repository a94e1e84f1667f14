// camsim sweep: config-driven sensor studies. A sweep file names a base config and its axes;
// points that differ only in sensor or exposure keys share one render through the irradiance
// seam; each point gets a deterministic id and seed, its own folder and a summary row.
#pragma once

#include <string>
#include <vector>

namespace camsim {

struct SweepOptions {
  std::string outDir;
  bool dryRun = false;
  bool mergeOnly = false;  ///< run nothing; rebuild the summary from the finished points
  bool allowPartial = false;  ///< a merge may write a summary without some points (else it fails naming them)
  int shardIndex = 0, shardCount = 1;
  int threads = 1;
  /// Points (or render groups) run in parallel; threads are shared out between them. 0: automatic,
  /// one job per thread when every point's frames are small (≤ kSmallFramePixels in all), else 1.
  int jobs = 0;
  static constexpr size_t kSmallFramePixels = size_t{1} << 20;
};

struct SweepReport {
  size_t points = 0, pointsRun = 0, pointsSkipped = 0;  ///< skipped: done by an earlier run
  size_t renders = 0, sensorPasses = 0;
  int jobs = 0;  ///< the jobs this run used (SweepOptions::jobs, or the automatic choice)
  size_t pointsFailed = 0;  ///< recorded in the summary with their error
  size_t pointsMissing = 0;  ///< without a result (other shards' points, or a partial merge)
  std::string listing;  ///< the dry-run listing
};

SweepReport runSweep(const std::string& sweepPath, const SweepOptions& opts);

}  // namespace camsim
