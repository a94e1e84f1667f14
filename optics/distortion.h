// Lens distortion in OpenCV's models: the forward map of cv::projectPoints (Brown–Conrady) and
// cv::fisheye::projectPoints (Kannala–Brandt), its inverse by Newton's method, and the check
// that the inverse exists over a whole field.
#pragma once

#include <glm/vec2.hpp>
#include <glm/vec3.hpp>

namespace camsim {

struct Intrinsics;

/// \brief Lens distortion in OpenCV's models and coefficient order: Brown–Conrady
/// (k1, k2, p1, p2, k3; cv::projectPoints) or Kannala–Brandt (k1..k4; cv::fisheye::projectPoints).
struct DistortionDesc {
  enum class Model { None, BrownConrady, KannalaBrandt };
  Model model = Model::None;
  double k1 = 0, k2 = 0, p1 = 0, p2 = 0, k3 = 0, k4 = 0;
};

class Distortion {
 public:
  Distortion() = default;
  explicit Distortion(const DistortionDesc& desc) : d_(desc) {}

  bool enabled() const { return d_.model != DistortionDesc::Model::None; }
  const DistortionDesc& desc() const { return d_; }
  /// \brief OpenCV's forward model: the distorted normalised image point of the undistorted
  /// one (x', y') = (X/Z, Y/Z) (fisheye: of the direction with that tangent).
  glm::dvec2 distort(const glm::dvec2& undistorted) const;
  /// \brief The inverse: the camera-frame unit direction whose OpenCV projection lands on the
  /// distorted normalised image point (xd, yd). Newton's method, converged to 1e-13; false when
  /// it does not converge or the mapping folds there (not invertible).
  bool undistortDirection(double xd, double yd, glm::dvec3& dirCamera) const;
  /// \brief Throws std::invalid_argument unless the inverse exists over the whole image of K:
  /// checked on a grid of pixel corners every 4 px (coarser beyond 2048 px, so that at most
  /// about 513 × 513 points are checked), the borders and corners included.
  void checkInvertible(const Intrinsics& K) const;

 private:
  DistortionDesc d_;
};

}  // namespace camsim
