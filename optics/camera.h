// The camera interface: pose, focal plane, intrinsics, ray generation and the camera equation,
// for a pinhole and for a thin lens with a circular or polygonal aperture.
#pragma once

#include <cmath>
#include <glm/geometric.hpp>
#include <glm/vec2.hpp>
#include <glm/vec3.hpp>
#include <limits>
#include <optional>

#include "core/pixel_array.h"
#include "core/spectrum.h"

namespace camsim {


/// \brief Lens distortion in OpenCV's models and coefficient order: Brown–Conrady
/// (k1, k2, p1, p2, k3; cv::projectPoints) or Kannala–Brandt (k1..k4; cv::fisheye::projectPoints).
struct DistortionDesc {
  enum class Model { None, BrownConrady, KannalaBrandt };
  Model model = Model::None;
  double k1 = 0, k2 = 0, p1 = 0, p2 = 0, k3 = 0, k4 = 0;
};

struct CameraDesc {
  enum class Model { Pinhole, ThinLens };
  enum class Aperture { Circle, Polygon };
  Model model = Model::Pinhole;
  glm::dvec3 position_m{0.0, -1.5, 0.5};
  glm::dvec3 lookAt_m{0.0, 0.0, 0.2};
  glm::dvec3 up{0.0, 0.0, 1.0};
  double focalLength_m = 8e-3;
  double fNumber = 2.8;                                 ///< radiometric f-number N
  std::optional<double> apertureDiameter_m;             ///< thin lens: a stop diameter instead of N
  double focusDistance_m = std::numeric_limits<double>::infinity();  ///< thin lens, from the lens
  Aperture aperture = Aperture::Circle;
  int blades = 6;                                       ///< polygonal aperture
  double bladeRotation_rad = 0.0;
  Spectrum transmittance = Spectrum::constant(1.0);     ///< lens transmittance T(λ)
  std::optional<glm::dvec2> principalPoint_px;          ///< (cx, cy); image centre if unset
  DistortionDesc distortion;
  bool diffraction = false;  ///< convolve the irradiance with the stop's Airy PSF, band by band
};

/// \brief Pinhole intrinsics in the OpenCV convention: pixel centres at integer coordinates,
/// x right, y down, the optical axis +z.
struct Intrinsics {
  double fx = 0, fy = 0, cx = 0, cy = 0;
  int width = 0, height = 0;
};

/// \brief A camera. The pinhole's rays leave one point and its focal-plane irradiance follows
/// the camera equation E = π·L·T·cos⁴θ/(4N²) in closed form. The thin lens samples its aperture:
/// each ray leaves a point of the stop toward its pixel's point on the plane in focus, and
/// carries the weight A·cos⁴θ/v² of that aperture sample, so that E = ∫ L·T·cos⁴θ/v² dA.
class Camera {
 public:
  /// The image is the pixel array's region of interest (or the whole array): its intrinsics
  /// are those of the cropped image, the principal point moved by the region's origin
  /// (OpenCV's convention for a crop).
  Camera(const CameraDesc& camera, const PixelArray& pixels, const WavelengthGrid& grid);

  const Intrinsics& intrinsics() const { return K_; }
  const PixelArray& pixels() const { return pixels_; }
  const glm::dvec3& position() const { return position_; }
  /// Optical axis in world space.
  const glm::dvec3& axis() const { return axis_; }
  bool samplesAperture() const { return thinLens_; }

  /// \brief World-space unit direction of the chief ray (through the pinhole or the lens
  /// centre) for continuous pixel coordinate (x, y), and cosθ to the optical axis.
  glm::dvec3 direction(double x, double y, double& cosTheta) const;
  /// \brief Camera rays for N samples: pixel coordinates (x, y), aperture samples (lu, lv) in
  /// [0,1)² (unused by the pinhole). Out: origins, unit directions (single precision, as Embree
  /// traces them) and the weight that turns radiance into focal-plane irradiance (before T).
  template <int N>
  void generate(const double* __restrict__ x, const double* __restrict__ y, const double* __restrict__ lu,
                const double* __restrict__ lv, float* __restrict__ ox, float* __restrict__ oy,
                float* __restrict__ oz, float* __restrict__ dx, float* __restrict__ dy,
                float* __restrict__ dz, float* __restrict__ weight) const;
  /// Scalar part π·cos⁴θ/(4N²) of the pinhole camera equation (without T).
  double cameraEquationScalar(double cosTheta) const;
  const BandValues& transmittance() const { return T_; }
  /// Distance along the optical axis to a world point (m): OpenCV's z in the camera frame.
  double depth(const glm::dvec3& p) const;
  const glm::dvec3& right() const { return right_; }
  const glm::dvec3& down() const { return down_; }

  /// Thin-lens geometry: image distance v (lens to sensor), magnification m = v/s, working
  /// f-number N(1+m), the stop's radius (circle) and area.
  double imageDistance_m() const { return v_; }
  double magnification() const { return magnification_; }
  double workingFNumber() const { return fNumber_ * (1.0 + magnification_); }
  double apertureDiameter_m() const { return 2.0 * apertureRadius_; }
  double apertureArea_m2() const { return apertureArea_; }
  double focusDistance_m() const { return focus_; }
  double fNumber() const { return fNumber_; }
  double focalLength_m() const { return f_; }
  const DistortionDesc& distortion() const { return distortion_; }
  /// \brief OpenCV's forward model: the distorted normalised image point of the undistorted
  /// one (x', y') = (X/Z, Y/Z) (fisheye: of the direction with that tangent).
  glm::dvec2 distort(const glm::dvec2& undistorted) const;
  /// \brief The inverse: the camera-frame unit direction whose OpenCV projection lands on the
  /// distorted normalised image point (xd, yd). Newton's method, converged to 1e-13; false when
  /// it does not converge or the mapping folds there (not invertible).
  bool undistortDirection(double xd, double yd, glm::dvec3& dirCamera) const;
  /// Hyperfocal distance for circle of confusion c: H = f²/(N·c) + f.
  double hyperfocal_m(double coc_m) const { return f_ * f_ / (fNumber_ * coc_m) + f_; }

 private:
  // Maps a uniform square sample to the stop, in metres, in the lens plane (camera frame).
  void apertureSample(double u, double v, double& lx, double& ly) const;

  Intrinsics K_;
  PixelArray pixels_;
  glm::dvec3 position_, right_, down_, axis_;
  double fNumber_;
  double invFx_ = 0.0, invFy_ = 0.0;
  BandValues T_;
  bool thinLens_ = false;
  double f_ = 0.0, v_ = 0.0, focus_ = 0.0, magnification_ = 0.0;
  double apertureRadius_ = 0.0, apertureArea_ = 0.0;
  DistortionDesc distortion_;
  bool distorted_ = false;
  bool polygon_ = false;
  int blades_ = 6;
  double bladeRotation_ = 0.0, polygonRadius_ = 0.0;
};

template <int N>
void Camera::generate(const double* __restrict__ x, const double* __restrict__ y, const double* __restrict__ lu,
                      const double* __restrict__ lv, float* __restrict__ ox, float* __restrict__ oy,
                      float* __restrict__ oz, float* __restrict__ dx, float* __restrict__ dy,
                      float* __restrict__ dz, float* __restrict__ weight) const {
  const glm::vec3 r(right_), d(down_), z(axis_), o(position_);
  if (distorted_) {
    // Distortion: per lane, the undistorted chief ray by Newton's method (checked invertible
    // over the whole field at construction), then as without distortion. The camera equation
    // uses the image-side field angle of the distorted point.
    for (int i = 0; i < N; ++i) {
      const double xd = (x[i] - K_.cx) * invFx_, yd = (y[i] - K_.cy) * invFy_;
      glm::dvec3 c(0.0, 0.0, 1.0);
      undistortDirection(xd, yd, c);
      const double cosImg2 = 1.0 / (1.0 + xd * xd + yd * yd);
      if (!thinLens_) {
        weight[i] = static_cast<float>(3.14159265358979323846 / (4.0 * fNumber_ * fNumber_) * cosImg2 * cosImg2);
        ox[i] = o.x;
        oy[i] = o.y;
        oz[i] = o.z;
      } else {
        const double xs = c.x / c.z * v_, ys = c.y / c.z * v_;
        double lx, ly;
        apertureSample(lu[i], lv[i], lx, ly);
        const double r2 = (lx + xs) * (lx + xs) + (ly + ys) * (ly + ys) + v_ * v_;
        weight[i] = static_cast<float>(apertureArea_ * v_ * v_ / (r2 * r2));
        if (std::isfinite(focus_)) c = glm::normalize(glm::dvec3(xs / v_ * focus_ - lx, ys / v_ * focus_ - ly, focus_));
        const glm::dvec3 org = position_ + right_ * lx + down_ * ly;
        ox[i] = static_cast<float>(org.x);
        oy[i] = static_cast<float>(org.y);
        oz[i] = static_cast<float>(org.z);
      }
      const glm::dvec3 w = right_ * c.x + down_ * c.y + axis_ * c.z;
      dx[i] = static_cast<float>(w.x);
      dy[i] = static_cast<float>(w.y);
      dz[i] = static_cast<float>(w.z);
    }
    return;
  }
  if (!thinLens_) {
    const float w0 = static_cast<float>(3.14159265358979323846 / (4.0 * fNumber_ * fNumber_));
    for (int i = 0; i < N; ++i) {
      const float a = static_cast<float>((x[i] - K_.cx) * invFx_);
      const float b = static_cast<float>((y[i] - K_.cy) * invFy_);
      const float inv = 1.0f / std::sqrt(a * a + b * b + 1.0f);
      const float c2 = inv * inv;
      weight[i] = w0 * c2 * c2;
      ox[i] = o.x;
      oy[i] = o.y;
      oz[i] = o.z;
      dx[i] = (r.x * a + d.x * b + z.x) * inv;
      dy[i] = (r.y * a + d.y * b + z.y) * inv;
      dz[i] = (r.z * a + d.z * b + z.z) * inv;
    }
    return;
  }
  const bool infinite = std::isinf(focus_);
  for (int i = 0; i < N; ++i) {
    // Image-plane coordinates of the sample (m), upright; the sensor point sits at (−xs, −ys, −v).
    const double xs = (x[i] - K_.cx) * pixels_.pitchX_m, ys = (y[i] - K_.cy) * pixels_.pitchY_m;
    double lx, ly;
    apertureSample(lu[i], lv[i], lx, ly);
    // Irradiance weight of this stop sample: A·cos⁴θ/v², θ the angle of the sensor-to-stop ray.
    const double r2 = (lx + xs) * (lx + xs) + (ly + ys) * (ly + ys) + v_ * v_;
    weight[i] = static_cast<float>(apertureArea_ * v_ * v_ / (r2 * r2));
    // Toward the pixel's point on the plane in focus (or, focused at infinity, parallel to the
    // chief ray).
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
    cx *= inv;
    cy *= inv;
    cz *= inv;
    const glm::dvec3 org = position_ + right_ * lx + down_ * ly;
    ox[i] = static_cast<float>(org.x);
    oy[i] = static_cast<float>(org.y);
    oz[i] = static_cast<float>(org.z);
    dx[i] = static_cast<float>(right_.x * cx + down_.x * cy + axis_.x * cz);
    dy[i] = static_cast<float>(right_.y * cx + down_.y * cy + axis_.y * cz);
    dz[i] = static_cast<float>(right_.z * cx + down_.z * cy + axis_.z * cz);
  }
}

}  // namespace camsim
