// camsim converge: error against run time. Renders at spp = 1, 2, 4, … against a reference and
// reports RMSE, the estimated standard error and the wall time of each, with a log-log plot.
#pragma once

#include <optional>
#include <string>
#include <vector>

#include "sim/config.h"

namespace camsim {

struct ConvergeOptions {
  std::string outDir;
  std::optional<std::string> referencePath;  ///< irradiance.exr; rendered when absent
  double maxSeconds = 60.0;                  ///< stop doubling once a render's time would pass this
  int maxSpp = 256;
  int threads = 1;
  double configSeconds = 0.0;
};

struct ConvergeRow {
  int spp = 0;
  double seconds = 0.0;
  unsigned long long rays = 0;
  double rmse = 0.0, relativeRmse = 0.0;  ///< against the reference, over pixels and bands
  double meanStdError = 0.0;              ///< √(mean over pixels of the estimated variance) (W/m²)
};

struct ConvergeResult {
  std::vector<ConvergeRow> rows;
  double slopeTime = 0.0;       ///< d log(relative RMSE) / d log(seconds), fitted over spp ≥ 4
  double slopeSpp = 0.0;        ///< d log(RMSE) / d log(spp), same rows
  double secondsTo1Percent = 0.0;  ///< from the fit (extrapolated if not reached)
  int referenceSpp = 0;         ///< 0 when a reference file was given
  std::string outDir;
};

/// \brief The reference sample count when none is given: 4× the largest spp of the sweep, at
/// least 256, rendered with seed + 1000003 so that its noise is independent of the sweep's.
int defaultReferenceSpp(int maxSpp);

ConvergeResult runConverge(const Config& cfg, const ConvergeOptions& opts);

}  // namespace camsim
