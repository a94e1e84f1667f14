#include "optics/distortion.h"

#include <algorithm>
#include <cmath>
#include <glm/geometric.hpp>
#include <stdexcept>
#include <string>

#include "optics/camera_frame.h"

namespace camsim {

namespace {
constexpr double kPi = 3.14159265358979323846;
}

glm::dvec2 Distortion::distort(const glm::dvec2& p) const {
  const DistortionDesc& k = d_;
  if (k.model == DistortionDesc::Model::BrownConrady) {
    const double x = p.x, y = p.y, r2 = x * x + y * y;
    const double radial = 1.0 + r2 * (k.k1 + r2 * (k.k2 + r2 * k.k3));
    return {x * radial + 2.0 * k.p1 * x * y + k.p2 * (r2 + 2.0 * x * x),
            y * radial + k.p1 * (r2 + 2.0 * y * y) + 2.0 * k.p2 * x * y};
  }
  if (k.model == DistortionDesc::Model::KannalaBrandt) {
    const double r = std::sqrt(p.x * p.x + p.y * p.y);
    if (r == 0.0) return p;
    const double t = std::atan(r), t2 = t * t;
    const double td = t * (1.0 + t2 * (k.k1 + t2 * (k.k2 + t2 * (k.k3 + t2 * k.k4))));
    return p * (td / r);
  }
  return p;
}

bool Distortion::undistortDirection(double xd, double yd, glm::dvec3& dir) const {
  const DistortionDesc& k = d_;
  if (k.model == DistortionDesc::Model::KannalaBrandt) {
    // Solve θ(1 + k1θ² + k2θ⁴ + k3θ⁶ + k4θ⁸) = θd for θ ∈ [0, π), then the direction at θ.
    const double td = std::sqrt(xd * xd + yd * yd);
    if (td == 0.0) {
      dir = {0.0, 0.0, 1.0};
      return true;
    }
    double t = std::min(td, 3.0);
    for (int it = 0; it < 60; ++it) {
      const double t2 = t * t;
      const double g = t * (1.0 + t2 * (k.k1 + t2 * (k.k2 + t2 * (k.k3 + t2 * k.k4)))) - td;
      const double dg = 1.0 + t2 * (3.0 * k.k1 + t2 * (5.0 * k.k2 + t2 * (7.0 * k.k3 + t2 * 9.0 * k.k4)));
      if (!(dg > 0.0)) return false;  // θd(θ) must increase: otherwise two directions share a pixel
      const double dt = g / dg;
      t -= dt;
      if (!(t >= 0.0 && t < kPi)) return false;
      if (std::abs(dt) < 1e-14 * (1.0 + t)) {
        const double s = std::sin(t) / td;
        dir = {xd * s, yd * s, std::cos(t)};
        return true;
      }
    }
    return false;
  }
  // Brown–Conrady: 2-D Newton on distort(p) = (xd, yd) from p = (xd, yd).
  glm::dvec2 p(xd, yd);
  for (int it = 0; it < 60; ++it) {
    const double x = p.x, y = p.y, r2 = x * x + y * y;
    const double radial = 1.0 + r2 * (k.k1 + r2 * (k.k2 + r2 * k.k3));
    const double dRadial = k.k1 + r2 * (2.0 * k.k2 + 3.0 * k.k3 * r2);  // d(radial)/d(r²)
    const glm::dvec2 fwd = distort(p);
    const double ex = fwd.x - xd, ey = fwd.y - yd;
    const double jxx = radial + 2.0 * x * x * dRadial + 2.0 * k.p1 * y + 6.0 * k.p2 * x;
    const double jxy = 2.0 * x * y * dRadial + 2.0 * k.p1 * x + 2.0 * k.p2 * y;
    const double jyx = 2.0 * x * y * dRadial + 2.0 * k.p1 * x + 2.0 * k.p2 * y;
    const double jyy = radial + 2.0 * y * y * dRadial + 6.0 * k.p1 * y + 2.0 * k.p2 * x;
    const double det = jxx * jyy - jxy * jyx;
    if (!(det > 0.0)) return false;  // the mapping folds: not invertible here
    const glm::dvec2 step((jyy * ex - jxy * ey) / det, (jxx * ey - jyx * ex) / det);
    p -= step;
    if (!std::isfinite(p.x) || !std::isfinite(p.y)) return false;
    if (std::abs(ex) + std::abs(ey) < 1e-13 * (1.0 + std::abs(xd) + std::abs(yd))) {
      dir = glm::normalize(glm::dvec3(p.x, p.y, 1.0));
      return true;
    }
  }
  return false;
}

void Distortion::checkInvertible(const Intrinsics& K) const {
  if (!enabled()) return;
  // Unbounded, a 65536² sensor took minutes to validate: hence the coarser grid beyond 2048 px.
  const int step = std::max(4, (std::max(K.width, K.height) + 511) / 512);
  for (int y = 0;; y = std::min(y + step, K.height)) {
    for (int x = 0;; x = std::min(x + step, K.width)) {
      const double u = x - 0.5, v = y - 0.5;  // pixel corners bound the field
      glm::dvec3 d;
      if (!undistortDirection((u - K.cx) * (1.0 / K.fx), (v - K.cy) * (1.0 / K.fy), d))
        throw std::invalid_argument("the distortion is not invertible at pixel (" + std::to_string(u) + ", " +
                                    std::to_string(v) + "): the mapping folds or does not converge there");
      if (x == K.width) break;
    }
    if (y == K.height) break;
  }
}

}  // namespace camsim
