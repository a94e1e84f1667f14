#include "scene/material.h"

#include <algorithm>
#include <cmath>

#include "scene/geometry.h"

namespace camsim {

Material::Material(const MaterialDesc& desc, const WavelengthGrid& grid)
    : name_(desc.name), type_(desc.type), albedo_(desc.albedo, grid) {
  ks_ = desc.specular.bandAverages(grid);
  exponent_ = desc.exponent;
  ksMean_ = ks_.sum() / static_cast<float>(ks_.n);
  if (type_ == MaterialDesc::Type::Emissive) {
    emission_ = desc.emission.bandFractions(grid) * static_cast<float>(desc.radiance_W_per_sr_m2);
  } else {
    emission_ = BandValues(grid.bands());
  }
  if (type_ != MaterialDesc::Type::Phong) ks_ = BandValues(grid.bands());
}

namespace {
inline glm::dvec3 reflectLocal(const glm::dvec3& wo) { return {-wo.x, -wo.y, wo.z}; }
}  // namespace

double Material::specularProbability(const BandValues& kd) const {
  if (type_ != MaterialDesc::Type::Phong || ksMean_ <= 0.0f) return 0.0;
  const double kdMean = kd.sum() / kd.n;
  return ksMean_ / (kdMean + ksMean_);
}

BandValues Material::eval(const BandValues& kd, const glm::dvec3& wo, const glm::dvec3& wi) const {
  BandValues f(kd.n);
  if (!reflects() || wi.z <= 0.0 || wo.z <= 0.0) return f;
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

double Material::pdf(const BandValues& kd, const glm::dvec3& wo, const glm::dvec3& wi) const {
  if (!reflects() || wi.z <= 0.0 || wo.z <= 0.0) return 0.0;
  const double ps = specularProbability(kd);
  double p = (1.0 - ps) * wi.z * kInvPi;
  if (ps > 0.0) {
    const double cosA = glm::dot(reflectLocal(wo), wi);
    if (cosA > 0.0) p += ps * (exponent_ + 1.0) / (2.0 * kPi) * std::pow(cosA, exponent_);
  }
  return p;
}

bool Material::sample(const BandValues& kd, const glm::dvec3& wo, glm::dvec2 u, double uLobe,
                      BsdfSample& out) const {
  if (!reflects() || wo.z <= 0.0) return false;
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
  out.pdf = pdf(kd, wo, out.wi);
  if (!(out.pdf > 0.0)) return false;
  out.weight = eval(kd, wo, out.wi) * static_cast<float>(out.wi.z / out.pdf);
  return true;
}

double phongAlbedoBound(const MaterialDesc& m, double minNm, double maxNm) {
  return maxReflectance(m.albedo, minNm, maxNm) + m.specular.maxOver(minNm, maxNm);
}

}  // namespace camsim
