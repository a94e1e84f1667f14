// Physically based materials against closed forms and numerical integrals written here:
// Fresnel's equations in their angle form (Born & Wolf §1.5.2) and at normal incidence, zero
// p-reflectance at Brewster's angle, the diffuse Fresnel reflectance against Egan & Hilgeman's
// fit and the reciprocity relation between its two sides; the GGX distribution's normalisation
// and Smith's masking constraint (Heitz 2014, eqs. 2 and 4) by quadrature; a white furnace of a
// GGX conductor whose F = 1 (energy ≤ 1 at every roughness, and the visible-normal sampler's
// estimate within 1 % of the quadrature at three roughnesses); reciprocity of every BSDF
// (Veach's generalised form for refraction); and each sampler's density integrating to the
// fraction of draws it accepts.
#include <gtest/gtest.h>

#include <cmath>
#include <complex>
#include <glm/geometric.hpp>
#include <random>

#include "scene/material.h"
#include "scene/metals.h"
#include "scene/microfacet.h"

namespace camsim {
namespace {

constexpr double kPi = 3.14159265358979323846;

glm::dvec3 dirOf(double theta, double phi) {
  return {std::sin(theta) * std::cos(phi), std::sin(theta) * std::sin(phi), std::cos(theta)};
}

// ∫ over the sphere of g(ω) dω by the midpoint rule in (cosθ, φ), nz × nphi cells; `upper`
// integrates the upper hemisphere only.
template <class G>
double sphereIntegral(G&& g, int nz, int nphi, bool upper = false) {
  const double z0 = upper ? 0.0 : -1.0, dz = (1.0 - z0) / nz, dphi = 2.0 * kPi / nphi;
  double s = 0.0;
  for (int i = 0; i < nz; ++i) {
    const double z = z0 + (i + 0.5) * dz, r = std::sqrt(std::max(0.0, 1.0 - z * z));
    for (int j = 0; j < nphi; ++j) {
      const double phi = (j + 0.5) * dphi;
      s += g(glm::dvec3(r * std::cos(phi), r * std::sin(phi), z));
    }
  }
  return s * dz * dphi;
}

MaterialDesc conductor(double roughness, double n = 1.0, double k = 1000.0) {
  MaterialDesc d;
  d.type = MaterialDesc::Type::Conductor;
  d.roughness = {roughness, roughness};
  d.n = Spectrum::constant(n);
  d.k = Spectrum::constant(k);
  return d;
}

// One of every scattering model, rough where it can be: Lambert, Phong, an anisotropic gold and
// a custom conductor, a rough plastic, a rough glass of constant index and a dispersive N-BK7
// one (its density a mixture over the bands), and glTF's metallic-roughness.
std::vector<MaterialDesc> everyModel() {
  std::vector<MaterialDesc> ds;
  ds.push_back(MaterialDesc{});
  MaterialDesc phong;
  phong.type = MaterialDesc::Type::Phong;
  phong.albedo.value = Spectrum::constant(0.4);
  phong.specular = Spectrum::constant(0.5);
  ds.push_back(phong);
  MaterialDesc gold = conductor(0.4);
  gold.metal = "Au";
  gold.n = tabulatedMetal("Au")->n;
  gold.k = tabulatedMetal("Au")->k;
  gold.roughness = {0.3, 0.7};
  ds.push_back(gold);
  ds.push_back(conductor(0.5, 0.2, 3.0));
  ds.back().roughness = {0.4, 0.8};
  MaterialDesc plastic;
  plastic.type = MaterialDesc::Type::Plastic;
  plastic.roughness = {0.4, 0.4};
  plastic.albedo.value = Spectrum::constant(0.7);
  ds.push_back(plastic);
  MaterialDesc glass;
  glass.type = MaterialDesc::Type::Dielectric;
  glass.roughness = {0.5, 0.5};
  ds.push_back(glass);
  glass.ior.sellmeier = true;  // SCHOTT's N-BK7
  const double B[3] = {1.03961212, 0.231792344, 1.01046945}, C[3] = {0.00600069867, 0.0200179144, 103.560653};
  std::copy(B, B + 3, glass.ior.B);
  std::copy(C, C + 3, glass.ior.C_um2);
  ds.push_back(glass);
  MaterialDesc painted;
  painted.type = MaterialDesc::Type::MetallicRoughness;
  painted.albedo.value = Spectrum::constant(0.6);
  painted.metallic = 0.3;
  painted.roughness = {0.5, 0.5};
  ds.push_back(painted);
  return ds;
}

}  // namespace

TEST(Fresnel, DielectricMatchesTheAngleFormAndVanishesForPAtBrewster) {
  // Born & Wolf §1.5.2: rs = −sin(θi − θt)/sin(θi + θt), rp = tan(θi − θt)/tan(θi + θt).
  for (double eta : {1.33, 1.5, 2.4}) {
    SCOPED_TRACE(eta);
    EXPECT_NEAR(fresnelDielectric(1.0, eta), std::pow((eta - 1.0) / (eta + 1.0), 2), 1e-15);
    for (double deg = 1.0; deg < 90.0; deg += 7.0) {
      const double ti = deg * kPi / 180.0, tt = std::asin(std::sin(ti) / eta);
      const double rs = std::sin(ti - tt) / std::sin(ti + tt), rp = std::tan(ti - tt) / std::tan(ti + tt);
      EXPECT_NEAR(fresnelDielectric(std::cos(ti), eta), 0.5 * (rs * rs + rp * rp), 1e-13) << deg << "°";
    }
    // Brewster: tan θB = η; the p-polarised reflectance is zero, leaving Rs/2 unpolarised.
    const double tb = std::atan(eta), tt = std::asin(std::sin(tb) / eta);
    const double rs = std::sin(tb - tt) / std::sin(tb + tt);
    const FresnelSP sp = fresnelDielectricPolarised(std::cos(tb), eta);
    EXPECT_LT(sp.p, 1e-15);
    EXPECT_NEAR(sp.s, rs * rs, 1e-13);
    // From inside, beyond the critical angle: total internal reflection.
    EXPECT_EQ(fresnelDielectric(std::cos(std::asin(1.0 / eta) + 1e-6), 1.0 / eta), 1.0);
  }
}

TEST(Fresnel, ConductorAtNormalIncidenceAndItsDielectricLimit) {
  // R(0) = ((n − 1)² + k²)/((n + 1)² + k²); k → 0 is a dielectric; gold at 600–650 nm reflects
  // more than at 450 nm (its colour).
  for (auto [n, k] : {std::pair{0.2, 3.0}, {1.5, 7.0}, {0.05, 4.0}}) {
    EXPECT_NEAR(fresnelConductor(1.0, n, k), ((n - 1) * (n - 1) + k * k) / ((n + 1) * (n + 1) + k * k), 1e-14);
  }
  for (double c : {1.0, 0.7, 0.3, 0.05}) EXPECT_NEAR(fresnelConductor(c, 1.5, 0.0), fresnelDielectric(c, 1.5), 1e-14);
  // At any angle: Fresnel's amplitudes with the complex index η = n + ik, cosθt = √(1 − sin²θ/η²),
  // rs = (cosθ − η·cosθt)/(cosθ + η·cosθt), rp = (η·cosθ − cosθt)/(η·cosθ + cosθt).
  for (auto [n, k] : {std::pair{0.2, 3.0}, {1.5, 7.0}, {2.5, 0.3}}) {
    for (double deg = 0.0; deg < 90.0; deg += 5.0) {
      const double c = std::cos(deg * kPi / 180.0);
      const std::complex<double> eta(n, k), ct = std::sqrt(1.0 - (1.0 - c * c) / (eta * eta));
      const double want = 0.5 * (std::norm((c - eta * ct) / (c + eta * ct)) + std::norm((eta * c - ct) / (eta * c + ct)));
      EXPECT_NEAR(fresnelConductor(c, n, k), want, 1e-13) << n << " + " << k << "i at " << deg << "°";
    }
  }
  const MetalIndex au = *tabulatedMetal("Au");
  const double blue = fresnelConductor(1.0, au.n.eval(450), au.k.eval(450)), red = fresnelConductor(1.0, au.n.eval(650), au.k.eval(650));
  EXPECT_GT(red, 0.9);
  EXPECT_LT(blue, 0.45);
  // Johnson & Christy's table row at 659.5 nm: n = 0.14, k = 3.697.
  EXPECT_NEAR(au.n.eval(659.5), 0.14, 1e-12);
  EXPECT_NEAR(au.k.eval(659.5), 3.697, 1e-12);
  for (const char* m : {"Ag", "Al", "Au", "Cu"}) {
    const auto t = tabulatedMetal(m);
    ASSERT_TRUE(t) << m;
    EXPECT_LE(t->n.support().first, 300.0) << m;
    EXPECT_GE(t->n.support().second, 1200.0) << m;
  }
}

TEST(Fresnel, DiffuseReflectanceFromBothSides) {
  // Egan & Hilgeman's fit of the internal diffuse reflectance, as Jensen et al. 2001 quote it:
  // F = −1.440/η² + 0.710/η + 0.668 + 0.0636·η (η the inside over the outside), accurate to
  // about 0.5 %. And the two sides are related exactly: 1 − F_in = (1 − F_out)/η².
  for (double eta : {1.3, 1.5, 2.0}) {
    SCOPED_TRACE(eta);
    const double in = fresnelDiffuseReflectance(1.0 / eta), out = fresnelDiffuseReflectance(eta);
    const double fit = -1.440 / (eta * eta) + 0.710 / eta + 0.668 + 0.0636 * eta;
    EXPECT_NEAR(in, fit, 0.005 * fit);
    EXPECT_NEAR(1.0 - in, (1.0 - out) / (eta * eta), 1e-5);
  }
}

TEST(Ggx, DistributionIsNormalisedAndSmithMaskingIsConsistent) {
  // ∫ D(m)·cosθm dm = 1, and the Smith constraint ∫ G1(wo)·max(0, wo·m)·D(m) dm = cosθo, each by
  // quadrature over the hemisphere of normals (anisotropic too).
  for (auto [ax, ay] : {std::pair{0.1, 0.1}, {0.4, 0.4}, {0.9, 0.9}, {0.2, 0.6}}) {
    SCOPED_TRACE(::testing::Message() << ax << ", " << ay);
    const Ggx g{ax, ay};
    const int nz = ax < 0.15 ? 20000 : 4000;
    EXPECT_NEAR(sphereIntegral([&](const glm::dvec3& m) { return g.D(m) * m.z; }, nz, 256, true), 1.0, 1e-3);
    for (double deg : {0.0, 40.0, 75.0}) {
      const glm::dvec3 wo = dirOf(deg * kPi / 180.0, 0.7);
      const double projected = sphereIntegral([&](const glm::dvec3& m) { return std::max(0.0, glm::dot(wo, m)) * g.D(m); }, nz, 256, true);
      EXPECT_NEAR(g.G1(wo) * projected, wo.z, 2e-3 * wo.z + 1e-4) << deg << "°";
    }
  }
}

TEST(Ggx, WhiteFurnaceOfAConductorWithUnitFresnel) {
  // A conductor with n = 1, k = 1000 reflects F ≥ 1 − 4·10⁻⁶ at every angle. Its directional
  // albedo E(θo) = ∫ f·cosθi dωi, by quadrature of the BRDF, is ≤ 1 at every roughness (single
  // scattering loses what the masking hides) and is what the visible-normal sampler's mean
  // weight estimates: 10⁵ draws, σ 0.1–0.3 %; within 1 % at three roughnesses (measured: 0.6 %
  // at worst, over roughness 0.2–1 and θo 0–80°). At α = 1 and normal incidence E = 1 − ln 2.
  const WavelengthGrid grid;
  const BandValues kd(1, 0.0f);
  std::mt19937_64 rng(7);
  std::uniform_real_distribution<double> U(0.0, 1.0);
  for (double r : {0.2, 0.5, 0.8, 1.0}) {
    const Material m(conductor(r), grid);
    for (double deg : {0.0, 45.0, 80.0}) {
      SCOPED_TRACE(::testing::Message() << "roughness " << r << ", θo " << deg << "°");
      const glm::dvec3 wo = dirOf(deg * kPi / 180.0, 0.3);
      // A narrow lobe near the horizon needs fine φ cells (α = 0.04 spans 0.04 rad).
      const double quad = sphereIntegral([&](const glm::dvec3& wi) { return m.eval(kd, wo, wi)[0] * wi.z; }, 2000,
                                         r < 0.3 && deg > 60.0 ? 4096 : 512, true);
      EXPECT_LE(quad, 1.0 + 1e-3);
      // At α = 1, D = 1/π and G2 = 2cosθi/(1 + cosθi) at normal incidence: E = 1 − ln 2.
      if (r == 1.0 && deg == 0.0) {
        EXPECT_NEAR(quad, 1.0 - std::log(2.0), 1e-4);
      }
      double sum = 0.0;
      constexpr int kN = 100000;
      for (int i = 0; i < kN; ++i) {
        BsdfSample s;
        if (m.sample(kd, wo, {U(rng), U(rng)}, U(rng), s)) sum += s.weight[0];
      }
      const double mc = sum / kN;
      EXPECT_LE(mc, 1.0 + 1e-3);
      EXPECT_NEAR(mc, quad, 0.01 * quad);
      std::printf("GGX furnace: roughness %.1f, %2.0f°: quadrature %.5f, sampled %.5f\n", r, deg, quad, mc);
    }
  }
}

TEST(Bsdf, EveryModelIsReciprocal) {
  // f(wo, wi) = f(wi, wo) for reflection; for refraction Veach's f(wo→wi)/η²(wi side) =
  // f(wi→wo)/η²(wo side), with the relative index 1 on wo's side: eval(wo, wi)·η² = eval(wi, wo)
  // seen from the other side.
  const WavelengthGrid grid(400.0, 700.0, 4);
  const std::vector<MaterialDesc> ds = everyModel();
  std::mt19937_64 rng(3);
  std::uniform_real_distribution<double> U(0.0, 1.0);
  for (const MaterialDesc& d : ds) {
    const Material m(d, grid);
    const BandValues kd = m.albedo({});
    int checked = 0;
    for (int i = 0; i < 2000; ++i) {
      const glm::dvec3 wo = dirOf(std::acos(U(rng)), 2 * kPi * U(rng));
      const glm::dvec3 wi = dirOf(std::acos(2 * U(rng) - 1), 2 * kPi * U(rng));  // either side
      for (bool front : {true, false}) {
        const BandValues a = m.eval(kd, wo, wi, {front, -1});
        BandValues b;
        if (wi.z > 0.0) {
          b = m.eval(kd, wi, wo, {front, -1});
        } else {
          // Seen from wi's side: z flipped, the other face.
          b = m.eval(kd, -wi, -wo, {!front, -1});
          for (int k = 0; k < a.n; ++k) {
            const double eta = m.type() == MaterialDesc::Type::Dielectric ? d.ior.at(grid.centre_nm(k)) : 1.0;
            b[k] = static_cast<float>(b[k] / std::pow(front ? eta : 1.0 / eta, 2));
          }
        }
        for (int k = 0; k < a.n; ++k) {
          EXPECT_NEAR(a[k], b[k], 2e-5 * std::max(1.0f, std::abs(a[k]))) << static_cast<int>(m.type()) << " band " << k;
          checked += a[k] > 0.0f;
        }
      }
    }
    EXPECT_GT(checked, 1000) << "the pairs must probe the lobes";
  }
}

TEST(Bsdf, EachSamplersDensityIntegratesToItsAcceptedFraction) {
  // ∫ pdf(wo, wi) dωi over the sphere is the probability that sample() returns a direction (a
  // visible normal can reflect below the horizon): the quadrature against 2·10⁵ draws (σ of the
  // fraction ≤ 1.1·10⁻³; bound 4·10⁻³).
  const WavelengthGrid grid(400.0, 700.0, 3);
  const std::vector<MaterialDesc> ds = everyModel();
  std::mt19937_64 rng(11);
  std::uniform_real_distribution<double> U(0.0, 1.0);
  for (const MaterialDesc& d : ds) {
    const Material m(d, grid);
    const BandValues kd = m.albedo({});
    for (double deg : {10.0, 60.0}) {
      for (bool front : {true, false}) {
        SCOPED_TRACE(::testing::Message() << static_cast<int>(d.type) << " θo " << deg << " front " << front);
        const glm::dvec3 wo = dirOf(deg * kPi / 180.0, 1.1);
        const double integral = sphereIntegral([&](const glm::dvec3& wi) { return m.pdf(kd, wo, wi, {front, -1}); }, 2000, 256);
        int accepted = 0;
        constexpr int kN = 200000;
        for (int i = 0; i < kN; ++i) {
          BsdfSample s;
          accepted += m.sample(kd, wo, {U(rng), U(rng)}, U(rng), s, {front, -1});
        }
        const double frac = static_cast<double>(accepted) / kN;
        EXPECT_LE(integral, 1.0 + 2e-3);
        EXPECT_NEAR(integral, frac, 4e-3);
      }
    }
  }
}

}  // namespace camsim

namespace camsim {

TEST(Bsdf, GltfMetallicRoughnessAtItsLimits) {
  // glTF's model, against the models it reduces to: metallic 1 with base colour 1 is the F = 1
  // GGX conductor (Schlick's F = 1 too); metallic 0 with base colour 0 is the 4 % Schlick
  // specular alone, so its normal-incidence albedo at roughness 0.3 is 0.04 × the F = 1
  // conductor's plus what Schlick adds off the half vector (a few 10⁻⁴); and a white dielectric
  // (base colour 1, metallic 0) returns all it receives at every angle: the diffuse is scaled by
  // the specular layer's albedo (glTF's own 1 − F(h) weighting returns 1.11 at 85°).
  const WavelengthGrid grid;
  auto gltf = [&](double colour, double metallic, double roughness) {
    MaterialDesc d;
    d.type = MaterialDesc::Type::MetallicRoughness;
    d.albedo.value = Spectrum::constant(colour);
    d.metallic = metallic;
    d.roughness = {roughness, roughness};
    return Material(d, grid);
  };
  const glm::dvec3 wo = dirOf(0.4, 0.2);
  for (double r : {0.3, 0.7}) {
    const Material metal = gltf(1.0, 1.0, r), mirror(conductor(r), grid);
    const BandValues one(1, 1.0f), zero(1, 0.0f);
    for (int i = 0; i < 50; ++i) {
      const glm::dvec3 wi = dirOf(i * 0.03, i * 0.7);
      EXPECT_NEAR(metal.eval(one, wo, wi)[0], mirror.eval(zero, wo, wi)[0], 2e-5 * mirror.eval(zero, wo, wi)[0] + 1e-9);
    }
  }
  const Material black = gltf(0.0, 0.0, 0.3), mirror(conductor(0.3), grid);
  const BandValues zero(1, 0.0f);
  const glm::dvec3 up(0, 0, 1);
  auto albedo = [&](const Material& m, const BandValues& kd, const glm::dvec3& w) {
    return sphereIntegral([&](const glm::dvec3& wi) { return m.eval(kd, w, wi)[0] * wi.z; }, 2000, 512, true);
  };
  const double spec = albedo(black, zero, up), full = albedo(mirror, zero, up);
  EXPECT_NEAR(spec, 0.04 * full, 2e-3 * 0.04);
  const Material white = gltf(1.0, 0.0, 0.5);
  for (double deg : {0.0, 60.0, 85.0}) {
    const double e = albedo(white, BandValues(1, 1.0f), dirOf(deg * kPi / 180.0, 0.0));
    std::printf("glTF white dielectric, roughness 0.5, %2.0f°: albedo %.5f\n", deg, e);
    EXPECT_NEAR(e, 1.0, 5e-4);  // the quadrature and the 33-point albedo table: 1.1·10⁻⁴ measured
  }
}

}  // namespace camsim
