#include "optics/camera.h"

#include <cmath>
#include <glm/geometric.hpp>
#include <stdexcept>
#include <string>

namespace camsim {

namespace {
constexpr double kPi = 3.14159265358979323846;
}

Camera::Camera(const CameraDesc& cam, const PixelArray& pixels, const WavelengthGrid& grid)
    : pixels_(pixels), position_(cam.position_m), fNumber_(cam.fNumber) {
  axis_ = glm::normalize(cam.lookAt_m - cam.position_m);
  right_ = glm::cross(axis_, cam.up);
  const double len = glm::length(right_);
  if (!(len > 1e-12)) throw std::invalid_argument("camera up is parallel to the viewing direction");
  right_ /= len;
  down_ = glm::cross(axis_, right_);  // completes x right, y down, z forward
  f_ = cam.focalLength_m;
  thinLens_ = cam.model == CameraDesc::Model::ThinLens;
  // The pinhole sits its focal plane at f; a thin lens focused at s images it at v = f·s/(s − f).
  v_ = f_;
  focus_ = std::numeric_limits<double>::infinity();
  if (thinLens_) {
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
  K_.width = pixels.imageWidth();
  K_.height = pixels.imageHeight();
  K_.fx = v_ / pixels.pitchX_m;
  K_.fy = v_ / pixels.pitchY_m;
  // OpenCV puts pixel centres at integers, so the full array's geometric centre is
  // ((W−1)/2, (H−1)/2); a region of interest moves it by the region's origin.
  const glm::dvec2 c = cam.principalPoint_px.value_or(glm::dvec2(0.5 * (pixels.width - 1), 0.5 * (pixels.height - 1)));
  K_.cx = pixels.hasRoi() ? c.x - pixels.roiX0 : c.x;
  K_.cy = pixels.hasRoi() ? c.y - pixels.roiY0 : c.y;
  T_ = cam.transmittance.bandAverages(grid);
  invFx_ = 1.0 / K_.fx;
  invFy_ = 1.0 / K_.fy;
  distortion_ = cam.distortion;
  distorted_ = distortion_.model != DistortionDesc::Model::None;
  if (distorted_) {
    if (thinLens_ && distortion_.model == DistortionDesc::Model::KannalaBrandt)
      throw std::invalid_argument("the fisheye (Kannala–Brandt) model needs model: pinhole");
    // The inverse must exist over the whole field: check it on a grid of pixel positions
    // (every 4 px, coarser beyond 2048 px so that at most about 513 × 513 are checked, and the
    // borders, corners included). Unbounded, a 65536² sensor took minutes to validate.
    const int step = std::max(4, (std::max(K_.width, K_.height) + 511) / 512);
    for (int y = 0;; y = std::min(y + step, K_.height)) {
      for (int x = 0;; x = std::min(x + step, K_.width)) {
        const double u = x - 0.5, v = y - 0.5;  // pixel corners bound the field
        glm::dvec3 d;
        if (!undistortDirection((u - K_.cx) * invFx_, (v - K_.cy) * invFy_, d))
          throw std::invalid_argument("the distortion is not invertible at pixel (" + std::to_string(u) + ", " +
                                      std::to_string(v) + "): the mapping folds or does not converge there");
        if (x == K_.width) break;
      }
      if (y == K_.height) break;
    }
  }
}

glm::dvec2 Camera::distort(const glm::dvec2& p) const {
  const DistortionDesc& k = distortion_;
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

bool Camera::undistortDirection(double xd, double yd, glm::dvec3& dir) const {
  const DistortionDesc& k = distortion_;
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

void Camera::apertureSample(double u, double v, double& lx, double& ly) const {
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

glm::dvec3 Camera::direction(double x, double y, double& cosTheta) const {
  const double a = (x - K_.cx) * invFx_, b = (y - K_.cy) * invFy_;
  const double inv = 1.0 / std::sqrt(a * a + b * b + 1.0);
  cosTheta = inv;
  if (distorted_) {
    glm::dvec3 c(0.0, 0.0, 1.0);
    undistortDirection(a, b, c);
    return right_ * c.x + down_ * c.y + axis_ * c.z;
  }
  return (right_ * a + down_ * b + axis_) * inv;
}

double Camera::cameraEquationScalar(double cosTheta) const {
  const double c2 = cosTheta * cosTheta;
  return kPi * c2 * c2 / (4.0 * fNumber_ * fNumber_);
}

double Camera::depth(const glm::dvec3& p) const { return glm::dot(p - position_, axis_); }

}  // namespace camsim
