// Spectra and photometry against CIE definitions and Planck's law.
#include <gtest/gtest.h>

#include <cmath>

#include "core/photometry.h"
#include "core/spectrum.h"
#include "core/units.h"
#include "test_util.h"

namespace camsim {

TEST(Photometry, OneLuxAt555nmIsOneOver683WattsPerSquareMetre) {
  // SI: 683 lm/W at 540 THz (555.016 nm); CIE V(555 nm) = 1.000 in the 5 nm table.
  const Spectrum line(Spectrum::Monochromatic{555.0});
  const double K = luminousEfficacy_lmPerW(line, 380.0, 730.0);
  EXPECT_NEAR(1.0 / K, 1.0 / 683.0, 1e-12);
  // Through the config: a directional light of 1 lx at 555 nm carries 1/683 W/m².
  const Config cfg = test::configFrom(R"(
lights:
  - {type: directional, direction: [0, 0, -1], spectrum: {monochromatic_nm: 555}, illuminance_lux: 1}
)");
  EXPECT_NEAR(cfg.scene.lights[0].irradiance_W_per_m2, 1.0 / 683.0, 1e-12);
}

TEST(Photometry, EqualEnergyEfficacyMatchesIntegralOfV) {
  // ∫V(λ)dλ over 380–780 nm is 106.857 nm (sum of the CIE 5 nm ȳ table × 5 nm), so an
  // equal-energy spectrum over that range has K = 683·106.857/400 = 182.46 lm/W.
  const double K = luminousEfficacy_lmPerW(Spectrum::constant(1.0), 380.0, 780.0);
  EXPECT_NEAR(K, 683.0 * 106.857 / 400.0, 0.02);
}

TEST(Photometry, PhotopicWeightsOfOneBandAreTheMeanOfV) {
  const WavelengthGrid g(380.0, 780.0, 1);
  EXPECT_NEAR(photopicWeights(g)[0], 683.0 * 106.857 / 400.0, 0.02);
}

TEST(Spectrum, CieIlluminantsAreNormalisedAt560nm) {
  // CIE 015: D65 and A are both 100.0 at 560 nm; A(380 nm) = 9.7951 in the CIE table.
  EXPECT_NEAR(cieD65(560.0), 100.0, 1e-9);
  EXPECT_NEAR(cieA(560.0), 100.0, 1e-9);
  EXPECT_NEAR(cieA(380.0), 9.7951, 5e-4);
  EXPECT_NEAR(cieA(780.0), 241.675, 5e-3);
}

TEST(Spectrum, PlanckObeysWienAndStefanBoltzmann) {
  // Wien: λmax = b/T, b = 2.897771955e-3 m·K (CODATA 2018).
  const double T = 5000.0;
  double best = 0.0, bestNm = 0.0;
  for (double nm = 500.0; nm < 650.0; nm += 0.005) {
    const double v = planckRadiance(nm, T);
    if (v > best) { best = v; bestNm = nm; }
  }
  EXPECT_NEAR(bestNm, 2.897771955e-3 / T * 1e9, 0.01);
  // Stefan–Boltzmann: π∫B dλ = σT⁴, σ = 5.670374419e-8 W·m⁻²·K⁻⁴ (CODATA 2018).
  const Spectrum bb(Spectrum::Blackbody{T});
  const double exitance = units::kPi * bb.integral(50.0, 100000.0);
  EXPECT_NEAR(exitance / (5.670374419e-8 * std::pow(T, 4)), 1.0, 1e-4);
}

TEST(Spectrum, BandFractionsPreserveTheTotalAndAveragesPreserveTheIntegral) {
  const Spectrum s(Spectrum::Tabulated{{400, 500, 600, 700}, {0.1, 0.9, 0.3, 0.5}});
  const WavelengthGrid g(380.0, 730.0, 16);
  EXPECT_NEAR(s.bandFractions(g).sum(), 1.0, 1e-6);
  const BandValues avg = s.bandAverages(g);
  double integral = 0.0;
  for (int b = 0; b < g.bands(); ++b) integral += avg[b] * (g.upper_nm(b) - g.lower_nm(b));
  EXPECT_NEAR(integral, s.integral(380.0, 730.0), 1e-4 * integral);
  // Outside its table a tabulated spectrum is zero: it is never held flat beyond its ends.
  EXPECT_EQ(s.eval(399.9), 0.0);
  EXPECT_EQ(s.eval(700.1), 0.0);
  EXPECT_DOUBLE_EQ(s.eval(400.0), 0.1);
  EXPECT_DOUBLE_EQ(s.eval(700.0), 0.5);
  // So its integral is the trapezoids' between its samples, whatever the bounds asked.
  EXPECT_NEAR(s.integral(380.0, 730.0), 100 * (0.5 + 0.6 + 0.4), 1e-9);
  EXPECT_TRUE(Spectrum(Spectrum::Tabulated{{400, 500, 800}, {0.2, 0.2, 0.7}}).isFlatOver(420.0, 500.0));
  EXPECT_FALSE(Spectrum(Spectrum::Tabulated{{400, 500, 800}, {0.2, 0.2, 0.7}}).isFlatOver(420.0, 510.0));
  EXPECT_FALSE(Spectrum(Spectrum::Tabulated{{400, 500}, {0.2, 0.2}}).isFlatOver(380.0, 500.0));
}

TEST(Spectrum, FlatSceneRendersOneBand) {
  const Config grey = test::configFrom(R"(
materials: {m: {type: lambert, albedo: 0.3}}
objects: [{shape: sphere, radius_m: 1, material: m}]
lights: [{type: point, position_m: [0, 0, 3], power_W: 1}]
)");
  EXPECT_TRUE(sceneIsGrey(grey.scene));
  const Config colour = test::configFrom(R"(
materials: {m: {type: lambert, albedo: 0.3}}
objects: [{shape: sphere, radius_m: 1, material: m}]
lights: [{type: point, position_m: [0, 0, 3], power_W: 1, spectrum: {cie: A}}]
)");
  EXPECT_FALSE(sceneIsGrey(colour.scene));
}

}  // namespace camsim
