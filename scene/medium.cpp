#include "scene/medium.h"

#include <algorithm>
#include <cmath>
#include <glm/geometric.hpp>
#include <limits>

#include "scene/geometry.h"

namespace camsim {

double henyeyGreenstein(double cosTheta, double g) {
  const double denom = 1.0 + g * g - 2.0 * g * cosTheta;
  return (1.0 - g * g) / (4.0 * kPi * denom * std::sqrt(denom));
}

glm::dvec3 sampleHenyeyGreenstein(const glm::dvec3& d, double g, glm::dvec2 u) {
  // Inverting the HG cumulative distribution in cosθ; near g = 0 the isotropic form (the
  // inversion divides by g).
  double cosT;
  if (std::abs(g) < 1e-4) {
    cosT = 1.0 - 2.0 * u.x;
  } else {
    const double s = (1.0 - g * g) / (1.0 - g + 2.0 * g * u.x);
    cosT = (1.0 + g * g - s * s) / (2.0 * g);
  }
  cosT = std::clamp(cosT, -1.0, 1.0);
  const double sinT = std::sqrt(std::max(0.0, 1.0 - cosT * cosT));
  const double phi = 2.0 * kPi * u.y;
  return Frame(d).toWorld({sinT * std::cos(phi), sinT * std::sin(phi), cosT});
}

double koschmiederVisibility_m(double sigmaExt_per_m) {
  return sigmaExt_per_m > 0.0 ? std::log(50.0) / sigmaExt_per_m : std::numeric_limits<double>::infinity();
}

Medium::Medium(const MediumDesc& desc, const WavelengthGrid& grid)
    : name_(desc.name),
      sigmaS_(desc.sigmaS_per_m.bandAverages(grid)),
      sigmaT_(desc.sigmaS_per_m.bandAverages(grid) + desc.sigmaA_per_m.bandAverages(grid)),
      g_(desc.g),
      grid_(desc.density) {
  for (int b = 1; b < sigmaT_.n; ++b) grey_ = grey_ && sigmaT_[b] == sigmaT_[0];
  if (grid_) majorant_ = static_cast<double>(grid_->maxValue) * sigmaT_.maxValue();
}

double Medium::density(const glm::dvec3& p) const {
  const DensityGridDesc& g = *grid_;
  const double* A = g.worldToIndex;
  const double x[3] = {A[0] * p.x + A[1] * p.y + A[2] * p.z + A[9], A[3] * p.x + A[4] * p.y + A[5] * p.z + A[10],
                       A[6] * p.x + A[7] * p.y + A[8] * p.z + A[11]};
  // Trilinear between the 8 voxel centres around x (integer index points), 0 outside the grid.
  int i0[3];
  double f[3];
  for (int a = 0; a < 3; ++a) {
    const double fl = std::floor(x[a]);
    if (!(fl >= g.lo[a] - 1.0 && fl < g.lo[a] + g.n[a])) return 0.0;
    i0[a] = static_cast<int>(fl) - g.lo[a];
    f[a] = x[a] - fl;
  }
  double v = 0.0;
  for (int c = 0; c < 8; ++c) {
    const int ix = i0[0] + (c & 1), iy = i0[1] + ((c >> 1) & 1), iz = i0[2] + (c >> 2);
    if (ix < 0 || iy < 0 || iz < 0 || ix >= g.n[0] || iy >= g.n[1] || iz >= g.n[2]) continue;
    const double w = ((c & 1) ? f[0] : 1.0 - f[0]) * (((c >> 1) & 1) ? f[1] : 1.0 - f[1]) * ((c >> 2) ? f[2] : 1.0 - f[2]);
    v += w * g.values[(static_cast<size_t>(iz) * g.n[1] + iy) * g.n[0] + ix];
  }
  return v;
}

bool Medium::clip(const glm::dvec3& o, const glm::dvec3& d, double tMax, double& t0, double& t1) const {
  // In index space (an affine map keeps the ray parameter t), against the box where the
  // trilinear density can be non-zero: one voxel beyond the outer centres.
  const DensityGridDesc& g = *grid_;
  const double* A = g.worldToIndex;
  t0 = 0.0;
  t1 = tMax;
  for (int a = 0; a < 3; ++a) {
    const double oi = A[a * 3] * o.x + A[a * 3 + 1] * o.y + A[a * 3 + 2] * o.z + A[9 + a];
    const double di = A[a * 3] * d.x + A[a * 3 + 1] * d.y + A[a * 3 + 2] * d.z;
    const double lo = g.lo[a] - 1.0, hi = g.lo[a] + g.n[a];
    if (di == 0.0) {
      if (oi <= lo || oi >= hi) return false;
      continue;
    }
    double ta = (lo - oi) / di, tb = (hi - oi) / di;
    if (ta > tb) std::swap(ta, tb);
    t0 = std::max(t0, ta);
    t1 = std::min(t1, tb);
  }
  return t0 < t1;
}

BandValues Medium::transmittance(double s) const {
  if (grey_) {
    // One σ_t for every band (a fog given by its visibility): one exponential.
    const double st = sigmaT_[0];
    return BandValues(sigmaT_.n, st > 0.0 ? static_cast<float>(std::exp(-st * s)) : 1.0f);
  }
  BandValues t(sigmaT_.n);
  for (int b = 0; b < sigmaT_.n; ++b) {
    const double st = sigmaT_[b];
    t[b] = st > 0.0 ? static_cast<float>(std::exp(-st * s)) : 1.0f;
  }
  return t;
}

}  // namespace camsim
