// Homogeneous participating media: spectral absorption and scattering coefficients and the
// Henyey–Greenstein phase function (Henyey & Greenstein 1941, ApJ 93, 70).
#pragma once

#include <glm/vec2.hpp>
#include <glm/vec3.hpp>
#include <string>

#include "core/spectrum.h"
#include "scene/scene_desc.h"

namespace camsim {

/// \brief Henyey–Greenstein phase function, in sr⁻¹: p(cosθ) = (1 − g²) / (4π (1 + g² − 2g cosθ)^{3/2}),
/// θ the angle between the light's direction of travel before and after scattering.
double henyeyGreenstein(double cosTheta, double g);
/// Draws the direction light scattered into, given the direction `d` it travelled (unit), from
/// the HG density (which is also the sample's pdf: its weight p/pdf is 1).
glm::dvec3 sampleHenyeyGreenstein(const glm::dvec3& d, double g, glm::dvec2 u);

/// Meteorological visibility (m) of an extinction coefficient σ_ext (m⁻¹): the distance at which
/// a black target's contrast against the horizon sky falls to 2 % (Koschmieder: ln 50 / σ_ext =
/// 3.912 / σ_ext), or infinity for σ_ext = 0.
double koschmiederVisibility_m(double sigmaExt_per_m);

/// \brief A homogeneous medium on the scene's wavelength grid.
class Medium {
 public:
  Medium(const MediumDesc& desc, const WavelengthGrid& grid);
  const std::string& name() const { return name_; }
  const BandValues& sigmaS() const { return sigmaS_; }
  const BandValues& sigmaT() const { return sigmaT_; }
  double g() const { return g_; }
  /// Beer–Lambert transmittance exp(−σ_t·s) per band over a distance s (m), 0 for bands with
  /// σ_t > 0 over an infinite distance.
  BandValues transmittance(double s) const;
  /// True when some band attenuates (σ_t > 0).
  bool attenuates() const { return sigmaT_.maxValue() > 0.0f; }
  /// True when some band scatters (σ_s > 0); a pure absorber only attenuates.
  bool scatters() const { return sigmaS_.maxValue() > 0.0f; }

 private:
  std::string name_;
  BandValues sigmaS_, sigmaT_;
  double g_ = 0.0;
};

}  // namespace camsim
