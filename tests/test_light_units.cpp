// Light units (scene/light_units.h): the flux a user gives is the flux the light model emits,
// and illuminance at a distance follows the inverse-square law. Each conversion is checked
// against a numerical integral written here over the light as it is sampled and evaluated
// (scene/light.h), not against the conversion's own formula.
#include <gtest/gtest.h>
#include <fmt/format.h>

#include <cmath>

#include "scene/geometry.h"
#include "scene/light.h"
#include "scene/light_units.h"
#include "test_util.h"

namespace camsim {
namespace {

const WavelengthGrid kGrey(380.0, 730.0, 1);

LightDesc lightFrom(const std::string& yaml) { return test::configFrom("lights: [" + yaml + "]").scene.lights.at(0); }

// Flux of a point-like light: Φ = ∫ I(ω) dω, with I(ω) = E·r² read off the light's own
// sample() at receivers 1 m away; midpoint rule in θ (the light is symmetric about its axis).
double fluxOfPointLike(const Light& light, const glm::dvec3& axis) {
  const Frame f(axis);
  const int n = 20000;
  double flux = 0.0;
  for (int i = 0; i < n; ++i) {
    const double t0 = kPi * i / n, t1 = kPi * (i + 1) / n, t = 0.5 * (t0 + t1);
    const glm::dvec3 dir = f.toWorld({std::sin(t), 0.0, std::cos(t)});
    LightSample s;
    double I = 0.0;
    if (light.sample(dir, {0.5, 0.5}, s)) I = s.Li[0];  // E at 1 m = I
    flux += I * 2.0 * kPi * (std::cos(t0) - std::cos(t1));
  }
  return flux;
}

}  // namespace

TEST(LightUnits, PointLightPowerIsTheFluxItEmits) {
  const Light l(lightFrom("{type: point, position_m: [0, 0, 0], power_W: 7}"), kGrey);
  EXPECT_NEAR(fluxOfPointLike(l, {0, 0, 1}), 7.0, 7e-6);
  EXPECT_NEAR(light_units::pointSolidAngle_sr(), 4.0 * kPi, 1e-15);
}

TEST(LightUnits, SpotPowerIsTheFluxOfItsConeWithTheFalloff) {
  // The intensity falls linearly in cos θ from the inner to the outer cone; the power given is
  // what the cone emits, so the quadrature of I over the sphere returns it.
  for (const auto& [inner, outer] : {std::pair{10.0, 25.0}, std::pair{0.0, 90.0}, std::pair{60.0, 170.0}}) {
    const Light l(lightFrom(fmt::format("{{type: spot, position_m: [0, 0, 0], direction: [0, 0, -1], "
                                        "inner_angle_deg: {}, outer_angle_deg: {}, power_W: 3}}", inner, outer)),
                  kGrey);
    EXPECT_NEAR(fluxOfPointLike(l, {0, 0, -1}), 3.0, 3e-4) << inner << "–" << outer << " deg";
  }
}

TEST(LightUnits, IlluminanceAtADistanceFollowsTheInverseSquareLaw) {
  // 500 lx at 2 m from a 555 nm point light: E = I/d², so 500/683 W/m² at 2 m and a quarter of
  // it at 4 m, as the light samples it.
  const Light l(lightFrom("{type: point, position_m: [0, 0, 0], spectrum: {monochromatic_nm: 555}, "
                          "illuminance_lux: 500, distance_m: 2}"),
                WavelengthGrid(380.0, 730.0, 1));
  LightSample s2, s4;
  ASSERT_TRUE(l.sample({0, 0, -2}, {0.5, 0.5}, s2));
  ASSERT_TRUE(l.sample({0, 0, -4}, {0.5, 0.5}, s4));
  // Band values are single precision: 2e-7 relative.
  EXPECT_NEAR(s2.Li.sum(), 500.0 / 683.0, 2e-7 * 500.0 / 683.0);
  EXPECT_NEAR(s4.Li.sum(), 500.0 / 683.0 / 4.0, 2e-7 * 500.0 / 683.0 / 4.0);
  EXPECT_NEAR(light_units::intensityFromIlluminance(1.5, 3.0), 13.5, 1e-12);
}

TEST(LightUnits, AreaLightPowerIsItsRadianceIntegratedOverAreaAndHemisphere) {
  // Φ = A·∫ L cos θ dω over the front hemisphere, with L read off the light's radiance(); a
  // 0.4 × 0.25 m rectangle scaled by 2 (A = 0.4 m²) given 10 W.
  const Light l(lightFrom("{type: rectangle, size_m: [0.4, 0.25], power_W: 10, transform: {scale: 2}}"), kGrey);
  const double area = 0.4 * 2 * 0.25 * 2;
  const int n = 20000;
  double flux = 0.0;
  for (int i = 0; i < n; ++i) {
    const double t0 = 0.5 * kPi * i / n, t1 = 0.5 * kPi * (i + 1) / n, t = 0.5 * (t0 + t1);
    // Arriving from the emitting side: wi points from the receiver toward the light.
    const glm::dvec3 wi = -(l.normal() * std::cos(t) + glm::normalize(l.edge0()) * std::sin(t));
    flux += area * l.radiance(wi)[0] * std::cos(t) * 2.0 * kPi * (std::cos(t0) - std::cos(t1));
  }
  EXPECT_NEAR(flux, 10.0, 1e-5);
  EXPECT_NEAR(light_units::rectangleArea_m2({0.4, 0.25}, {2, 2, 2}), area, 1e-15);
  EXPECT_NEAR(light_units::sphereArea_m2(0.5), kPi, 1e-15);
}

}  // namespace camsim
