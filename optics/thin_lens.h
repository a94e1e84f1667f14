// The thin lens: each ray leaves a point of the stop toward its pixel's point on the plane in
// focus, and carries the weight A·cos⁴θ/v² of that aperture sample, so that the focal-plane
// irradiance E = ∫ L·T·cos⁴θ/v² dA integrates over the stop (Monte Carlo). The stop is a
// circle or a regular polygon of the same area, sized by the sine condition so that the
// f-number is radiometric at any speed.
#pragma once

#include <cmath>
#include <glm/geometric.hpp>
#include <glm/vec3.hpp>

#include "optics/camera_desc.h"
#include "optics/camera_frame.h"

namespace camsim {

class ThinLens {
 public:
  /// Throws std::invalid_argument for a focus nearer than f or a working f-number ≤ 0.5.
  explicit ThinLens(const CameraDesc& desc);

  /// Image distance v (lens to sensor): f·s/(s − f) focused at s, f at infinity.
  double imageDistance_m() const { return v_; }
  double magnification() const { return magnification_; }  ///< m = v/s
  double fNumber() const { return fNumber_; }
  double focusDistance_m() const { return focus_; }
  double apertureRadius_m() const { return apertureRadius_; }  ///< of the circle (the polygon has its area)
  double apertureArea_m2() const { return apertureArea_; }
  /// Maps a uniform square sample to the stop, in metres, in the lens plane (camera frame).
  void apertureSample(double u, double v, double& lx, double& ly) const;

  /// \brief The camera's ray function for the thin lens (see Camera::rays). Without aperture
  /// samples (lu = lv = nullptr) every ray leaves the centre of the stop: the chief rays.
  template <class T, int N>
  void rays(const CameraFrame& f, const double* __restrict__ x, const double* __restrict__ y,
            const double* __restrict__ lu, const double* __restrict__ lv, T* __restrict__ ox, T* __restrict__ oy,
            T* __restrict__ oz, T* __restrict__ dx, T* __restrict__ dy, T* __restrict__ dz,
            float* __restrict__ weight) const;

 private:
  double f_ = 0.0, v_ = 0.0, focus_ = 0.0, magnification_ = 0.0, fNumber_ = 0.0;
  double apertureRadius_ = 0.0, apertureArea_ = 0.0;
  bool polygon_ = false;
  int blades_ = 6;
  double bladeRotation_ = 0.0, polygonRadius_ = 0.0;
};

template <class T, int N>
void ThinLens::rays(const CameraFrame& f, const double* __restrict__ x, const double* __restrict__ y,
                    const double* __restrict__ lu, const double* __restrict__ lv, T* __restrict__ ox,
                    T* __restrict__ oy, T* __restrict__ oz, T* __restrict__ dx, T* __restrict__ dy,
                    T* __restrict__ dz, float* __restrict__ weight) const {
  const bool infinite = std::isinf(focus_);
  for (int i = 0; i < N; ++i) {
    double lx = 0.0, ly = 0.0;
    if (lu) apertureSample(lu[i], lv[i], lx, ly);
    // Image-plane coordinates of the sample (m), upright; the sensor point sits at (−xs, −ys, −v).
    // With distortion, those of the undistorted chief ray (found by Newton's method).
    double xs, ys;
    glm::dvec3 c(0.0, 0.0, 1.0);
    if (f.distortion.enabled()) {
      const double xd = (x[i] - f.K.cx) * f.invFx, yd = (y[i] - f.K.cy) * f.invFy;
      f.distortion.undistortDirection(xd, yd, c);
      xs = c.x / c.z * v_;
      ys = c.y / c.z * v_;
    } else {
      xs = (x[i] - f.K.cx) * f.pixels.pitchX_m;
      ys = (y[i] - f.K.cy) * f.pixels.pitchY_m;
    }
    // Irradiance weight of this stop sample: A·cos⁴θ/v², θ the angle of the ray from the stop
    // to where the pixel really is — with distortion its distorted position, not that of the
    // undistorted chief ray — as the pinhole's cos⁴ uses (docs/physics.md, "Natural vignetting").
    const double px = (x[i] - f.K.cx) * f.pixels.pitchX_m, py = (y[i] - f.K.cy) * f.pixels.pitchY_m;
    const double r2 = (lx + px) * (lx + px) + (ly + py) * (ly + py) + v_ * v_;
    weight[i] = static_cast<float>(apertureArea_ * v_ * v_ / (r2 * r2));
    // Toward the pixel's point on the plane in focus (or, focused at infinity, parallel to the
    // chief ray).
    if (f.distortion.enabled()) {
      if (!infinite) c = glm::normalize(glm::dvec3(xs / v_ * focus_ - lx, ys / v_ * focus_ - ly, focus_));
    } else {
      double cx, cy, cz;
      if (infinite) {
        cx = xs / v_;
        cy = ys / v_;
        cz = 1.0;
      } else {
        cx = xs / v_ * focus_ - lx;
        cy = ys / v_ * focus_ - ly;
        cz = focus_;
      }
      const double inv = 1.0 / std::sqrt(cx * cx + cy * cy + cz * cz);
      c = {cx * inv, cy * inv, cz * inv};
    }
    const glm::dvec3 org = f.position + f.right * lx + f.down * ly;
    ox[i] = static_cast<T>(org.x);
    oy[i] = static_cast<T>(org.y);
    oz[i] = static_cast<T>(org.z);
    dx[i] = static_cast<T>(f.right.x * c.x + f.down.x * c.y + f.axis.x * c.z);
    dy[i] = static_cast<T>(f.right.y * c.x + f.down.y * c.y + f.axis.y * c.z);
    dz[i] = static_cast<T>(f.right.z * c.x + f.down.z * c.y + f.axis.z * c.z);
  }
}

}  // namespace camsim
