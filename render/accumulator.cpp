#include "render/accumulator.h"

#include "render/tiles.h"

#include <algorithm>

namespace camsim {

Accumulator::Accumulator(size_t pixels, int bands, bool trackElectrons, bool replicates)
    : sum(pixels * bands, 0.0), welford(pixels), active(pixels, 1) {
  if (trackElectrons) electrons.assign(pixels, Welford{});
  if (replicates) oddSum.assign(pixels, 0.0);
}

void Accumulator::resolve(IrradianceImage& img) const {
  const int nb = img.bands;
  for (size_t p = 0; p < img.pixels(); ++p) {
    const int k = welford[p].n;
    for (int b = 0; b < nb; ++b) img.E[p * nb + b] = k > 0 ? static_cast<float>(sum[p * nb + b] / k) : 0.0f;
    img.variance[p] = k > 1 ? static_cast<float>(welford[p].m2 / (k - 1.0) / k) : 0.0f;
  }
  if (!oddSum.empty()) replicateVariance(img.width, img.height, img.variance);
}

namespace {
// A pixel's replicate estimate (1 degree of freedom) and its independent one, s²/n.
void replicateTerms(const Welford& w, double oddSum, double& rep, double& iid) {
  if (w.n < 2) return;
  // A pixel's samples are indices 0 … n−1 of its sequence: ⌈n/2⌉ even, ⌊n/2⌋ odd.
  const double k = w.n, n1 = w.n / 2, n0 = k - n1;
  const double m1 = oddSum / n1, m0 = (w.mean * k - oddSum) / n0;
  rep = (m0 - m1) * (m0 - m1) * n0 * n1 / (k * k);
  iid = w.m2 / (k - 1.0) / k;
}
}  // namespace

void Accumulator::replicateVariance(int width, int height, std::vector<float>& variance) const {
  const size_t n = static_cast<size_t>(width) * height;
  // Per pixel: the replicates' estimate (1 degree of freedom) and the independent one.
  std::vector<double> rep(n, 0.0), iid(n, 0.0);
  for (size_t p = 0; p < n; ++p) replicateTerms(welford[p], oddSum[p], rep[p], iid[p]);
  replicateVarianceOf(width, height, rep, iid, variance);
}

void Accumulator::resolveTile(const Tile& t, IrradianceImage& img, std::vector<double>& rep, std::vector<double>& iid) const {
  const int nb = img.bands, tw = t.width();
  for (int k = 0; k < t.pixels(); ++k) {
    const size_t p = static_cast<size_t>(t.y0 + k / tw) * img.width + (t.x0 + k % tw);
    const int m = welford[k].n;
    for (int b = 0; b < nb; ++b) img.E[p * nb + b] = m > 0 ? static_cast<float>(sum[k * nb + b] / m) : 0.0f;
    img.variance[p] = m > 1 ? static_cast<float>(welford[k].m2 / (m - 1.0) / m) : 0.0f;
    if (!oddSum.empty()) replicateTerms(welford[k], oddSum[k], rep[p], iid[p]);
  }
}

void Accumulator::replicateVarianceOf(int width, int height, std::vector<double>& rep, std::vector<double>& iid,
                                      std::vector<float>& variance) {
  const size_t n = static_cast<size_t>(width) * height;
  // Window sums by a separable box of radius r (truncated at the borders), in place: each row's
  // (then column's) prefix sums are taken before it is overwritten.
  auto box = [&](std::vector<double>& a) {
    const int r = kGainRadius;
    std::vector<double> prefix(static_cast<size_t>(std::max(width, height)) + 1);
    for (int y = 0; y < height; ++y) {
      double* row = a.data() + static_cast<size_t>(y) * width;
      for (int x = 0; x < width; ++x) prefix[x + 1] = prefix[x] + row[x];
      for (int x = 0; x < width; ++x) row[x] = prefix[std::min(width, x + r + 1)] - prefix[std::max(0, x - r)];
    }
    for (int x = 0; x < width; ++x) {
      for (int y = 0; y < height; ++y) prefix[y + 1] = prefix[y] + a[static_cast<size_t>(y) * width + x];
      for (int y = 0; y < height; ++y)
        a[static_cast<size_t>(y) * width + x] = prefix[std::min(height, y + r + 1)] - prefix[std::max(0, y - r)];
    }
  };
  std::vector<double> iidSum = iid;
  box(rep);  // from here on, window sums
  box(iidSum);
  for (size_t p = 0; p < n; ++p)
    variance[p] = iidSum[p] > 0.0 ? static_cast<float>(iid[p] * (rep[p] / iidSum[p])) : 0.0f;
}

}  // namespace camsim
