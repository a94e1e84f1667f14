// Microfacet reflection and refraction: the GGX (Trowbridge–Reitz) distribution of normals with
// Smith's height-correlated masking-shadowing, sampled by its visible normals, and Fresnel's
// equations for dielectrics and conductors. Directions are in the local shading frame (normal
// +z, the roughness axes x and y).
//   Trowbridge & Reitz 1975; Walter, Marschner, Li & Torrance 2007, "Microfacet Models for
//   Refraction through Rough Surfaces" (EGSR); Heitz 2014, "Understanding the Masking-Shadowing
//   Function in Microfacet-Based BRDFs" (JCGT 3(2)); Heitz 2018, "Sampling the GGX Distribution
//   of Visible Normals" (JCGT 7(4)); Born & Wolf, Principles of Optics, §1.5 and §13.2.
#pragma once

#include <glm/vec2.hpp>
#include <glm/vec3.hpp>

namespace camsim {

/// \brief GGX with roughness αx, αy along the frame's x and y axes (α = roughness², as glTF and
/// Disney's principled BRDF parameterise it).
struct Ggx {
  double ax = 0.5, ay = 0.5;
  /// Below this α a surface is a mirror (or a clear interface): a delta lobe, sampled only.
  static constexpr double kSmoothAlpha = 1e-3;
  bool smooth() const { return ax < kSmoothAlpha && ay < kSmoothAlpha; }
  /// D(m): microfacet normals' density per unit projected area (sr⁻¹); ∫D(m)·m.z dm = 1.
  double D(const glm::dvec3& m) const;
  /// Smith's Λ(w), from which G1 = 1/(1 + Λ).
  double lambda(const glm::dvec3& w) const;
  double G1(const glm::dvec3& w) const { return 1.0 / (1.0 + lambda(w)); }
  /// Height-correlated masking-shadowing G2 = 1/(1 + Λ(wo) + Λ(wi)) (Heitz 2014, eq. 99).
  double G2(const glm::dvec3& wo, const glm::dvec3& wi) const { return 1.0 / (1.0 + lambda(wo) + lambda(wi)); }
  /// A normal m visible from wo (wo.z > 0), with density D_wo(m) = G1(wo)·max(0, wo·m)·D(m)/wo.z.
  glm::dvec3 sampleVisible(const glm::dvec3& wo, glm::dvec2 u) const;
  double visiblePdf(const glm::dvec3& wo, const glm::dvec3& m) const;
};

/// \brief Fresnel reflectances of the s and p polarisations.
struct FresnelSP {
  double s, p;
};
/// Fresnel reflectance of s and p light at a dielectric interface, cosθᵢ ≥ 0 on the incident
/// side and eta = ηₜ/ηᵢ; 1 under total internal reflection.
FresnelSP fresnelDielectricPolarised(double cosThetaI, double eta);
/// The same for unpolarised light: (Rs + Rp)/2.
double fresnelDielectric(double cosThetaI, double eta);
/// The same at a conductor of complex index n + ik (relative to the outside medium).
double fresnelConductor(double cosThetaI, double n, double k);
/// Hemispherical average 2∫F(θ)cosθ sinθ dθ of fresnelDielectric from the eta = ηₜ/ηᵢ side:
/// the fraction of Lambertian light an interface reflects (numerically, 512-point Simpson).
double fresnelDiffuseReflectance(double eta);

/// wo mirrored about m.
glm::dvec3 reflect(const glm::dvec3& wo, const glm::dvec3& m);
/// Refracts wo (on m's side) through an interface of m with eta = ηₜ/ηᵢ; false under total
/// internal reflection.
bool refract(const glm::dvec3& wo, const glm::dvec3& m, double eta, glm::dvec3& wt);

}  // namespace camsim
