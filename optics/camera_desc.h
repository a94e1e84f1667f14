// The camera as the config describes it: pose, lens model, stop, focus, distortion, in SI units.
#pragma once

#include <glm/vec2.hpp>
#include <glm/vec3.hpp>
#include <limits>
#include <optional>

#include "core/spectrum.h"
#include "optics/distortion.h"

namespace camsim {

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

}  // namespace camsim
