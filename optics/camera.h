// The camera interface: pose, the pixel array's image and its intrinsics, the lens model (a
// pinhole or a thin lens, each in its own file) and the one ray function that both renders
// and projects. The pinhole follows the camera equation E = π·L·T·cos⁴θ/(4N²) in closed
// form; the thin lens integrates over its stop.
#pragma once

#include <glm/geometric.hpp>
#include <glm/vec3.hpp>
#include <variant>

#include "core/pixel_array.h"
#include "core/spectrum.h"
#include "optics/camera_desc.h"
#include "optics/camera_frame.h"
#include "optics/distortion.h"
#include "optics/pinhole.h"
#include "optics/thin_lens.h"

namespace camsim {

/// \brief A ray from the camera in double precision, with its irradiance weight.
struct CameraRay {
  glm::dvec3 origin{0.0}, direction{0.0, 0.0, 1.0};
  float weight = 0.0f;  ///< radiance → focal-plane irradiance (before T)
};

class Camera {
 public:
  /// The image is the pixel array's region of interest (or the whole array): its intrinsics
  /// are those of the cropped image, the principal point moved by the region's origin
  /// (OpenCV's convention for a crop). Throws std::invalid_argument for impossible optics or a
  /// distortion that is not invertible over the image.
  Camera(const CameraDesc& camera, const PixelArray& pixels, const WavelengthGrid& grid);

  /// \brief The ray function. N rays for pixel coordinates (x, y) (pixel centres at integers)
  /// and aperture samples (lu, lv) in [0,1)² (ignored by the pinhole; nullptr: the centre of
  /// the stop). Out: origins, unit directions in T (float as Embree traces them, or double)
  /// and the weight A·cos⁴θ/v² (thin lens) or π·cos⁴θ/(4N²) (pinhole) that turns radiance into
  /// focal-plane irradiance (before T). The renderer's rays and the projection the tests
  /// check against OpenCV are this one function.
  template <class T, int N>
  void rays(const double* __restrict__ x, const double* __restrict__ y, const double* __restrict__ lu,
            const double* __restrict__ lv, T* __restrict__ ox, T* __restrict__ oy, T* __restrict__ oz,
            T* __restrict__ dx, T* __restrict__ dy, T* __restrict__ dz, float* __restrict__ weight) const {
    if (const auto* p = std::get_if<Pinhole>(&model_))
      p->rays<T, N>(frame_, x, y, ox, oy, oz, dx, dy, dz, weight);
    else
      std::get<ThinLens>(model_).rays<T, N>(frame_, x, y, lu, lv, ox, oy, oz, dx, dy, dz, weight);
  }
  /// The renderer's camera rays: the ray function in single precision.
  template <int N>
  void generate(const double* x, const double* y, const double* lu, const double* lv, float* ox, float* oy, float* oz,
                float* dx, float* dy, float* dz, float* weight) const {
    rays<float, N>(x, y, lu, lv, ox, oy, oz, dx, dy, dz, weight);
  }
  /// \brief The chief ray of continuous pixel coordinate (x, y): the ray function in double
  /// precision through the centre of the stop (the AOVs' ray, and the projection the tests
  /// check against OpenCV).
  CameraRay chiefRay(double x, double y) const;
  /// The chief ray's world-space unit direction.
  glm::dvec3 direction(double x, double y) const { return chiefRay(x, y).direction; }

  const Intrinsics& intrinsics() const { return frame_.K; }
  const PixelArray& pixels() const { return frame_.pixels; }
  const glm::dvec3& position() const { return frame_.position; }
  const glm::dvec3& axis() const { return frame_.axis; }  ///< optical axis in world space
  const glm::dvec3& right() const { return frame_.right; }
  const glm::dvec3& down() const { return frame_.down; }
  bool samplesAperture() const { return std::holds_alternative<ThinLens>(model_); }
  const BandValues& transmittance() const { return T_; }
  /// Distance along the optical axis to a world point (m): OpenCV's z in the camera frame.
  double depth(const glm::dvec3& p) const { return glm::dot(p - frame_.position, frame_.axis); }
  const CameraDesc& desc() const { return desc_; }
  const Distortion& distortion() const { return frame_.distortion; }

  /// Lens geometry: image distance v (lens to sensor), magnification m = v/s, working
  /// f-number N(1+m), the stop's diameter (circle) and area (a pinhole's are 0).
  double imageDistance_m() const { return lens([](const auto& m) { return m.imageDistance_m(); }); }
  double magnification() const { return lens([](const auto& m) { return m.magnification(); }); }
  double fNumber() const { return lens([](const auto& m) { return m.fNumber(); }); }
  /// The image-side numerical aperture of the rendered cone, sin α: R/√(R² + v²) for the thin
  /// lens's stop of radius R at distance v; 1/(2N) for the pinhole (its camera equation).
  double imageSideNA() const;
  /// The working f-number of what is rendered, 1/(2·NA): the on-axis irradiance is
  /// π·L·T/(4·N_w²) = π·L·T·NA². With `f_number` (the sine condition) it is N(1+m); with
  /// `aperture_diameter_mm` it is √(v² + R²)/(2R), a little above the paraxial v/D.
  double workingFNumber() const { return 0.5 / imageSideNA(); }
  /// The paraxial working f-number v/D of the thin lens (N for the pinhole).
  double paraxialWorkingFNumber() const;
  /// The stop's diameter (circle); a polygon has the circle's area. The thin lens's stop is its
  /// entrance pupil.
  double apertureDiameter_m() const { return 2.0 * lens([](const auto& m) { return m.apertureRadius_m(); }); }
  /// The entrance pupil's diameter: the thin lens's stop; for the pinhole, that of the thin lens
  /// at infinity with its cone, 2f·tan α.
  double entrancePupilDiameter_m() const;
  /// Depth of field of the rendered aperture for a circle of confusion c: the object distances
  /// whose blur A·|v_d − v|/v_d equals c, v_d = v·A/(A ± c) (far: +inf beyond the hyperfocal).
  double nearLimit_m(double coc_m) const;
  double farLimit_m(double coc_m) const;
  double apertureArea_m2() const { return lens([](const auto& m) { return m.apertureArea_m2(); }); }
  double focusDistance_m() const { return lens([](const auto& m) { return m.focusDistance_m(); }); }
  double focalLength_m() const { return desc_.focalLength_m; }
  /// Hyperfocal distance for circle of confusion c, from the rendered entrance pupil D:
  /// H = f·D/c + f (= f²/(N·c) + f when D = f/N).
  double hyperfocal_m(double coc_m) const {
    const double f = focalLength_m();
    return f * entrancePupilDiameter_m() / coc_m + f;
  }

 private:
  template <class F>
  double lens(F&& f) const {
    return std::visit(f, model_);
  }

  CameraDesc desc_;
  std::variant<Pinhole, ThinLens> model_;
  CameraFrame frame_;
  BandValues T_;
};

}  // namespace camsim
