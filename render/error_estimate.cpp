#include "render/error_estimate.h"

#include <algorithm>
#include <cmath>
#include <vector>

namespace camsim {

void summariseError(const IrradianceImage& img, RenderStats& stats) {
  const size_t n = img.pixels();
  std::vector<double> rel;
  rel.reserve(n);
  double sumMean = 0.0, sumVar = 0.0;
  for (size_t p = 0; p < n; ++p) {
    const double m = img.totalIrradiance(p);
    sumMean += m;
    sumVar += img.variance[p];
    if (m > 0.0) rel.push_back(std::sqrt(static_cast<double>(img.variance[p])) / m);
  }
  stats.pixelsWithSignal = rel.size();
  if (!rel.empty()) {
    double s = 0.0;
    for (double r : rel) s += r;
    stats.meanRelativeStdError = s / rel.size();
    const size_t k = std::min(rel.size() - 1, static_cast<size_t>(0.95 * rel.size()));
    std::nth_element(rel.begin(), rel.begin() + k, rel.end());
    stats.p95RelativeStdError = rel[k];
  }
  stats.frameRelativeStdError = sumMean > 0.0 ? std::sqrt(sumVar) / sumMean : 0.0;
}

}  // namespace camsim
