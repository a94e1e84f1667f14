// The pinhole camera: every ray leaves one point, and the focal-plane irradiance follows the
// camera equation E = π·L·T·cos⁴θ/(4N²) in closed form, N the radiometric f-number.
#pragma once

#include <cmath>
#include <glm/vec3.hpp>

#include "optics/camera_desc.h"
#include "optics/camera_frame.h"

namespace camsim {

class Pinhole {
 public:
  explicit Pinhole(const CameraDesc& desc) : f_(desc.focalLength_m), fNumber_(desc.fNumber) {}

  double imageDistance_m() const { return f_; }  ///< the focal plane sits at f
  double magnification() const { return 0.0; }
  double fNumber() const { return fNumber_; }
  double focusDistance_m() const { return std::numeric_limits<double>::infinity(); }
  double apertureRadius_m() const { return 0.0; }
  double apertureArea_m2() const { return 0.0; }

  /// \brief The camera's ray function for the pinhole (see Camera::rays); no aperture samples.
  template <class T, int N>
  void rays(const CameraFrame& f, const double* __restrict__ x, const double* __restrict__ y, T* __restrict__ ox,
            T* __restrict__ oy, T* __restrict__ oz, T* __restrict__ dx, T* __restrict__ dy, T* __restrict__ dz,
            float* __restrict__ weight) const;

 private:
  double f_, fNumber_;
};

template <class T, int N>
void Pinhole::rays(const CameraFrame& f, const double* __restrict__ x, const double* __restrict__ y, T* __restrict__ ox,
                   T* __restrict__ oy, T* __restrict__ oz, T* __restrict__ dx, T* __restrict__ dy, T* __restrict__ dz,
                   float* __restrict__ weight) const {
  constexpr double kPi = 3.14159265358979323846;
  const glm::vec<3, T> r(f.right), d(f.down), z(f.axis), o(f.position);
  if (f.distortion.enabled()) {
    // Per lane, the undistorted chief ray by Newton's method (checked invertible over the whole
    // field at construction). The camera equation uses the image-side field angle of the
    // distorted point.
    for (int i = 0; i < N; ++i) {
      const double xd = (x[i] - f.K.cx) * f.invFx, yd = (y[i] - f.K.cy) * f.invFy;
      glm::dvec3 c(0.0, 0.0, 1.0);
      f.distortion.undistortDirection(xd, yd, c);
      const double cosImg2 = 1.0 / (1.0 + xd * xd + yd * yd);
      weight[i] = static_cast<float>(kPi / (4.0 * fNumber_ * fNumber_) * cosImg2 * cosImg2);
      ox[i] = o.x;
      oy[i] = o.y;
      oz[i] = o.z;
      const glm::dvec3 w = f.right * c.x + f.down * c.y + f.axis * c.z;
      dx[i] = static_cast<T>(w.x);
      dy[i] = static_cast<T>(w.y);
      dz[i] = static_cast<T>(w.z);
    }
    return;
  }
  const float w0 = static_cast<float>(kPi / (4.0 * fNumber_ * fNumber_));
  for (int i = 0; i < N; ++i) {
    const T a = static_cast<T>((x[i] - f.K.cx) * f.invFx);
    const T b = static_cast<T>((y[i] - f.K.cy) * f.invFy);
    const T inv = T(1) / std::sqrt(a * a + b * b + T(1));
    const T c2 = inv * inv;
    weight[i] = static_cast<float>(w0 * c2 * c2);
    ox[i] = o.x;
    oy[i] = o.y;
    oz[i] = o.z;
    dx[i] = (r.x * a + d.x * b + z.x) * inv;
    dy[i] = (r.y * a + d.y * b + z.y) * inv;
    dz[i] = (r.z * a + d.z * b + z.z) * inv;
  }
}

}  // namespace camsim
