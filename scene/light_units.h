// Light units: from the quantity a user gives (flux, illuminance at a distance, luminance, ...)
// to the one the light model carries (intensity, irradiance or radiance). Photometric values
// are first divided by the luminous efficacy of the light's spectrum (core/photometry.h).
#pragma once

#include <glm/vec2.hpp>
#include <glm/vec3.hpp>

namespace camsim::light_units {

/// Solid angle of an isotropic point light: flux per unit intensity, 4π sr.
double pointSolidAngle_sr();
/// \brief Flux per unit on-axis intensity of a spot whose intensity falls linearly in cos θ
/// from the inner to the outer cone: Ω = 2π·(1 − (cos θi + cos θo)/2) sr.
double spotSolidAngle_sr(double innerAngle_rad, double outerAngle_rad);
/// Intensity of a light of flux Φ spread over solid angle Ω: I = Φ/Ω (W/sr, or cd from lm).
double intensityFromFlux(double flux, double solidAngle_sr);
/// \brief On-axis intensity that gives illuminance (or irradiance) E at distance d, by the
/// inverse-square law: I = E·d².
double intensityFromIlluminance(double illuminance, double distance_m);
/// \brief Radiance of a one-sided Lambertian emitter of area A sending flux Φ: Φ = π·L·A, so
/// L = Φ/(π·A) (W·sr⁻¹·m⁻², or cd/m² from lm).
double radianceFromFlux(double flux, double area_m2);
/// Emitting area of a sphere of radius r, 4πr².
double sphereArea_m2(double radius_m);
/// Emitting area of a rectangle of `size` scaled by a transform's (uniform) scale.
double rectangleArea_m2(const glm::dvec2& size_m, const glm::dvec3& scale);

}  // namespace camsim::light_units
