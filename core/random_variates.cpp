#include "core/random_variates.h"

#include <cmath>

namespace camsim {

namespace {
constexpr double kSqrtHalfPi = 1.2533141373155002512;  // √(π/2)

// Builds the layers for a base edge r; returns how far the top layer's edge misses 0 — the
// f it would need at x = 0, minus 1 (negative: the layers close before x = 0, r too small).
double buildLayers(double r, NormalZiggurat& z) {
  const double fr = std::exp(-0.5 * r * r);
  // Area of each layer: the base rectangle r·f(r) plus the tail ∫_r^∞ e^(−x²/2) dx.
  z.v = r * fr + kSqrtHalfPi * std::erfc(r / std::sqrt(2.0));
  z.r = r;
  z.x[0] = z.v / fr;
  z.x[1] = r;
  z.f[0] = fr;
  z.f[1] = fr;
  for (int i = 1; i < NormalZiggurat::kLayers; ++i) {
    // Layer i spans heights f[i] … f[i+1] over width x[i]: f[i+1] = f[i] + v/x[i].
    const double next = z.f[i] + z.v / z.x[i];
    if (i == NormalZiggurat::kLayers - 1) return next - 1.0;
    if (next >= 1.0) return 1.0;  // closed too early: r too small
    z.f[i + 1] = next;
    z.x[i + 1] = std::sqrt(-2.0 * std::log(next));
  }
  return 0.0;
}
}  // namespace

NormalZiggurat::NormalZiggurat() {
  // The miss shrinks as r grows (smaller layers); bisect it to zero.
  double lo = 3.0, hi = 4.5;
  for (int it = 0; it < 200 && hi - lo > 0.0; ++it) {
    const double mid = 0.5 * (lo + hi);
    if (mid == lo || mid == hi) break;
    (buildLayers(mid, *this) > 0.0 ? lo : hi) = mid;
  }
  buildLayers(hi, *this);
  x[kLayers] = 0.0;
  f[kLayers] = 1.0;
}

const NormalZiggurat& normalZiggurat() {
  static const NormalZiggurat z;
  return z;
}

}  // namespace camsim
