#include "optics/thin_lens.h"

#include <algorithm>
#include <stdexcept>

namespace camsim {

namespace {
constexpr double kPi = 3.14159265358979323846;
}

ThinLens::ThinLens(const CameraDesc& cam) : f_(cam.focalLength_m), fNumber_(cam.fNumber) {
  // A thin lens focused at s images it at v = f·s/(s − f); at infinity, at f.
  v_ = f_;
  focus_ = cam.focusDistance_m;
  if (std::isfinite(focus_)) {
    if (!(focus_ > f_)) throw std::invalid_argument("focus distance must exceed the focal length");
    v_ = f_ * focus_ / (focus_ - f_);
    magnification_ = v_ / focus_;
  }
  if (cam.apertureDiameter_m) {
    apertureRadius_ = 0.5 * *cam.apertureDiameter_m;
    fNumber_ = f_ / *cam.apertureDiameter_m;
  } else {
    // The stop that makes the f-number radiometric: sinα = 1/(2·N(1+m)) at the image, so the
    // on-axis irradiance is exactly π·L/(4N²(1+m)²), as the camera equation says, at any speed.
    const double sinA = 1.0 / (2.0 * fNumber_ * (1.0 + magnification_));
    if (!(sinA < 1.0)) throw std::invalid_argument("the working f-number N(1+m) must exceed 0.5");
    apertureRadius_ = v_ * sinA / std::sqrt(1.0 - sinA * sinA);
  }
  apertureArea_ = kPi * apertureRadius_ * apertureRadius_;
  polygon_ = cam.aperture == CameraDesc::Aperture::Polygon;
  blades_ = cam.blades;
  bladeRotation_ = cam.bladeRotation_rad;
  // A regular polygon of the circle's area: (n/2)·R²·sin(2π/n) = π·r².
  if (polygon_) polygonRadius_ = apertureRadius_ * std::sqrt(2.0 * kPi / (blades_ * std::sin(2.0 * kPi / blades_)));
}

void ThinLens::apertureSample(double u, double v, double& lx, double& ly) const {
  if (!polygon_) {
    // Shirley–Chiu concentric map: keeps the square's stratification on the disk.
    const double a = 2.0 * u - 1.0, b = 2.0 * v - 1.0;
    if (a == 0.0 && b == 0.0) {
      lx = ly = 0.0;
      return;
    }
    double r, phi;
    if (std::abs(a) > std::abs(b)) {
      r = a;
      phi = (kPi / 4.0) * (b / a);
    } else {
      r = b;
      phi = kPi / 2.0 - (kPi / 4.0) * (a / b);
    }
    lx = apertureRadius_ * r * std::cos(phi);
    ly = apertureRadius_ * r * std::sin(phi);
    return;
  }
  // Polygon: u picks one of n equal triangles (and is reused inside it), then a uniform point
  // of the triangle (centre, vertex k, vertex k+1).
  const double scaled = u * blades_;
  const int k = std::min(blades_ - 1, static_cast<int>(scaled));
  double s = scaled - k, t = v;
  if (s + t > 1.0) {
    s = 1.0 - s;
    t = 1.0 - t;
  }
  const double a0 = bladeRotation_ + 2.0 * kPi * k / blades_, a1 = a0 + 2.0 * kPi / blades_;
  lx = polygonRadius_ * (s * std::cos(a0) + t * std::cos(a1));
  ly = polygonRadius_ * (s * std::sin(a0) + t * std::sin(a1));
}

}  // namespace camsim
