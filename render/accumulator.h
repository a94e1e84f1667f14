// Accumulation: running per-pixel sums of the samples, kept across the passes of adaptive
// sampling, and their reduction to the irradiance image and its variance.
#pragma once

#include <cstddef>
#include <cstdint>
#include <vector>

#include "core/irradiance_image.h"

namespace camsim {

struct Tile;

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
  /// `replicates`: samples come in two independent replicate sequences (Sobol sampling: even
  /// and odd sample indices), whose means give the variance estimate.
  Accumulator(size_t pixels, int bands, bool trackElectrons, bool replicates = false);
  std::vector<double> sum;         ///< per pixel per band
  std::vector<Welford> welford;    ///< per pixel, total irradiance
  std::vector<Welford> electrons;  ///< per pixel, expected electrons (noise budget only)
  /// Per pixel, the sum of the totals of its odd samples (replicates only): with the Welford
  /// mean it gives both replicates' means.
  std::vector<double> oddSum;
  std::vector<uint8_t> active;     ///< pixels still sampling
  /// Indexed by the tile's own pixels (row-major within it) rather than the frame's: a fixed-spp
  /// render keeps one small accumulator per tile in flight, not a frame of double sums.
  bool tileLocal = false;
  /// With adaptive sampling: pixel p takes samples quotaStart … quotaStart + quota[p] − 1 only
  /// (its quota, fixed before those samples by a pilot pass). Empty: no quota.
  std::vector<uint32_t> quota;
  int quotaStart = 0;
  bool sampling(size_t p, int s) const { return active[p] && (quota.empty() || s - quotaStart < static_cast<int>(quota[p])); }

  /// Per pixel: the mean irradiance per band and the variance of the mean of its total, over
  /// the samples it took (its Welford count). Independent samples: the sample variance / n.
  /// Replicates: see replicateVariance.
  void resolve(IrradianceImage& img) const;

  /// \brief The variance of each pixel's mean from its two replicates. Stratified samples
  /// (Sobol points) make s²/n overstate the error, often many times; the replicates' means
  /// are independent, so (m₀ − m₁)²·n₀n₁/n² is unbiased for it (exact when the error falls as
  /// 1/n), but from one degree of freedom. So the estimate is s²/n times the ratio of the two
  /// summed over the (2r+1)² pixels around (the stratification's gain, which varies slowly
  /// across an image): about (2r+1)² degrees of freedom in the gain. r = 1: on the test's
  /// scene of depth of field, edges and a bounce (tests/test_sobol.cpp) the per-pixel ratio of
  /// estimated to measured error spreads least there (10–90 %: 0.71–1.42, median 1.00; r = 3:
  /// 0.77–1.89, median 1.15), the frame's variance within 4 % at either.
  static constexpr int kGainRadius = 1;
  void replicateVariance(int width, int height, std::vector<float>& variance) const;

  /// A tile-local accumulator's results into the frame: each pixel's mean irradiance and
  /// variance of the mean, as resolve gives them, and (replicates) its two variance terms into
  /// rep and iid (frame-sized), for replicateVarianceOf once every tile is done.
  void resolveTile(const Tile& t, IrradianceImage& img, std::vector<double>& rep, std::vector<double>& iid) const;
  /// replicateVariance from the per-pixel terms (rep: the replicates' squared difference
  /// estimate, iid: s²/n), consumed.
  static void replicateVarianceOf(int width, int height, std::vector<double>& rep, std::vector<double>& iid,
                                  std::vector<float>& variance);
};

}  // namespace camsim
