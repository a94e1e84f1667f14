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
      g_(desc.g) {}

BandValues Medium::transmittance(double s) const {
  BandValues t(sigmaT_.n);
  for (int b = 0; b < sigmaT_.n; ++b) {
    const double st = sigmaT_[b];
    t[b] = st > 0.0 ? static_cast<float>(std::exp(-st * s)) : 1.0f;
  }
  return t;
}

}  // namespace camsim
