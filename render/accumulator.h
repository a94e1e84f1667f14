// Accumulation: running per-pixel sums of the samples, kept across the passes of adaptive
// sampling, and their reduction to the irradiance image and its variance.
#pragma once

#include <cstddef>
#include <cstdint>
#include <vector>

#include "core/irradiance_image.h"

namespace camsim {

/// \brief Welford's running mean and sum of squared deviations.
struct Welford {
  double mean = 0.0, m2 = 0.0;
  int n = 0;
  void add(double x) {
    ++n;
    const double delta = x - mean;
    mean += delta / n;
    m2 += delta * (x - mean);
  }
  /// Variance of the mean after n samples.
  double varianceOfMean() const { return m2 / (n - 1.0) / n; }
};

/// \brief Image-wide running sums.
struct Accumulator {
  Accumulator(size_t pixels, int bands, bool trackElectrons);
  std::vector<double> sum;         ///< per pixel per band
  std::vector<Welford> welford;    ///< per pixel, total irradiance
  std::vector<Welford> electrons;  ///< per pixel, expected electrons (noise budget only)
  std::vector<uint8_t> active;     ///< pixels still sampling
  /// With adaptive sampling: pixel p takes samples quotaStart … quotaStart + quota[p] − 1 only
  /// (its quota, fixed before those samples by a pilot pass). Empty: no quota.
  std::vector<uint32_t> quota;
  int quotaStart = 0;
  bool sampling(size_t p, int s) const { return active[p] && (quota.empty() || s - quotaStart < static_cast<int>(quota[p])); }

  /// Per pixel: the mean irradiance per band and the variance of the mean of its total, over
  /// the samples it took (its Welford count).
  void resolve(IrradianceImage& img) const;
};

}  // namespace camsim
