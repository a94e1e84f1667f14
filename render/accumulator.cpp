#include "render/accumulator.h"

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

void Accumulator::replicateVariance(int width, int height, std::vector<float>& variance) const {
  const size_t n = static_cast<size_t>(width) * height;
  // Per pixel: the replicates' estimate (1 degree of freedom) and the independent one.
  std::vector<double> rep(n, 0.0), iid(n, 0.0);
  for (size_t p = 0; p < n; ++p) {
    const Welford& w = welford[p];
    if (w.n < 2) continue;
    // A pixel's samples are indices 0 … n−1 of its sequence: ⌈n/2⌉ even, ⌊n/2⌋ odd.
    const double k = w.n, n1 = w.n / 2, n0 = k - n1;
    const double m1 = oddSum[p] / n1, m0 = (w.mean * k - oddSum[p]) / n0;
    rep[p] = (m0 - m1) * (m0 - m1) * n0 * n1 / (k * k);
    iid[p] = w.m2 / (k - 1.0) / k;
  }
  // Window sums by a separable box of radius r (truncated at the borders).
  auto box = [&](std::vector<double>& a) {
    const int r = kGainRadius;
    std::vector<double> t(n, 0.0), prefix(static_cast<size_t>(std::max(width, height)) + 1);
    for (int y = 0; y < height; ++y) {
      const double* row = a.data() + static_cast<size_t>(y) * width;
      for (int x = 0; x < width; ++x) prefix[x + 1] = prefix[x] + row[x];
      for (int x = 0; x < width; ++x)
        t[static_cast<size_t>(y) * width + x] = prefix[std::min(width, x + r + 1)] - prefix[std::max(0, x - r)];
    }
    for (int x = 0; x < width; ++x) {
      for (int y = 0; y < height; ++y) prefix[y + 1] = prefix[y] + t[static_cast<size_t>(y) * width + x];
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
