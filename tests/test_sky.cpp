// The analytic sky (type: sky; Preetham, Shirley & Smits 1999) against references written here:
// the CIE daylight components against the CIE D65 table and the CIE colour-matching functions;
// the sky's luminance and chromaticity along directions against Perez's formula with the
// paper's coefficients; the Rayleigh optical depth and air mass against published tables; the
// sampler's density; a white furnace in the sky; the ground's radiance; and the sun's irradiance
// on a plane against the spectrum the sun is given.
#include <gtest/gtest.h>
#include <fmt/format.h>

#include <cmath>
#include <random>

#include "core/photometry.h"
#include "scene/geometry.h"
#include "scene/integrator.h"
#include "scene/sky.h"
#include "test_util.h"

namespace camsim {
namespace {

// CIE chromaticity of a spectrum by the 1931 colour-matching functions (1 nm midpoint sums).
std::array<double, 3> xyzOf(double (*s)(double, const void*), const void* arg) {
  double X = 0, Y = 0, Z = 0;
  for (double nm = 380.5; nm < 780.0; nm += 1.0) {
    const double v = s(nm, arg);
    X += v * cieX(nm), Y += v * cieY(nm), Z += v * cieZ(nm);
  }
  return {X, Y, Z};
}

struct Daylight {
  double m1, m2;
};
double daylight(double nm, const void* a) {
  const auto* d = static_cast<const Daylight*>(a);
  return sky::daylightComponent(0).eval(nm) + d->m1 * sky::daylightComponent(1).eval(nm) +
         d->m2 * sky::daylightComponent(2).eval(nm);
}

// Perez et al.'s distribution with Preetham et al.'s coefficients (their Appendix A.2), typed
// here from the paper for the test.
double perezF(double A, double B, double C, double D, double E, double theta, double gamma) {
  return (1.0 + A * std::exp(B / std::cos(theta))) * (1.0 + C * std::exp(D * gamma) + E * std::cos(gamma) * std::cos(gamma));
}
struct PaperSky {
  double T, thetaS, phiS;
  // Y in cd/m², x, y along (θ, φ).
  std::array<double, 3> xyY(double theta, double phi) const {
    const double gamma = std::acos(std::clamp(std::sin(theta) * std::sin(thetaS) * std::cos(phi - phiS) +
                                                  std::cos(theta) * std::cos(thetaS), -1.0, 1.0));
    const double chi = (4.0 / 9.0 - T / 120.0) * (kPi - 2.0 * thetaS);
    const double Yz = ((4.0453 * T - 4.9710) * std::tan(chi) - 0.2155 * T + 2.4192) * 1000.0;
    const double t = thetaS, t2 = t * t, t3 = t2 * t, T2 = T * T;
    const double xz = (0.00166 * t3 - 0.00375 * t2 + 0.00209 * t) * T2 +
                      (-0.02903 * t3 + 0.06377 * t2 - 0.03202 * t + 0.00394) * T +
                      (0.11693 * t3 - 0.21196 * t2 + 0.06052 * t + 0.25886);
    const double yz = (0.00275 * t3 - 0.00610 * t2 + 0.00317 * t) * T2 +
                      (-0.04214 * t3 + 0.08970 * t2 - 0.04153 * t + 0.00516) * T +
                      (0.15346 * t3 - 0.26756 * t2 + 0.06670 * t + 0.26688);
    auto ratio = [&](double A, double B, double C, double D, double E) {
      return perezF(A, B, C, D, E, theta, gamma) / perezF(A, B, C, D, E, 0.0, thetaS);
    };
    return {xz * ratio(-0.0193 * T - 0.2592, -0.0665 * T + 0.0008, -0.0004 * T + 0.2125, -0.0641 * T - 0.8989, -0.0033 * T + 0.0452),
            yz * ratio(-0.0167 * T - 0.2608, -0.0950 * T + 0.0092, -0.0079 * T + 0.2102, -0.0441 * T - 1.6537, -0.0109 * T + 0.0529),
            Yz * ratio(0.1787 * T - 1.4630, -0.3554 * T + 0.4275, -0.0227 * T + 5.3251, 0.1206 * T - 2.5771, -0.0670 * T + 0.3703)};
  }
};

glm::dvec3 dir(double theta, double phi) {
  return {std::sin(theta) * std::cos(phi), std::sin(theta) * std::sin(phi), std::cos(theta)};
}

std::string skyYaml(double elevation_deg, double azimuth_deg, double T, const std::string& extra = "",
                    const std::string& render = "render: {bands: 64, wavelength_min_nm: 380, wavelength_max_nm: 780}\n") {
  return render + fmt::format("lights: [{{type: sky, sun_elevation_deg: {}, sun_azimuth_deg: {}, turbidity: {}{}}}]\n",
                              elevation_deg, azimuth_deg, T, extra);
}

}  // namespace

TEST(Sky, DaylightComponentsGiveTheD65Table) {
  // D65 is S0 + M1·S1 + M2·S2 with M1 = −0.295, M2 = −0.689 (Wyszecki & Stiles 1982, Table
  // 1(3.3.4)'s D65 row; the 5 nm D65 table interpolates the 10 nm one linearly, as the components
  // do here). Against core's CIE D65 table (CIE 15:2004, 100 at 560 nm, 4 decimals), every 5 nm
  // from 380 to 780 nm: the table's rounding (5·10⁻⁵) and the weights' (5·10⁻⁴·|S1|, |S2|): 0.01.
  const Daylight d{-0.295, -0.689};
  double worst = 0.0;
  for (double nm = 380.0; nm <= 780.0; nm += 5.0) worst = std::max(worst, std::abs(daylight(nm, &d) - cieD65(nm)));
  std::printf("S0 − 0.295·S1 − 0.689·S2: worst deviation from the D65 table %.5f (of 100)\n", worst);
  EXPECT_LT(worst, 0.01);
  // CIE 15:2004 eq. 3.5 at D65's chromaticity (0.31272, 0.32903) gives weights near those: the
  // D65 table predates the current constants, and its own chromaticity differs by 10⁻⁴.
  double m1, m2;
  sky::daylightWeights(0.31272, 0.32903, m1, m2);
  EXPECT_NEAR(m1, -0.295, 0.005);
  EXPECT_NEAR(m2, -0.689, 0.025);
}

TEST(Sky, ADaylightSpectrumHasTheChromaticityItIsBuiltFrom) {
  // Along the CIE daylight locus (CIE 15:2004 eq. 3.3, 3.4) from 4000 K to 25000 K, the spectrum
  // of the locus point's M1, M2 has, by the 1931 colour-matching functions, that chromaticity:
  // the components are a fit (measured: within 9·10⁻⁵); bound 2·10⁻⁴.
  double worst = 0.0;
  for (double cct : {4000.0, 5000.0, 6504.0, 8000.0, 12000.0, 25000.0}) {
    const double t = 1e3 / cct;
    const double x = cct <= 7000.0 ? -4.6070 * t * t * t + 2.9678 * t * t + 0.09911 * t + 0.244063
                                   : -2.0064 * t * t * t + 1.9018 * t * t + 0.24748 * t + 0.237040;
    const double y = -3.0 * x * x + 2.870 * x - 0.275;
    Daylight d{};
    sky::daylightWeights(x, y, d.m1, d.m2);
    const auto [X, Y, Z] = xyzOf(daylight, &d);
    worst = std::max({worst, std::abs(X / (X + Y + Z) - x), std::abs(Y / (X + Y + Z) - y)});
  }
  std::printf("daylight spectra along the locus: worst chromaticity error %.2e\n", worst);
  EXPECT_LT(worst, 2e-4);
}

TEST(Sky, AlongEachDirectionTheRadianceHasPerezsLuminanceAndChromaticity) {
  // The sky at 64 bands of 6.25 nm over 380–780 nm: luminance 683·Σ L_b·V̄_b and chromaticity by
  // the colour-matching functions' band means, against the paper's formulas above, for four
  // suns and turbidities. The band means assume L flat within a band (measured: 2·10⁻⁴ in
  // luminance, 7·10⁻⁵ in x, y); bounds 10⁻³ and 5·10⁻⁴. A sun 5° high has
  // chromaticities off the daylight locus near it, where the spectrum's violet is cut (sky.h):
  // there the luminance only is held to the model's.
  double worstY = 0.0, worstXy = 0.0;
  for (auto [elev, azim, T] : {std::tuple{60.0, 30.0, 2.5}, {20.0, -135.0, 3.0}, {35.0, 200.0, 8.0}, {5.0, 90.0, 6.0}}) {
    const test::Built b = test::build(skyYaml(elev, azim, T, ", sun: false"));
    const Light& env = b.scene->lights()[b.scene->environment()];
    ASSERT_TRUE(env.isSky());
    const WavelengthGrid& g = b.scene->grid();
    const PaperSky paper{T, (90.0 - elev) * kPi / 180.0, azim * kPi / 180.0};
    for (auto [th, ph] : {std::pair{0.0, 0.0}, {0.3, 1.0}, {1.2, 0.5}, {1.5, -2.0}, {kPi / 2 - (elev - 1.0) * kPi / 180.0, azim * kPi / 180.0}}) {
      const BandValues L = env.environmentRadiance(dir(th, ph));
      double X = 0, Y = 0, Z = 0;
      for (int k = 0; k < g.bands(); ++k) {
        const Spectrum box(Spectrum::Constant{1.0, g.lower_nm(k), g.upper_nm(k)});
        const double w = g.upper_nm(k) - g.lower_nm(k);
        X += L[k] * box.weightedIntegral(g.lower_nm(k), g.upper_nm(k), cieX) / w;
        Y += L[k] * box.weightedIntegral(g.lower_nm(k), g.upper_nm(k), cieY) / w;
        Z += L[k] * box.weightedIntegral(g.lower_nm(k), g.upper_nm(k), cieZ) / w;
      }
      const auto ref = paper.xyY(th, ph);
      EXPECT_NEAR(683.0 * Y, ref[2], 1e-3 * ref[2]) << elev << "° T " << T << " θ " << th;
      worstY = std::max(worstY, std::abs(683.0 * Y / ref[2] - 1.0));
      if (elev < 15.0) continue;
      worstXy = std::max({worstXy, std::abs(X / (X + Y + Z) - ref[0]), std::abs(Y / (X + Y + Z) - ref[1])});
      EXPECT_NEAR(X / (X + Y + Z), ref[0], 5e-4) << elev << "° T " << T << " θ " << th;
      EXPECT_NEAR(Y / (X + Y + Z), ref[1], 5e-4) << elev << "° T " << T << " θ " << th;
    }
  }
  std::printf("sky against Perez's formula: worst luminance error %.2e, worst chromaticity error %.2e\n", worstY, worstXy);
}

TEST(Sky, ExtremeSunsAndHazeStayFiniteNonNegativeAndMonotone) {
  // The sun on the horizon to the zenith, turbidity 1.7 to 10: every direction's band radiance is
  // finite and ≥ 0, the sky above the horizon is lit, and the zenith brightens as the sun rises.
  for (double T : {1.7, 10.0}) {
    double lastZenith = 0.0;
    for (double elev : {0.0, 0.5, 5.0, 30.0, 90.0}) {
      const test::Built b = test::build(skyYaml(elev, 0.0, T, ", ground_albedo: 1", "render: {bands: 16}\n"));
      const Light& env = b.scene->lights()[b.scene->environment()];
      for (int i = 0; i < 64; ++i)
        for (int j = 0; j < 64; ++j) {
          const BandValues L = env.environmentRadiance(dir((i + 0.5) / 64 * kPi, j * 2.0 * kPi / 64));
          for (int k = 0; k < L.n; ++k) ASSERT_TRUE(std::isfinite(L[k]) && L[k] >= 0.0f) << T << " " << elev;
          if (i < 32) {
            ASSERT_GT(L.sum(), 0.0f) << T << " " << elev;
          }
        }
      const double zenith = env.environmentRadiance({0.0, 0.0, 1.0}).sum();
      EXPECT_GT(zenith, lastZenith) << T << " " << elev;
      lastZenith = zenith;
      for (const Light& l : b.scene->lights())
        if (l.isDisc()) {
          EXPECT_TRUE(std::isfinite(l.bandValue().sum()));
          EXPECT_GE(l.bandValue().sum(), 0.0f);
        }
    }
  }
}


TEST(Sky, RayleighDepthAndAirMassMatchPublishedTables) {
  // With no aerosol (turbidity 0.9952 makes Ångström's β = 0) and the ozone's 0.085 cm⁻¹ × 0.35 cm
  // at 550 nm taken out, the vertical optical depth is Rayleigh's: Bucholtz (1995, Table 3, US
  // standard atmosphere) gives 0.0973 at 550 nm; Preetham's λ^−4.08 fit 0.1002 (3 %). Kasten &
  // Young's air mass at 60° is 1.9954 (their 1989 table), 2 in the plane-parallel limit.
  const double T0 = 0.04586 / 0.04608;
  const double tau0 = -std::log(sky::sunTransmittance(550.0, T0, 0.0)) - 0.085 * 0.35;
  std::printf("Rayleigh optical depth at 550 nm: %.4f (Bucholtz 0.0973)\n", tau0);
  EXPECT_NEAR(tau0, 0.0973, 0.035 * 0.0973);
  const double tau60 = -std::log(sky::sunTransmittance(550.0, T0, kPi / 3.0)) - 0.085 * 0.35 * 1.9954;
  const double m0 = 1.0 / (1.0 + 0.15 * std::pow(93.885, -1.253));  // Kasten's formula at the zenith: 0.99971
  // Kasten's 1966 coefficients, which the model uses, differ from the 1989 table by 0.13 % at
  // 60°, and the ozone above is taken out with the table's air mass: 3·10⁻³ relative.
  EXPECT_NEAR(tau60 / tau0, 1.9954 / m0, 3e-3 * 1.9954);
  // Haze only attenuates: the sun's irradiance falls with turbidity and with the sun's depth.
  double last = 1e30;
  for (double T : {2.0, 3.0, 5.0, 10.0}) {
    const double e = sky::sunIrradiance(T, 0.5).integral(380.0, 800.0);
    EXPECT_LT(e, last);
    last = e;
  }
  EXPECT_LT(sky::sunIrradiance(3.0, 1.4).integral(380.0, 800.0), sky::sunIrradiance(3.0, 1.0).integral(380.0, 800.0));
}

TEST(Sky, TheSamplersDensityIntegratesToOneAndItsDrawsEstimateTheSkysIntegral) {
  const test::Built b = test::build(skyYaml(30.0, 45.0, 3.0, ", sun: false, ground_albedo: 0.25",
                                            "render: {bands: 8, wavelength_min_nm: 380, wavelength_max_nm: 780}\n"));
  const Light& env = b.scene->lights()[b.scene->environment()];
  // ∫ pdf dω and ∫ L dω by the midpoint rule in (cosθ, φ).
  double pdfIntegral = 0.0, radianceIntegral = 0.0;
  const int nz = 1024, nphi = 2048;
  for (int i = 0; i < nz; ++i) {
    const double z = -1.0 + (i + 0.5) * 2.0 / nz, r = std::sqrt(1.0 - z * z);
    for (int j = 0; j < nphi; ++j) {
      const double phi = (j + 0.5) * 2.0 * kPi / nphi;
      const glm::dvec3 w{r * std::cos(phi), r * std::sin(phi), z};
      pdfIntegral += env.pdf({}, w, {});
      radianceIntegral += env.environmentRadiance(w).sum();
    }
  }
  pdfIntegral *= (2.0 / nz) * (2.0 * kPi / nphi);
  radianceIntegral *= (2.0 / nz) * (2.0 * kPi / nphi);
  EXPECT_NEAR(pdfIntegral, 1.0, 2e-3);
  // Draws: L/pdf has the variance of L within a 0.35° texel only (10⁴ draws: measured 5·10⁻⁵).
  std::mt19937_64 rng(11);
  std::uniform_real_distribution<double> U(0.0, 1.0);
  double sum = 0.0;
  constexpr int kN = 10000;
  for (int i = 0; i < kN; ++i) {
    LightSample ls;
    ASSERT_TRUE(env.sample({0, 0, 0}, {U(rng), U(rng)}, ls));
    ASSERT_NEAR(ls.pdf, env.pdf({}, ls.wi, {}), 1e-9 * ls.pdf);
    sum += ls.Li.sum() / ls.pdf;
  }
  std::printf("sky: ∫pdf = %.5f, ∫L dω = %.4f (quadrature) vs %.4f (draws)\n", pdfIntegral, radianceIntegral, sum / kN);
  EXPECT_NEAR(sum / kN, radianceIntegral, 1e-3 * radianceIntegral);
}

TEST(Sky, TheGroundIsLambertianUnderTheSkyAndTheSun) {
  // Below the horizon: albedo/π × (the sky's irradiance on a horizontal plane, by quadrature
  // here, plus the sun's normal irradiance × sin(elevation)). The quadrature's midpoint rule in
  // (cosθ, φ) on 512 × 2048 cells agrees with the light's own sum to 10⁻³.
  const double elev = 35.0, albedo = 0.3;
  const test::Built b = test::build(skyYaml(elev, 10.0, 4.0, fmt::format(", ground_albedo: {}", albedo)));
  const Light& env = b.scene->lights()[b.scene->environment()];
  const Light* sun = nullptr;
  for (const Light& l : b.scene->lights())
    if (l.isDisc()) sun = &l;
  ASSERT_NE(sun, nullptr);
  BandValues E(b.scene->grid().bands());
  const int nz = 512, nphi = 2048;
  for (int i = 0; i < nz; ++i) {
    const double z = (i + 0.5) / nz, r = std::sqrt(1.0 - z * z);
    for (int j = 0; j < nphi; ++j) {
      const double phi = (j + 0.5) * 2.0 * kPi / nphi;
      E += env.environmentRadiance({r * std::cos(phi), r * std::sin(phi), z}) * static_cast<float>(z * (1.0 / nz) * (2.0 * kPi / nphi));
    }
  }
  // The disc's band values are its radiance: × its solid angle π·sin²α for the normal irradiance.
  const double a = 0.5 * sky::kSunAngularDiameter_rad;
  E += sun->bandValue() * static_cast<float>(kPi * std::sin(a) * std::sin(a) * std::sin(elev * kPi / 180.0));
  const BandValues g = env.environmentRadiance(glm::normalize(glm::dvec3{0.3, 0.1, -1.0}));
  for (int k = 0; k < g.n; k += 9) EXPECT_NEAR(g[k], albedo / kPi * E[k], 1e-3 * albedo / kPi * E[k]) << "band " << k;
  EXPECT_EQ(g.sum(), env.environmentRadiance({0.0, 0.0, -1.0}).sum());
}

TEST(Sky, AWhiteSphereInTheSkyReturnsItsMeanRadiance) {
  // The furnace of test_environment_map.cpp: a Lambertian sphere of albedo 1, each point's
  // radiance averaged over the sphere, equals the sky's mean radiance over all directions
  // (quadrature here). Sky without sun, ground albedo 0.5. 4·10⁴ points: σ 0.4 %; bound 5σ.
  const std::string yaml = skyYaml(25.0, 0.0, 3.0, ", sun: false, ground_albedo: 0.5",
                                   "render: {bands: 4, wavelength_min_nm: 380, wavelength_max_nm: 780}\n") +
                           "materials: {white: {type: lambert, albedo: 1.0}}\nobjects: [{shape: sphere, radius_m: 0.5, material: white}]\n";
  const test::Built b = test::build(yaml);
  const Light& env = b.scene->lights()[b.scene->environment()];
  double mean = 0.0;
  const int nz = 512, nphi = 1024;
  for (int i = 0; i < nz; ++i) {
    const double z = -1.0 + (i + 0.5) * 2.0 / nz, r = std::sqrt(1.0 - z * z);
    for (int j = 0; j < nphi; ++j) {
      const double phi = (j + 0.5) * 2.0 * kPi / nphi;
      mean += env.environmentRadiance({r * std::cos(phi), r * std::sin(phi), z}).sum();
    }
  }
  mean /= static_cast<double>(nz) * nphi;
  const PathIntegrator integ(*b.scene, {0, 8});
  double sum = 0.0, sum2 = 0.0;
  RayCounts c;
  const int n = 40000;
  for (int i = 0; i < n; ++i) {
    Sampler s(3, static_cast<uint64_t>(i), 0);
    const glm::dvec3 nrm = sampleUniformSphere(s.next2D());
    SurfaceHit hit;
    ASSERT_TRUE(b.scene->intersect(2.0 * nrm, -nrm, 1e9, hit));
    const double L = integ.radiance(2.0 * nrm, -nrm, &hit, s, c).sum();
    sum += L;
    sum2 += L * L;
  }
  const double m = sum / n, se = std::sqrt((sum2 / n - m * m) / n);
  std::printf("white sphere in the sky: %.4f ± %.4f, the sky's mean radiance %.4f W/(sr m²)\n", m, se, mean);
  EXPECT_NEAR(m, mean, 5.0 * se);
  EXPECT_LT(se, 0.006 * mean);
}

TEST(Sky, TheSunsIrradianceOnAPlaneIsItsSpectrumsIntegral) {
  // A white plane seen from above, lit by the sun (and the sky, its irradiance by quadrature
  // here): radiance (E_sky + E_sun·sinα)/π, where E_sun is ∫ of the model's transmitted sun
  // spectrum over the grid, the light's input. 64 spp on 8 × 8 px (measured 0.2 % off); bound 0.5 %.
  const double elev = 40.0;
  const std::string yaml = skyYaml(elev, 60.0, 3.0, "", "render: {spp: 64, bands: 4, wavelength_min_nm: 400, wavelength_max_nm: 700, max_bounces: 1}\n") + R"(
camera: {model: pinhole, position_m: [0, 0, 1], look_at_m: [0, 0, 0], up: [0, 1, 0], focal_length_mm: 5}
sensor: {enabled: false, resolution_px: [8, 8], pixel_pitch_um: 10}
materials: {white: {type: lambert, albedo: 1.0}}
objects: [{shape: rectangle, size_m: [1000, 1000], material: white}]
)";
  const test::Built b = test::build(yaml);
  const Light& env = b.scene->lights()[b.scene->environment()];
  double Esky = 0.0;
  const int nz = 512, nphi = 2048;
  for (int i = 0; i < nz; ++i) {
    const double z = (i + 0.5) / nz, r = std::sqrt(1.0 - z * z);
    for (int j = 0; j < nphi; ++j) {
      const double phi = (j + 0.5) * 2.0 * kPi / nphi;
      Esky += env.environmentRadiance({r * std::cos(phi), r * std::sin(phi), z}).sum() * z * (1.0 / nz) * (2.0 * kPi / nphi);
    }
  }
  const double Esun = sky::sunIrradiance(3.0, (90.0 - elev) * kPi / 180.0).integral(400.0, 700.0);
  // A camera pixel's irradiance relates to the plane's radiance by the same factor as for an
  // emitter of radiance 1 filling the view.
  const IrradianceImage img = test::render(b, 2);
  const IrradianceImage unit = test::render(test::build(R"(
render: {spp: 4, bands: 4, wavelength_min_nm: 400, wavelength_max_nm: 700}
camera: {model: pinhole, position_m: [0, 0, 1], look_at_m: [0, 0, 0], up: [0, 1, 0], focal_length_mm: 5}
sensor: {enabled: false, resolution_px: [8, 8], pixel_pitch_um: 10}
materials: {lamp: {type: emissive, radiance_W_per_sr_m2: 1}}
objects: [{shape: rectangle, size_m: [1000, 1000], material: lamp}]
)"), 2);
  double ratio = 0.0;
  for (size_t p = 0; p < img.pixels(); ++p) ratio += img.totalIrradiance(p) / unit.totalIrradiance(p);
  ratio /= img.pixels();
  const double expected = (Esky + Esun * std::sin(elev * kPi / 180.0)) / kPi;
  std::printf("white plane under sky and sun: radiance %.3f, expected %.3f (E_sun %.1f W/m², E_sky %.1f W/m²)\n", ratio,
              expected, Esun, Esky);
  EXPECT_NEAR(ratio, expected, 5e-3 * expected);
  // The sun light carries exactly that spectrum's integral.
  for (const Light& l : b.scene->lights())
    if (l.isDisc()) {
      const double a = 0.5 * sky::kSunAngularDiameter_rad;
      EXPECT_NEAR(l.bandValue().sum() * kPi * std::sin(a) * std::sin(a), Esun, 1e-5 * Esun);
    }
}

TEST(Sky, BadSkiesAreFileLineErrorsNamingTheKey) {
  const auto err = [](const std::string& yaml) { return test::configError(yaml); };
  const std::string noElevation = err("lights: [{type: sky}]");
  EXPECT_NE(noElevation.find("lights.0.sun_elevation_deg"), std::string::npos) << noElevation;
  const std::string hazy = err("lights: [{type: sky, sun_elevation_deg: 30, turbidity: 12}]");
  EXPECT_NE(hazy.find("lights.0.turbidity"), std::string::npos) << hazy;
  const std::string below = err("lights: [{type: sky, sun_elevation_deg: -5}]");
  EXPECT_NE(below.find("lights.0.sun_elevation_deg"), std::string::npos) << below;
  const std::string grid = err("render: {wavelength_min_nm: 300, wavelength_max_nm: 700}\nlights: [{type: sky, sun_elevation_deg: 30}]");
  EXPECT_NE(grid.find("lights.0.type: the sky model covers 380–800 nm"), std::string::npos) << grid;
  const std::string spectrum = err("lights: [{type: sky, sun_elevation_deg: 30, spectrum: {cie: D65}}]");
  EXPECT_NE(spectrum.find("lights.0.spectrum"), std::string::npos) << spectrum;
  const std::string two = err("lights: [{type: environment, radiance_W_per_sr_m2: 1}, {type: sky, sun_elevation_deg: 30}]");
  EXPECT_NE(two.find("lights.1.type: only one environment light"), std::string::npos) << two;
  EXPECT_EQ(grid.rfind("test.yaml:", 0), 0u);
}

}  // namespace camsim
