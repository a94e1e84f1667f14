// Homogeneous participating media: spectral absorption and scattering coefficients and the
// Henyey–Greenstein phase function (Henyey & Greenstein 1941, ApJ 93, 70).
#pragma once

#include <glm/vec2.hpp>
#include <glm/vec3.hpp>
#include <memory>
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

/// \brief A medium on the scene's wavelength grid: homogeneous, or its coefficients scaled by a
/// density grid (heterogeneous).
class Medium {
 public:
  Medium(const MediumDesc& desc, const WavelengthGrid& grid);
  const std::string& name() const { return name_; }
  /// Coefficients per band: the medium's own, or per unit density for a heterogeneous one.
  const BandValues& sigmaS() const { return sigmaS_; }
  const BandValues& sigmaT() const { return sigmaT_; }
  double g() const { return g_; }
  /// Beer–Lambert transmittance exp(−σ_t·s) per band over a distance s (m), 0 for bands with
  /// σ_t > 0 over an infinite distance.
  BandValues transmittance(double s) const;
  /// True when some band scatters (σ_s > 0); a pure absorber only attenuates.
  bool scatters() const { return sigmaS_.maxValue() > 0.0f; }

  /// A density grid scales the coefficients: tracked by delta and ratio tracking.
  bool heterogeneous() const { return grid_ != nullptr; }
  /// The density at world point p (trilinear between voxel centres, 0 beyond the grid).
  double density(const glm::dvec3& p) const;
  /// A bound of σ_t over every band and point (m⁻¹): the trackers' majorant.
  double majorant() const { return majorant_; }
  /// The part [t0, t1] of o + t·d, t in [0, tMax], where the density may be non-zero; false
  /// when the ray misses the grid.
  bool clip(const glm::dvec3& o, const glm::dvec3& d, double tMax, double& t0, double& t1) const;

 private:
  std::string name_;
  BandValues sigmaS_, sigmaT_;
  double g_ = 0.0;
  std::shared_ptr<const DensityGridDesc> grid_;
  double majorant_ = 0.0;
  bool grey_ = true;  // every band's σ_t the same
};

}  // namespace camsim
