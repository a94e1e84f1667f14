// Surface reflection models: Lambert (ρ/π), energy-normalised Phong, and emitters.
#pragma once

#include <glm/vec3.hpp>

#include "scene/scene_desc.h"
#include "core/spectrum.h"
#include "scene/texture.h"

namespace camsim {

/// \brief A direction drawn from a BRDF, with weight f·cosθᵢ/pdf.
struct BsdfSample {
  glm::dvec3 wi{0.0};
  BandValues weight;
  double pdf = 0.0;
};

/// \brief A material, chosen once at scene build. All directions are in the local shading frame
/// (normal = +z) with wo on the +z side; reflection is one-sided per call, two-sided per surface.
class Material {
 public:
  Material(const MaterialDesc& desc, const WavelengthGrid& grid);

  MaterialDesc::Type type() const { return type_; }
  bool reflects() const { return type_ != MaterialDesc::Type::Emissive; }
  bool emits() const { return type_ == MaterialDesc::Type::Emissive; }
  /// Emitted radiance per band (emissive only), from the front face.
  const BandValues& emission() const { return emission_; }
  /// Diffuse reflectance at a surface point (ρ for Lambert, kd for Phong).
  BandValues albedo(const TexCoord& tc) const { return albedo_.eval(tc); }

  /// BRDF value f(wo, wi) in sr⁻¹ for diffuse reflectance kd.
  BandValues eval(const BandValues& kd, const glm::dvec3& wo, const glm::dvec3& wi) const;
  /// Solid-angle density of sample() producing wi.
  double pdf(const BandValues& kd, const glm::dvec3& wo, const glm::dvec3& wi) const;
  /// Draws wi; false when the draw fell below the surface (a valid zero-contribution sample).
  bool sample(const BandValues& kd, const glm::dvec3& wo, glm::dvec2 u, double uLobe,
              BsdfSample& out) const;

  const std::string& name() const { return name_; }

 private:
  double specularProbability(const BandValues& kd) const;

  std::string name_;
  MaterialDesc::Type type_;
  Texture albedo_;
  BandValues ks_;
  double exponent_ = 0.0;
  BandValues emission_;
  float ksMean_ = 0.0f;
};

/// \brief Energy conservation of normalised Phong: kd + ks, each at its own worst wavelength
/// over [min, max] nm, bounds the directional albedo at every angle. The material reflects no
/// more than it receives (exitance ≤ irradiance) when this is ≤ 1.
double phongAlbedoBound(const MaterialDesc& m, double minNm, double maxNm);

}  // namespace camsim
