#include "scene/material.h"

#include <algorithm>
#include <cmath>
#include <glm/geometric.hpp>
#include <vector>

#include "scene/geometry.h"

namespace camsim {

double IorDesc::at(double nm) const {
  if (!sellmeier) return constant;
  const double l2 = (nm * 1e-3) * (nm * 1e-3);
  double n2 = 1.0;
  for (int i = 0; i < 3; ++i) n2 += B[i] * l2 / (l2 - C_um2[i]);
  return std::sqrt(n2);
}

namespace {
// The albedo texture, its image's errors naming its key.
Texture albedoTexture(const MaterialDesc& desc, const WavelengthGrid& grid) {
  try {
    return Texture(desc.albedo, grid);
  } catch (const std::runtime_error& e) {
    throw std::runtime_error(std::string(desc.type == MaterialDesc::Type::MetallicRoughness ? "base_color" : "albedo") +
                             ".image: " + e.what());
  }
}
std::shared_ptr<const MipMap> loadMap(const MapDesc& m, const char* key) {
  if (!m.present()) return nullptr;
  try {
    if (m.data) return std::make_shared<const MipMap>(MipMap::decode(m.data->bytes, false, std::string(key) + " " + m.data->name));
    return std::make_shared<const MipMap>(MipMap::load(m.path, false, key));
  } catch (const std::runtime_error& e) {
    throw std::runtime_error(std::string(key) + ".file: " + e.what());
  }
}
}  // namespace

Material::Material(const MaterialDesc& desc, const WavelengthGrid& grid)
    : name_(desc.name), type_(desc.type), albedo_(albedoTexture(desc, grid)) {
  normalMap_ = loadMap(desc.normalMap, "normal_map");
  roughnessMap_ = loadMap(desc.roughnessMap, "roughness_map");
  const bool sameImage = desc.metallicMap.present() && desc.metallicMap.data == desc.roughnessMap.data &&
                         desc.metallicMap.path == desc.roughnessMap.path;
  metallicMap_ = sameImage ? roughnessMap_ : loadMap(desc.metallicMap, "metallic_map");
  usesFootprint_ = albedo_.filtered() || normalMap_ || roughnessMap_ || metallicMap_;
  normalScale_ = desc.normalMap.scale;
  roughnessChannel_ = desc.roughnessMap.channel;
  metallicChannel_ = desc.metallicMap.channel;
  roughness_ = desc.roughness;
  const bool roughMapped = roughnessMap_ != nullptr;
  ks_ = desc.specular.bandAverages(grid);
  exponent_ = desc.exponent;
  ksMean_ = ks_.sum() / static_cast<float>(ks_.n);
  if (type_ == MaterialDesc::Type::Emissive) {
    emission_ = desc.emission.bandFractions(grid) * static_cast<float>(desc.radiance_W_per_sr_m2);
  } else {
    emission_ = BandValues(grid.bands());
  }
  if (type_ != MaterialDesc::Type::Phong) ks_ = BandValues(grid.bands());
  // α = roughness²; below Ggx::kSmoothAlpha on both axes the surface is smooth (a delta lobe),
  // and an axis below it on a rough surface is held at it.
  const double ax = desc.roughness.x * desc.roughness.x, ay = desc.roughness.y * desc.roughness.y;
  ggx_ = {std::max(ax, Ggx::kSmoothAlpha), std::max(ay, Ggx::kSmoothAlpha)};
  // A roughness map's values vary per point: never a delta lobe, the sharpest GGX at least.
  const bool smooth = ax < Ggx::kSmoothAlpha && ay < Ggx::kSmoothAlpha && !roughMapped;
  if (smooth) ggx_ = {0.0, 0.0};
  switch (type_) {
    case MaterialDesc::Type::Conductor:
      n_ = desc.n.bandAverages(grid);
      k_ = desc.k.bandAverages(grid);
      deltaOnly_ = smooth;
      break;
    case MaterialDesc::Type::Dielectric:
      for (int b = 0; b < grid.bands(); ++b) eta_.push_back(desc.ior.at(grid.centre_nm(b)));
      for (double e : eta_) dispersive_ = dispersive_ || e != eta_.front();
      deltaOnly_ = smooth;
      break;
    case MaterialDesc::Type::MetallicRoughness: {
      metallic_ = desc.metallic;
      if (smooth) ggx_ = {Ggx::kSmoothAlpha, Ggx::kSmoothAlpha};  // glTF has no delta lobe: the sharpest GGX
      // The specular layer's directional albedo E(μ) = ∫F·spec·cosθi dωi, by its own visible-normal
      // sampler on a 32 × 32 stratified grid (exact for any roughness, a delta-like one included);
      // with a roughness map, a row for each of 17 map values.
      constexpr int kMu = 32, kGrid = 32, kRows = 16;
      const int rows = roughMapped ? kRows + 1 : 1;
      for (int r = 0; r < rows; ++r) {
        const Ggx g = roughMapped ? ggxAt(static_cast<double>(r) / kRows) : ggx_;
        std::vector<double> row(kMu + 1, 0.0);
        for (int j = 0; j <= kMu; ++j) {
          const double mu = std::max(static_cast<double>(j) / kMu, 1e-3);
          const glm::dvec3 wo(std::sqrt(1.0 - mu * mu), 0.0, mu);
          double sum = 0.0;
          for (int a = 0; a < kGrid; ++a)
            for (int b = 0; b < kGrid; ++b) {
              const glm::dvec3 m = g.sampleVisible(wo, {(a + 0.5) / kGrid, (b + 0.5) / kGrid});
              const glm::dvec3 wi = reflect(wo, m);
              if (wi.z <= 0.0) continue;
              const double F = 0.04 + 0.96 * std::pow(1.0 - std::max(0.0, glm::dot(wo, m)), 5.0);
              sum += F * g.G2(wo, wi) / g.G1(wo);
            }
          row[j] = sum / (kGrid * kGrid);
        }
        double mean = 0.0;
        for (int j = 0; j < kMu; ++j)  // 2∫E(μ)μ dμ, trapezoid
          mean += (row[j] * j + row[j + 1] * (j + 1)) / (kMu * kMu);
        specAlbedo_.push_back(std::move(row));
        specAlbedoMean_.push_back(mean);
      }
      break;
    }
    case MaterialDesc::Type::Plastic:
      eta_ = {desc.ior.at(grid.centre_nm(0))};
      // Lambertian light inside the coating that the interface sends back down (from the η side).
      coatingFdr_ = fresnelDiffuseReflectance(1.0 / eta_[0]);
      break;
    default:
      break;
  }
}

namespace {
inline glm::dvec3 reflectLocal(const glm::dvec3& wo) { return {-wo.x, -wo.y, wo.z}; }
// The bands a query computes: all, or the path's one.
inline int firstBand(ShadingSide s) { return s.band >= 0 ? s.band : 0; }
inline int endBand(ShadingSide s, int n) { return s.band >= 0 ? s.band + 1 : n; }
// The half vector of a refraction from wo (relative index 1) into wi (relative index eta):
// −(wo + η·wi), on the +z side; false when wo and wi do not straddle it as a refraction must.
inline bool refractionHalf(const glm::dvec3& wo, const glm::dvec3& wi, double eta, glm::dvec3& h) {
  h = -(wo + eta * wi);
  const double len = glm::length(h);
  if (!(len > 0.0)) return false;
  h /= len;
  if (h.z < 0.0) h = -h;
  return glm::dot(wo, h) > 0.0 && glm::dot(wi, h) < 0.0;
}
}  // namespace

double Material::specularProbability(const BandValues& kd) const {
  if (type_ != MaterialDesc::Type::Phong || ksMean_ <= 0.0f) return 0.0;
  const double kdMean = kd.sum() / kd.n;
  return ksMean_ / (kdMean + ksMean_);
}

double Material::plasticSpecularProbability(const BandValues& kd, double cosO) const {
  const double fo = fresnelDielectric(cosO, eta_[0]);
  const double kdMean = kd.sum() / kd.n;
  return std::clamp(fo / (fo + (1.0 - fo) * kdMean), 0.05, 0.95);
}

Ggx Material::ggxAt(double t) const {
  const double ax = roughness_.x * t * roughness_.x * t, ay = roughness_.y * t * roughness_.y * t;
  return {std::max(ax, Ggx::kSmoothAlpha), std::max(ay, Ggx::kSmoothAlpha)};
}

namespace {
// Linear interpolation of a table of values at x ∈ [0, 1] on n + 1 equal steps: the index and weight.
inline void tableAt(double x, size_t size, size_t& i, double& w) {
  const double p = std::clamp(x, 0.0, 1.0) * (static_cast<double>(size) - 1.0);
  i = std::min(static_cast<size_t>(p), size - 2);
  w = p - static_cast<double>(i);
}
}  // namespace

double Material::specAlbedo(double mu, double t) const {
  auto row = [&](const std::vector<double>& r) {
    size_t i;
    double w;
    tableAt(mu, r.size(), i, w);
    return r[i] + (r[i + 1] - r[i]) * w;
  };
  if (specAlbedo_.size() == 1) return row(specAlbedo_[0]);
  size_t j;
  double w;
  tableAt(t, specAlbedo_.size(), j, w);
  return row(specAlbedo_[j]) * (1.0 - w) + row(specAlbedo_[j + 1]) * w;
}

double Material::specAlbedoMean(double t) const {
  if (specAlbedoMean_.size() == 1) return specAlbedoMean_[0];
  size_t j;
  double w;
  tableAt(t, specAlbedoMean_.size(), j, w);
  return specAlbedoMean_[j] * (1.0 - w) + specAlbedoMean_[j + 1] * w;
}

Shading Material::shading(const TexCoord& tc) const {
  Shading s{albedo_.eval(tc), ggx_, metallic_, 1.0};
  glm::vec3 rough(0.0f);
  if (roughnessMap_) {
    rough = roughnessMap_->lookup(tc.uv01, tc.fp01);
    s.roughT = std::clamp(static_cast<double>(rough[roughnessChannel_]), 0.0, 1.0);
    s.ggx = ggxAt(s.roughT);
  }
  if (metallicMap_) {
    const glm::vec3 c = metallicMap_ == roughnessMap_ ? rough : metallicMap_->lookup(tc.uv01, tc.fp01);
    s.metallic = metallic_ * std::clamp(static_cast<double>(c[metallicChannel_]), 0.0, 1.0);
  }
  return s;
}

glm::dvec3 Material::mappedNormal(const glm::dvec3& ns, const glm::dvec3& dpdu, const glm::dvec3& dpdv,
                                  const TexCoord& tc) const {
  glm::dvec3 t = dpdu - ns * glm::dot(ns, dpdu);
  const double lt = glm::length(t);
  if (!(lt > 1e-12 * glm::length(dpdu))) return ns;
  t /= lt;
  glm::dvec3 b = glm::cross(ns, t);
  if (glm::dot(b, dpdv) < 0.0) b = -b;  // a mirrored uv layout
  const glm::vec3 c = normalMap_->lookup(tc.uv01, tc.fp01);
  const glm::dvec3 m((2.0 * c.x - 1.0) * normalScale_, (2.0 * c.y - 1.0) * normalScale_, 2.0 * c.z - 1.0);
  const glm::dvec3 n = t * m.x + b * m.y + ns * m.z;
  const double ln = glm::length(n);
  return ln > 0.0 ? n / ln : ns;
}

double Material::gltfSpecularProbability(const BandValues& c, double metallic) const {
  // The specular lobe's share of the reflection at normal incidence: the metal's base colour, the
  // dielectric's 4 %, against the diffuse (1 − F)·colour.
  const double mean = c.sum() / c.n;
  const double spec = metallic * mean + (1.0 - metallic) * 0.04;
  const double diffuse = (1.0 - metallic) * 0.96 * mean;
  return std::clamp(spec / (spec + diffuse + 1e-12), 0.1, 1.0);
}

BandValues Material::evalDielectric(const Ggx& mf, const glm::dvec3& wo, const glm::dvec3& wi, ShadingSide side) const {
  const int nb = static_cast<int>(eta_.size());
  BandValues f(nb);
  if (deltaOnly_ || wo.z <= 0.0 || wi.z == 0.0) return f;
  auto one = [&](double eta) {
    if (wi.z > 0.0) {
      const glm::dvec3 h = glm::normalize(wo + wi);
      return fresnelDielectric(glm::dot(wo, h), eta) * mf.D(h) * mf.G2(wo, wi) / (4.0 * wo.z * wi.z);
    }
    // Walter et al. 2007, eq. 21, with the wo side's index 1 and wi's η (the radiance arriving
    // on wo's side is scaled by 1/η² by the denominator's η²·(wi·h)² at normal incidence).
    glm::dvec3 h;
    if (!refractionHalf(wo, wi, eta, h)) return 0.0;
    const double ci = glm::dot(wi, h), co = glm::dot(wo, h), denom = eta * ci + co;
    return std::abs(ci) * co / (std::abs(wi.z) * wo.z) * (1.0 - fresnelDielectric(co, eta)) * mf.D(h) *
           mf.G2(wo, wi) / (denom * denom);
  };
  if (!dispersive_ && side.band < 0) {
    const float v = static_cast<float>(one(etaOf(0, side.front)));
    for (int b = 0; b < nb; ++b) f[b] = v;
    return f;
  }
  for (int b = firstBand(side); b < endBand(side, nb); ++b) f[b] = static_cast<float>(one(etaOf(b, side.front)));
  return f;
}

double Material::pdfDielectricBand(const Ggx& mf, const glm::dvec3& wo, const glm::dvec3& wi, double eta) const {
  if (wi.z > 0.0) {
    const glm::dvec3 h = glm::normalize(wo + wi);
    const double co = glm::dot(wo, h);
    return fresnelDielectric(co, eta) * mf.visiblePdf(wo, h) / (4.0 * co);
  }
  glm::dvec3 h;
  if (wi.z == 0.0 || !refractionHalf(wo, wi, eta, h)) return 0.0;
  const double ci = glm::dot(wi, h), co = glm::dot(wo, h), denom = eta * ci + co;
  return (1.0 - fresnelDielectric(co, eta)) * mf.visiblePdf(wo, h) * eta * eta * std::abs(ci) / (denom * denom);
}

double Material::pdfDielectric(const Ggx& mf, const glm::dvec3& wo, const glm::dvec3& wi, ShadingSide side) const {
  if (deltaOnly_ || wo.z <= 0.0) return 0.0;
  if (side.band >= 0) return pdfDielectricBand(mf, wo, wi, etaOf(side.band, side.front));
  if (!dispersive_) return pdfDielectricBand(mf, wo, wi, etaOf(0, side.front));
  // sample() draws the band uniformly first: its density is the bands' mean.
  double p = 0.0;
  for (size_t b = 0; b < eta_.size(); ++b) p += pdfDielectricBand(mf, wo, wi, etaOf(static_cast<int>(b), side.front));
  return p / static_cast<double>(eta_.size());
}

bool Material::sampleDielectric(const Ggx& mf, const glm::dvec3& wo, glm::dvec2 u, double uLobe, BsdfSample& out, ShadingSide side) const {
  const int nb = static_cast<int>(eta_.size());
  out.band = side.band;
  if (deltaOnly_) {
    out.delta = true;
    out.pdf = 1.0;
    out.weight = BandValues(nb);
    const glm::dvec3 up(0.0, 0.0, 1.0);
    if (!dispersive_ || side.band >= 0) {
      const double eta = etaOf(firstBand(side), side.front), F = fresnelDielectric(wo.z, eta);
      if (uLobe < F) {
        out.wi = reflectLocal(wo);
        for (int b = 0; b < nb; ++b) out.weight[b] = 1.0f;
      } else {
        if (!refract(wo, up, eta, out.wi)) return false;
        for (int b = 0; b < nb; ++b) out.weight[b] = static_cast<float>(1.0 / (eta * eta));  // radiance ∝ η²
      }
      return true;
    }
    // Dispersion: reflect with the bands' mean F (each band weighted by its own F), or refract
    // one band, chosen in proportion to its 1 − F: its weight is then nb/η², the others' 0.
    std::vector<double> F(nb);
    double mean = 0.0;
    for (int b = 0; b < nb; ++b) mean += F[b] = fresnelDielectric(wo.z, etaOf(b, side.front));
    mean /= nb;
    if (uLobe < mean) {
      out.wi = reflectLocal(wo);
      for (int b = 0; b < nb; ++b) out.weight[b] = static_cast<float>(F[b] / mean);
      return true;
    }
    double pick = (uLobe - mean) / (1.0 - mean) * nb * (1.0 - mean);
    int b = 0;
    for (; b + 1 < nb; ++b) {
      pick -= 1.0 - F[b];
      if (pick < 0.0) break;
    }
    const double eta = etaOf(b, side.front);
    if (!refract(wo, up, eta, out.wi)) return false;
    out.weight[b] = static_cast<float>(nb / (eta * eta));
    out.band = b;
    return true;
  }
  // Rough: a band for the geometry (drawn uniformly when dispersive), a visible normal, then
  // reflection with probability F or refraction; weighted by the mixture's density.
  int b = 0;
  double uL = uLobe;
  if (side.band >= 0) {
    b = side.band;
  } else if (dispersive_) {
    b = std::min(nb - 1, static_cast<int>(uLobe * nb));
    uL = uLobe * nb - b;
  }
  const double eta = etaOf(b, side.front);
  const glm::dvec3 m = mf.sampleVisible(wo, u);
  const double co = glm::dot(wo, m);
  if (co <= 0.0) return false;
  if (uL < fresnelDielectric(co, eta)) {
    out.wi = reflect(wo, m);
    if (out.wi.z <= 0.0) return false;
  } else {
    if (!refract(wo, m, eta, out.wi) || out.wi.z >= 0.0) return false;
  }
  out.pdf = pdfDielectric(mf, wo, out.wi, side);
  if (!(out.pdf > 0.0)) return false;
  out.weight = evalDielectric(mf, wo, out.wi, side) * static_cast<float>(std::abs(out.wi.z) / out.pdf);
  return true;
}

BandValues Material::eval(const Shading& s, const glm::dvec3& wo, const glm::dvec3& wi, ShadingSide side) const {
  const BandValues& kd = s.kd;
  const Ggx& mf = s.ggx;
  BandValues f(kd.n);
  if (type_ == MaterialDesc::Type::Dielectric) return evalDielectric(mf, wo, wi, side);
  if (!reflects() || wi.z <= 0.0 || wo.z <= 0.0) return f;
  if (type_ == MaterialDesc::Type::Conductor) {
    if (deltaOnly_) return f;
    const glm::dvec3 h = glm::normalize(wo + wi);
    const double c = glm::dot(wo, h), base = mf.D(h) * mf.G2(wo, wi) / (4.0 * wo.z * wi.z);
    for (int b = firstBand(side); b < endBand(side, f.n); ++b)
      f[b] = static_cast<float>(fresnelConductor(c, n_[b], k_[b]) * base);
    return f;
  }
  if (type_ == MaterialDesc::Type::MetallicRoughness) {
    // glTF 2.0, Appendix B: mix(fresnel_mix(1.5, diffuse(c), specular), conductor_fresnel(c,
    // specular), metallic), Schlick's Fresnel of the half vector, specular = D·G2/(4·cosθo·cosθi).
    // Its fresnel_mix weights the diffuse by 1 − F(half vector), which returns up to 11 % more
    // than a white base receives at grazing angles; here the diffuse is albedo-scaled instead,
    // (1 − E(μo))(1 − E(μi))/(1 − Ē) with E the specular layer's directional albedo, so that
    // exitance never exceeds irradiance (and a white base returns exactly all it receives).
    const glm::dvec3 h = glm::normalize(wo + wi);
    const double x = std::pow(1.0 - std::abs(glm::dot(wo, h)), 5.0);
    const double spec = mf.D(h) * mf.G2(wo, wi) / (4.0 * wo.z * wi.z);
    const double fd = 0.04 + 0.96 * x;
    const double diffuse =
        (1.0 - specAlbedo(wo.z, s.roughT)) * (1.0 - specAlbedo(wi.z, s.roughT)) / (1.0 - specAlbedoMean(s.roughT)) * kInvPi;
    for (int b = 0; b < f.n; ++b) {
      const double fm = kd[b] + (1.0 - kd[b]) * x;
      f[b] = static_cast<float>((1.0 - s.metallic) * (diffuse * kd[b] + fd * spec) + s.metallic * fm * spec);
    }
    return f;
  }
  if (type_ == MaterialDesc::Type::Plastic) {
    // Light crosses the coating twice (1 − F each way), its radiance inside scaled by 1/η², and
    // bounces between the base and the coating's underside: ρ/(1 − ρ·Fdr) (Fdr from inside).
    const double eta = eta_[0];
    const double t = (1.0 - fresnelDielectric(wi.z, eta)) * (1.0 - fresnelDielectric(wo.z, eta)) / (kPi * eta * eta);
    for (int b = 0; b < f.n; ++b) f[b] = static_cast<float>(t * kd[b] / (1.0 - kd[b] * coatingFdr_));
    if (!mf.smooth()) {
      const glm::dvec3 h = glm::normalize(wo + wi);
      const float spec = static_cast<float>(fresnelDielectric(glm::dot(wo, h), eta) * mf.D(h) * mf.G2(wo, wi) /
                                            (4.0 * wo.z * wi.z));
      for (int b = 0; b < f.n; ++b) f[b] += spec;
    }
    return f;
  }
  const float diffuse = static_cast<float>(kInvPi);
  for (int i = 0; i < f.n; ++i) f[i] = kd[i] * diffuse;
  if (type_ == MaterialDesc::Type::Phong) {
    // Normalised Phong: ks·(n+2)/(2π)·cosⁿα. At normal incidence its cosine-weighted integral is
    // exactly ks; elsewhere the horizon clips the lobe, so directional albedo ≤ kd + ks ≤ 1.
    const double cosA = glm::dot(reflectLocal(wo), wi);
    if (cosA > 0.0) {
      const double lobe = (exponent_ + 2.0) / (2.0 * kPi) * std::pow(cosA, exponent_);
      for (int i = 0; i < f.n; ++i) f[i] += ks_[i] * static_cast<float>(lobe);
    }
  }
  return f;
}

double Material::pdf(const Shading& s, const glm::dvec3& wo, const glm::dvec3& wi, ShadingSide side) const {
  const BandValues& kd = s.kd;
  const Ggx& mf = s.ggx;
  if (type_ == MaterialDesc::Type::Dielectric) return pdfDielectric(mf, wo, wi, side);
  if (!reflects() || wi.z <= 0.0 || wo.z <= 0.0) return 0.0;
  if (type_ == MaterialDesc::Type::Conductor) {
    if (deltaOnly_) return 0.0;
    const glm::dvec3 h = glm::normalize(wo + wi);
    return mf.visiblePdf(wo, h) / (4.0 * glm::dot(wo, h));
  }
  if (type_ == MaterialDesc::Type::Plastic || type_ == MaterialDesc::Type::MetallicRoughness) {
    const double ps = type_ == MaterialDesc::Type::Plastic ? plasticSpecularProbability(kd, wo.z) : gltfSpecularProbability(kd, s.metallic);
    double p = (1.0 - ps) * wi.z * kInvPi;
    if (!mf.smooth()) {
      const glm::dvec3 h = glm::normalize(wo + wi);
      p += ps * mf.visiblePdf(wo, h) / (4.0 * glm::dot(wo, h));
    }
    return p;
  }
  const double ps = specularProbability(kd);
  double p = (1.0 - ps) * wi.z * kInvPi;
  if (ps > 0.0) {
    const double cosA = glm::dot(reflectLocal(wo), wi);
    if (cosA > 0.0) p += ps * (exponent_ + 1.0) / (2.0 * kPi) * std::pow(cosA, exponent_);
  }
  return p;
}

bool Material::sample(const Shading& s, const glm::dvec3& wo, glm::dvec2 u, double uLobe, BsdfSample& out,
                      ShadingSide side) const {
  const BandValues& kd = s.kd;
  const Ggx& mf = s.ggx;
  if (!reflects() || wo.z <= 0.0) return false;
  out.delta = false;
  out.band = side.band;
  switch (type_) {
    case MaterialDesc::Type::Dielectric:
      return sampleDielectric(mf, wo, u, uLobe, out, side);
    case MaterialDesc::Type::Conductor: {
      BandValues F(kd.n);
      double cosH;
      if (deltaOnly_) {
        out.wi = reflectLocal(wo);
        out.delta = true;
        out.pdf = 1.0;
        cosH = wo.z;
      } else {
        const glm::dvec3 m = mf.sampleVisible(wo, u);
        cosH = glm::dot(wo, m);
        out.wi = reflect(wo, m);
        if (out.wi.z <= 0.0 || cosH <= 0.0) return false;
        out.pdf = mf.visiblePdf(wo, m) / (4.0 * cosH);
        if (!(out.pdf > 0.0)) return false;
      }
      // f·cosθᵢ/pdf = F·G2/G1(wo) for visible-normal sampling; F for a mirror.
      const double g = deltaOnly_ ? 1.0 : mf.G2(wo, out.wi) / mf.G1(wo);
      for (int b = firstBand(side); b < endBand(side, kd.n); ++b)
        F[b] = static_cast<float>(fresnelConductor(cosH, n_[b], k_[b]) * g);
      out.weight = F;
      return true;
    }
    case MaterialDesc::Type::Plastic:
    case MaterialDesc::Type::MetallicRoughness: {
      const double ps = type_ == MaterialDesc::Type::Plastic ? plasticSpecularProbability(kd, wo.z) : gltfSpecularProbability(kd, s.metallic);
      if (uLobe < ps) {
        if (mf.smooth()) {
          out.wi = reflectLocal(wo);
          out.delta = true;
          out.pdf = ps;
          out.weight = BandValues(kd.n, static_cast<float>(fresnelDielectric(wo.z, eta_[0]) / ps));
          return true;
        }
        out.wi = reflect(wo, mf.sampleVisible(wo, u));
      } else {
        out.wi = sampleCosineHemisphere(u);
      }
      if (out.wi.z <= 0.0) return false;
      out.pdf = pdf(s, wo, out.wi, side);
      if (!(out.pdf > 0.0)) return false;
      out.weight = eval(s, wo, out.wi, side) * static_cast<float>(out.wi.z / out.pdf);
      return true;
    }
    default:
      break;
  }
  const double ps = specularProbability(kd);
  if (uLobe < ps) {
    // cosⁿ lobe about the mirror direction: cosα = u^(1/(n+1)).
    const double cosA = std::pow(u.x, 1.0 / (exponent_ + 1.0));
    const double sinA = std::sqrt(std::max(0.0, 1.0 - cosA * cosA));
    const double phi = 2.0 * kPi * u.y;
    const Frame lobe(reflectLocal(wo));
    out.wi = lobe.toWorld({sinA * std::cos(phi), sinA * std::sin(phi), cosA});
  } else {
    out.wi = sampleCosineHemisphere(u);
  }
  if (out.wi.z <= 0.0) return false;
  out.pdf = pdf(s, wo, out.wi);
  if (!(out.pdf > 0.0)) return false;
  out.weight = eval(s, wo, out.wi) * static_cast<float>(out.wi.z / out.pdf);
  return true;
}

double phongAlbedoBound(const MaterialDesc& m, double minNm, double maxNm) {
  return maxReflectance(m.albedo, minNm, maxNm) + m.specular.maxOver(minNm, maxNm);
}

}  // namespace camsim
