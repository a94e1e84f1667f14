// An analytic clear sky and the sun seen through it: Preetham, Shirley & Smits, "A Practical
// Analytic Model for Daylight" (SIGGRAPH 1999). The sky's luminance and chromaticity follow
// Perez's five-parameter distribution, fitted linearly in turbidity; its spectrum is the CIE
// daylight spectrum of that chromaticity (CIE 15:2004 §3.1, components S0, S1, S2), scaled to the
// luminance. The sun is the extraterrestrial solar radiance attenuated along its path by Rayleigh
// and aerosol scattering, ozone, mixed gases and water vapour (the paper's Appendix A.3, after
// Iqbal 1983). Directions are z up; the model says nothing below the horizon.
#pragma once

#include <glm/vec3.hpp>

#include "core/spectrum.h"

namespace camsim::sky {

/// The wavelengths the model's tables cover (the solar table starts at 380 nm, the absorption
/// tables end at 800 nm).
inline constexpr double kMin_nm = 380.0, kMax_nm = 800.0;
/// Turbidity the fit holds for (Preetham et al. fit 2–10; below 1.7 the zenith luminance's slope
/// in tan χ turns negative).
inline constexpr double kMinTurbidity = 1.7, kMaxTurbidity = 10.0;
/// The sun's angular diameter, as the solar radiance table assumes: its radiance times the disc's
/// solid angle π·sin²(0.26665°) = 6.80·10⁻⁵ sr gives the tabulated solar irradiance.
inline constexpr double kSunAngularDiameter_rad = 2.0 * 0.26665 * 3.14159265358979323846 / 180.0;

/// CIE daylight component S0, S1 or S2 (i = 0, 1, 2), 300–830 nm by 10 nm (CIE 15:2004 Table T.2).
const Spectrum& daylightComponent(int i);
/// The weights of S1 and S2 for the CIE daylight of chromaticity (x, y) (CIE 15:2004 eq. 3.5).
void daylightWeights(double x, double y, double& m1, double& m2);

/// \brief The Preetham sky for a turbidity and a sun direction (unit, z up, above the horizon).
class Preetham {
 public:
  Preetham(double turbidity, const glm::dvec3& toSun);
  /// CIE 1931 chromaticity (x, y) and luminance Y (cd/m²) of the sky seen along unit d, d.z > 0.
  void xyY(const glm::dvec3& d, double& x, double& y, double& Y) const;
  double zenithLuminance_cd_per_m2() const { return zenith_[0]; }
  const glm::dvec3& toSun() const { return sun_; }

 private:
  double coef_[3][5];  // Perez A..E for Y, x, y
  double zenith_[3];   // Y (cd/m²), x, y at the zenith
  double norm_[3];     // zenith value / F(0, θs)
  glm::dvec3 sun_;
};

/// The sun's transmittance from the top of the atmosphere to the ground at wavelength nm, for a
/// sun at zenith angle θs (relative air mass after Kasten) and the sky's turbidity.
double sunTransmittance(double nm, double turbidity, double sunZenith_rad);
/// The sun's spectral irradiance on a surface facing it at the ground, W·m⁻²·nm⁻¹, tabulated by
/// 5 nm over [kMin_nm, kMax_nm].
Spectrum sunIrradiance(double turbidity, double sunZenith_rad);

}  // namespace camsim::sky
