// Surface scattering models: Lambert (ρ/π), energy-normalised Phong, emitters, and the
// physically based ones: GGX conductors with a spectral complex index, smooth and rough
// dielectrics (reflection and refraction, dispersion by Sellmeier's formula), and a dielectric
// coating over Lambert ("plastic"), and glTF 2.0's metallic-roughness model.
#pragma once

#include <glm/vec3.hpp>
#include <memory>

#include "core/spectrum.h"
#include "scene/microfacet.h"
#include "scene/scene_desc.h"
#include "scene/texture.h"

namespace camsim {

/// \brief A direction drawn from a BSDF, with weight f·|cosθᵢ|/pdf per band.
struct BsdfSample {
  glm::dvec3 wi{0.0};
  BandValues weight;
  double pdf = 0.0;
  bool delta = false;  ///< a mirror or clear-interface direction: light sampling cannot make it (no MIS)
  int band = -1;       ///< the band a dispersive refraction chose: the path carries only that band on
};

/// \brief A material's parameters at one surface point: its diffuse reflectance (base colour),
/// its GGX roughness and metalness (from maps where it has them).
struct Shading {
  BandValues kd;
  Ggx ggx;
  double metallic = 0.0;
  double roughT = 1.0;  ///< the roughness map's value (1 without one)
};

/// \brief Which side of a surface a query is on, and the path's band.
struct ShadingSide {
  bool front = true;  ///< wo is on the shape's outside (a dielectric's η is then ηinside/ηoutside)
  int band = -1;      ///< the band a dispersive refraction chose earlier, or −1 for all
};

/// \brief A material, chosen once at scene build. All directions are in the local shading frame
/// (normal = +z, on wo's side: wo.z > 0). Opaque materials reflect into wi.z > 0 (two-sided per
/// surface); a dielectric also transmits into wi.z < 0.
class Material {
 public:
  Material(const MaterialDesc& desc, const WavelengthGrid& grid);

  MaterialDesc::Type type() const { return type_; }
  bool reflects() const { return type_ != MaterialDesc::Type::Emissive && type_ != MaterialDesc::Type::Interface; }
  /// No surface, only a medium's boundary: rays cross it unchanged.
  bool isInterface() const { return type_ == MaterialDesc::Type::Interface; }
  bool emits() const { return type_ == MaterialDesc::Type::Emissive; }
  /// Light passes through to the other side (a dielectric).
  bool transmits() const { return type_ == MaterialDesc::Type::Dielectric; }
  /// Every direction it scatters into is a delta (a smooth mirror or a clear interface): light
  /// sampling finds nothing to evaluate.
  bool deltaOnly() const { return deltaOnly_; }
  /// The anisotropic roughness needs the surface's u direction for its frame.
  bool anisotropic() const { return ggx_.ax != ggx_.ay; }
  /// Emitted radiance per band (emissive only), from the front face.
  const BandValues& emission() const { return emission_; }
  /// True when its look depends on the sample's footprint (a filtered texture or a map).
  bool usesFootprint() const { return usesFootprint_; }
  /// Diffuse reflectance at a surface point (ρ for Lambert, kd for Phong, the base of plastic).
  BandValues albedo(const TexCoord& tc) const { return albedo_.eval(tc); }
  /// The parameters at a surface point: albedo, and roughness and metalness from their maps.
  Shading shading(const TexCoord& tc) const;
  /// The parameters with diffuse reflectance kd and no maps.
  Shading shading(const BandValues& kd) const { return {kd, ggx_, metallic_, 1.0}; }
  bool hasNormalMap() const { return normalMap_ != nullptr; }
  /// The normal map's normal at tc in the tangent frame of shading normal ns (unit, outward),
  /// x along ∂p/∂u and y along ∂p/∂v (their side of ns); ns itself where the frame is undefined.
  glm::dvec3 mappedNormal(const glm::dvec3& ns, const glm::dvec3& dpdu, const glm::dvec3& dpdv, const TexCoord& tc) const;

  /// BSDF value f(wo, wi) in sr⁻¹ at a point's parameters (0 for delta lobes).
  BandValues eval(const Shading& s, const glm::dvec3& wo, const glm::dvec3& wi, ShadingSide side = {}) const;
  /// Solid-angle density of sample() producing wi (its non-delta part).
  double pdf(const Shading& s, const glm::dvec3& wo, const glm::dvec3& wi, ShadingSide side = {}) const;
  /// Draws wi; false when the draw fell below the surface (a valid zero-contribution sample).
  bool sample(const Shading& s, const glm::dvec3& wo, glm::dvec2 u, double uLobe, BsdfSample& out,
              ShadingSide side = {}) const;
  /// The same with diffuse reflectance kd and the material's own roughness and metalness.
  BandValues eval(const BandValues& kd, const glm::dvec3& wo, const glm::dvec3& wi, ShadingSide side = {}) const {
    return eval(shading(kd), wo, wi, side);
  }
  double pdf(const BandValues& kd, const glm::dvec3& wo, const glm::dvec3& wi, ShadingSide side = {}) const {
    return pdf(shading(kd), wo, wi, side);
  }
  bool sample(const BandValues& kd, const glm::dvec3& wo, glm::dvec2 u, double uLobe, BsdfSample& out,
              ShadingSide side = {}) const {
    return sample(shading(kd), wo, u, uLobe, out, side);
  }

  const std::string& name() const { return name_; }

 private:
  double specularProbability(const BandValues& kd) const;
  double plasticSpecularProbability(const BandValues& kd, double cosO) const;
  double gltfSpecularProbability(const BandValues& baseColour, double metallic) const;
  /// The relative index ηother/ηwo-side of band b.
  double etaOf(int b, bool front) const { return front ? eta_[b] : 1.0 / eta_[b]; }
  BandValues evalDielectric(const Ggx& mf, const glm::dvec3& wo, const glm::dvec3& wi, ShadingSide side) const;
  double pdfDielectricBand(const Ggx& mf, const glm::dvec3& wo, const glm::dvec3& wi, double eta) const;
  double pdfDielectric(const Ggx& mf, const glm::dvec3& wo, const glm::dvec3& wi, ShadingSide side) const;
  bool sampleDielectric(const Ggx& mf, const glm::dvec3& wo, glm::dvec2 u, double uLobe, BsdfSample& out,
                        ShadingSide side) const;
  /// GGX at roughness map value t: α = (roughness·t)² on each axis, at least Ggx::kSmoothAlpha.
  Ggx ggxAt(double t) const;

  std::string name_;
  MaterialDesc::Type type_;
  Texture albedo_;
  BandValues ks_;
  double exponent_ = 0.0;
  BandValues emission_;
  float ksMean_ = 0.0f;
  Ggx ggx_;
  bool deltaOnly_ = false;
  BandValues n_, k_;          // conductor
  std::vector<double> eta_;   // dielectric per band; plastic's coating in eta_[0]
  bool dispersive_ = false;   // the dielectric's η differs between bands
  double coatingFdr_ = 0.0;   // plastic: the coating's diffuse reflectance from inside
  double metallic_ = 0.0;     // glTF's metallic-roughness
  glm::dvec2 roughness_{0.0};  // the roughness parameter per axis (before any map)
  // glTF: its 4 % specular layer's directional albedo at cosθ = i/32 (a row per roughness map
  // value j/16 with a map, else one row), and each row's cosine-weighted hemispherical mean.
  std::vector<std::vector<double>> specAlbedo_;
  std::vector<double> specAlbedoMean_;
  double specAlbedo(double cosTheta, double t) const;
  double specAlbedoMean(double t) const;
  // Null where absent; the metallic map is the roughness map's object when both name one image
  // (glTF's metallicRoughnessTexture), decoded and looked up once.
  std::shared_ptr<const MipMap> normalMap_, roughnessMap_, metallicMap_;
  bool usesFootprint_ = false;
  double normalScale_ = 1.0;
  int roughnessChannel_ = 1, metallicChannel_ = 2;
};

/// \brief Energy conservation of normalised Phong: kd + ks, each at its own worst wavelength
/// over [min, max] nm, bounds the directional albedo at every angle. The material reflects no
/// more than it receives (exitance ≤ irradiance) when this is ≤ 1.
double phongAlbedoBound(const MaterialDesc& m, double minNm, double maxNm);

}  // namespace camsim
