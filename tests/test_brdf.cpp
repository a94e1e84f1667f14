// BRDFs conserve energy: directional albedo ≤ 1 at every incidence, with the values the
// normalisations promise (Lambert ρ/π; normalised Phong ks·(n+2)/(2π)·cosⁿα).
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <tuple>

#include "scene/geometry.h"
#include "scene/material.h"
#include "core/colour_chart.h"
#include "core/sampler.h"
#include "scene/texture.h"

namespace camsim {
namespace {

const WavelengthGrid kGrey(380.0, 730.0, 1);

MaterialDesc lambert(double rho) {
  MaterialDesc d;
  d.type = MaterialDesc::Type::Lambert;
  d.albedo.value = Spectrum::constant(rho);
  return d;
}
MaterialDesc phong(double kd, double ks, double n) {
  MaterialDesc d;
  d.type = MaterialDesc::Type::Phong;
  d.albedo.value = Spectrum::constant(kd);
  d.specular = Spectrum::constant(ks);
  d.exponent = n;
  return d;
}

glm::dvec3 incidence(double thetaDeg) {
  const double t = thetaDeg * kPi / 180.0;
  return {std::sin(t), 0.0, std::cos(t)};
}

// ∫ f(wo, wi) cosθi dωi by midpoint quadrature in a frame around `axis` (the lobe's peak), so
// that sharp lobes are resolved: θ' ∈ [0, π] split finely near the axis.
double directionalAlbedo(const Material& m, const glm::dvec3& wo, const glm::dvec3& axis) {
  const BandValues kd = m.albedo({});
  const Frame f(axis);
  const int nt = 4000, np = 256;
  double sum = 0.0;
  for (int i = 0; i < nt; ++i) {
    // Quadratic spacing in θ' puts samples where cosⁿ lobes live.
    const double u0 = static_cast<double>(i) / nt, u1 = static_cast<double>(i + 1) / nt;
    const double t0 = kPi * u0 * u0, t1 = kPi * u1 * u1;
    const double dcos = std::cos(t0) - std::cos(t1);
    const double ct = 0.5 * (std::cos(t0) + std::cos(t1));
    const double st = std::sqrt(std::max(0.0, 1.0 - ct * ct));
    for (int j = 0; j < np; ++j) {
      const double phi = 2.0 * kPi * (j + 0.5) / np;
      const glm::dvec3 wi = f.toWorld({st * std::cos(phi), st * std::sin(phi), ct});
      if (wi.z <= 0.0) continue;
      sum += m.eval(kd, wo, wi)[0] * wi.z * dcos * (2.0 * kPi / np);
    }
  }
  return sum;
}

}  // namespace

TEST(Brdf, LambertDirectionalAlbedoEqualsRhoAtEveryAngle) {
  const Material m(lambert(0.7), kGrey);
  for (double th : {0.0, 15.0, 30.0, 45.0, 60.0, 75.0, 85.0, 89.9}) {
    EXPECT_NEAR(directionalAlbedo(m, incidence(th), {0, 0, 1}), 0.7, 1e-4) << "theta " << th;
  }
}

TEST(Brdf, NormalisedPhongSpecularAlbedoIsKsAtNormalIncidenceAndNeverMore) {
  for (double n : {1.0, 10.0, 100.0, 1000.0, 100000.0}) {
    const Material m(phong(0.0, 1.0, n), kGrey);
    double previous = 2.0;
    for (double th : {0.0, 20.0, 40.0, 60.0, 80.0, 89.0}) {
      const glm::dvec3 wo = incidence(th);
      const double a = directionalAlbedo(m, wo, {-wo.x, -wo.y, wo.z});
      if (th == 0.0) {
        EXPECT_NEAR(a, 1.0, 2e-3) << "n " << n;  // (n+2)/(2π)·∫cosⁿ⁺¹ = 1
      }
      EXPECT_LE(a, 1.0 + 2e-3) << "n " << n << " theta " << th;
      EXPECT_LE(a, previous + 2e-3) << "the horizon only clips more of the lobe";
      previous = a;
    }
  }
}

TEST(Brdf, PhongDiffusePlusSpecularNeverExceedsOne) {
  // The two-lobe material itself (kd = 0.6, ks = 0.4, n = 50), integrated in a frame around its
  // mirror direction (which resolves the lobe; the smooth diffuse part integrates as well):
  // kd + ks = 1 at normal incidence, never more, and never less than the diffuse lobe's kd
  // (Lambert's albedo, the same at every angle).
  const Material m(phong(0.6, 0.4, 50.0), kGrey);
  for (double th : {0.0, 30.0, 60.0, 85.0}) {
    const glm::dvec3 wo = incidence(th);
    const double a = directionalAlbedo(m, wo, {-wo.x, -wo.y, wo.z});
    if (th == 0.0) {
      EXPECT_NEAR(a, 1.0, 2e-3);
    }
    EXPECT_LE(a, 1.0 + 2e-3) << "theta " << th;
    EXPECT_GE(a, 0.6 - 2e-3) << "theta " << th;
  }
}

TEST(Brdf, SampledWeightsEstimateTheSameAlbedo) {
  // The mean of f·cos/pdf over sample() is the directional albedo (unbiased importance sampling).
  const Material m(phong(0.5, 0.4, 30.0), kGrey);
  const BandValues kd = m.albedo({});
  for (double th : {10.0, 50.0, 80.0}) {
    const glm::dvec3 wo = incidence(th);
    const double reference = directionalAlbedo(Material(lambert(0.5), kGrey), wo, {0, 0, 1}) +
                             directionalAlbedo(Material(phong(0.0, 0.4, 30.0), kGrey), wo, {-wo.x, -wo.y, wo.z});
    const int n = 200000;
    double sum = 0.0, sum2 = 0.0;
    for (int i = 0; i < n; ++i) {
      Sampler s(7, static_cast<uint64_t>(i), 0);
      BsdfSample bs;
      double w = 0.0;
      const glm::dvec2 u = s.next2D();
      if (m.sample(kd, wo, u, s.next1D(), bs)) {
        w = bs.weight[0];
        EXPECT_NEAR(w, m.eval(kd, wo, bs.wi)[0] * bs.wi.z / m.pdf(kd, wo, bs.wi), 1e-4 * (1.0 + w));
      }
      sum += w;
      sum2 += w * w;
    }
    const double mean = sum / n, se = std::sqrt((sum2 / n - mean * mean) / n);
    EXPECT_NEAR(mean, reference, 4.0 * se + 1e-3) << "theta " << th;
  }
}

}  // namespace camsim

namespace camsim {

TEST(EnergyCheck, PhongAlbedoBoundHoldsAndIsWhatTheConfigRefuses) {
  // The bound kd + ks (scene/material.h) is never below the numerically integrated directional
  // albedo (diffuse + specular lobe) of a normalised Phong material, at any incidence.
  for (const auto& [kd, ks, n] : {std::tuple{0.6, 0.4, 50.0}, std::tuple{0.2, 0.7, 5.0}, std::tuple{0.9, 0.05, 500.0}}) {
    const double bound = phongAlbedoBound(phong(kd, ks, n), 380.0, 730.0);
    EXPECT_NEAR(bound, kd + ks, 1e-12);
    for (double th : {0.0, 40.0, 80.0}) {
      const glm::dvec3 wo = incidence(th);
      const double albedo = directionalAlbedo(Material(lambert(kd), kGrey), wo, {0, 0, 1}) +
                            directionalAlbedo(Material(phong(0.0, ks, n), kGrey), wo, {-wo.x, -wo.y, wo.z});
      EXPECT_LE(albedo, bound + 2e-3) << kd << " " << ks << " " << n << " theta " << th;
    }
  }
  // A tabulated specular peaking at 0.5 on top of a 0.6 albedo reaches 1.1: refused.
  MaterialDesc m = phong(0.6, 0.0, 20.0);
  m.specular = Spectrum(Spectrum::Tabulated{{400.0, 550.0, 700.0}, {0.1, 0.5, 0.1}});
  EXPECT_NEAR(phongAlbedoBound(m, 380.0, 730.0), 1.1, 1e-12);
}

TEST(EnergyCheck, ColourChartBoundIsItsBrightestPatch) {
  // maxReflectance of the colour chart texture bounds every reflectance of Ohta's data over the
  // render's range, and is tight: the white patch's peak.
  double brightest = 0.0;
  for (const auto& p : chart::kColorCheckerOhta)
    for (double r : p.reflectance) brightest = std::max(brightest, r);
  TextureDesc t;
  t.kind = TextureDesc::Kind::ColourChart;
  t.a = Spectrum::constant(0.03);
  EXPECT_GE(maxReflectance(t, 380.0, 730.0), brightest);
  EXPECT_NEAR(maxReflectance(t, 380.0, 730.0), brightest, 0.01);
}

}  // namespace camsim
