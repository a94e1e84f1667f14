// Picking one light among many by its contribution (render.light_selection): unbiased against
// the closed forms of each light's irradiance on a Lambertian plane, with the MIS weight of the
// lights that BSDF rays find; the weight's zeros exactly where a light cannot reach; `auto`.
#include <gtest/gtest.h>
#include <fmt/format.h>

#include <cmath>
#include <vector>

#include "scene/geometry.h"
#include "test_util.h"

namespace camsim {
namespace {

struct Lamp {
  glm::dvec3 at;
  double power_W;  // a point light's I = P/(4π); a sphere's irradiance, when wholly above the horizon, the same
  double radius;   // 0: a point light
};

// Lamps over the z = 0 plane at varied heights and powers, and four that give it nothing: a
// spot aimed away from it, a point light below it (the eye sees its top), a rectangle above
// everything facing up, and a point light far off just below the horizon. No lamp hides
// another from the plane: the spheres hang at 2.5 m, above every point lamp's line of sight.
std::string hall(const std::vector<Lamp>& lamps, const std::string& extraObjects = "") {
  std::string lights;
  for (const Lamp& l : lamps) {
    if (l.radius > 0.0)
      lights += fmt::format("{{type: sphere, radius_m: {}, position_m: [{}, {}, {}], power_W: {}}}, ", l.radius, l.at.x, l.at.y,
                            l.at.z, l.power_W);
    else
      lights += fmt::format("{{type: point, position_m: [{}, {}, {}], power_W: {}}}, ", l.at.x, l.at.y, l.at.z, l.power_W);
  }
  lights += "{type: spot, position_m: [0.2, 0.1, 1.5], direction: [0, 0, 1], outer_angle_deg: 60, intensity_W_per_sr: 500}, ";
  lights += "{type: point, position_m: [0.1, 0.3, -0.7], intensity_W_per_sr: 300}, ";
  lights += "{type: rectangle, size_m: [0.5, 0.5], power_W: 400, transform: {translate_m: [-0.3, 0.2, 5]}}, ";
  lights += "{type: point, position_m: [40, 0, -0.01], intensity_W_per_sr: 300}";
  return fmt::format(R"(
render: {{max_bounces: 0, light_selection: contribution}}
materials: {{m: {{type: lambert, albedo: 0.6}}}}
objects: [{{shape: rectangle, size_m: [200, 200], material: m}}{}]
lights: [{}]
)", extraObjects, lights);
}

std::vector<Lamp> lamps() {
  std::vector<Lamp> v;
  for (int i = 0; i < 5; ++i)
    for (int j = 0; j < 5; ++j) {
      const double x = -2.0 + i, y = -2.0 + j;
      const bool sphere = (i + j) % 3 == 0;
      v.push_back({{x, y, sphere ? 2.5 : 0.4 + 0.3 * ((i * 7 + j * 3) % 5)}, 10.0 + 15.0 * ((i * 3 + j * 5) % 7), sphere ? 0.25 : 0.0});
    }
  return v;
}

}  // namespace

TEST(LightSelection, ManyLightsOnALambertPlaneMatchTheSumOfTheirClosedForms) {
  // L = ρ/π · Σ E_i, E_i = (P_i/4π)·cosθ_i/r_i² for a point light and for a sphere wholly above
  // the plane (a sphere of radiance L_s = P/(4π²R²) gives π·L_s·sin²α·cosθ, sin α = R/r); the
  // spot aimed away, the lights below and the upward-facing rectangle give nothing. Each
  // estimate is one light picked of 29, found by BSDF rays too for the spheres (MIS weights that
  // carry the pick's probability): unbiased within 4.5 standard errors of 20000 samples.
  const std::vector<Lamp> ls = lamps();
  const test::Built b = test::build(hall(ls));
  ASSERT_TRUE(b.job.sampling.integrator.selectLights);
  IntegratorSettings settings{0, 3, true};
  const PathIntegrator integ(*b.scene, settings);
  const double rho = 0.6;
  for (const glm::dvec3 q : {glm::dvec3(0.0, 0.0, 0.0), glm::dvec3(-1.3, 0.7, 0.0), glm::dvec3(2.6, -2.4, 0.0)}) {
    double exact = 0.0;
    for (const Lamp& l : ls) {
      const glm::dvec3 d = l.at - q;
      const double r2 = glm::dot(d, d);
      exact += rho / kPi * l.power_W / (4.0 * kPi) * (d.z / std::sqrt(r2)) / r2;
    }
    const glm::dvec3 eye = q + glm::dvec3(0.003, -0.002, 0.01);
    const glm::dvec3 dir = glm::normalize(q - eye);
    const int n = 20000;
    RayCounts c;
    const test::RadianceStats r = test::sampleRadiance(integ, eye, dir, n, 5, 23, &c);
    EXPECT_NEAR(r.mean, exact, 4.5 * r.se + 1e-6 * exact) << "at " << q.x << ", " << q.y << ": se " << r.se;
    // One shadow ray per vertex, not one per light.
    EXPECT_LE(c.shadow, static_cast<uint64_t>(n)) << "at " << q.x << ", " << q.y;
  }
}

TEST(LightSelection, AllLightsAndOnePickedAgreeWithBounces) {
  // Indirect light too (two bounces off the plane and a sphere): the two modes estimate the same
  // radiance, each within its standard errors (4.5 of their combined).
  const test::Built b =
      test::build(hall(lamps(), ", {shape: sphere, radius_m: 0.5, material: m, transform: {translate_m: [0.8, 0.4, 0.5]}}"));
  const glm::dvec3 eye(0.0, -0.05, 0.05), dir = glm::normalize(glm::dvec3(0.25, 0.2, -0.05) - eye);
  double mean[2], se[2];
  for (int mode = 0; mode < 2; ++mode) {
    const PathIntegrator integ(*b.scene, IntegratorSettings{2, 3, mode == 1});
    const test::RadianceStats r = test::sampleRadiance(integ, eye, dir, 20000, 7, 29);
    mean[mode] = r.mean;
    se[mode] = r.se;
  }
  EXPECT_NEAR(mean[1], mean[0], 4.5 * std::hypot(se[0], se[1])) << "all " << mean[0] << " ± " << se[0] << ", picked "
                                                                 << mean[1] << " ± " << se[1];
}

TEST(LightSelection, WeightIsZeroExactlyWhereALightCannotReach) {
  const test::Built b = test::build(hall({}));
  const auto& l = b.scene->lights();  // spot away, point below, rectangle facing up, far point below
  ASSERT_EQ(l.size(), 4u);
  const Receiver up{{0.0, 0.0, 1.0}, false}, upTwoSided{{0.0, 0.0, 1.0}, true};
  const glm::dvec3 q(0.0, 0.0, 0.0);
  EXPECT_EQ(l[0].selectionWeight(q, &up, 0.0), 0.0);           // outside the spot's cone
  EXPECT_EQ(l[0].selectionWeight(q, nullptr, 0.0), 0.0);       // in a medium too
  EXPECT_EQ(l[1].selectionWeight(q, &up, 0.0), 0.0);           // below an opaque receiver
  EXPECT_GT(l[1].selectionWeight(q, &upTwoSided, 0.0), 0.0);   // a transmitting one sees it
  EXPECT_GT(l[1].selectionWeight(q, nullptr, 0.0), 0.0);       // and so does a point in a medium
  EXPECT_EQ(l[2].selectionWeight(q, &up, 0.0), 0.0);           // behind the rectangle's face
  EXPECT_EQ(l[2].selectionWeight(q, nullptr, 0.0), 0.0);
  EXPECT_GT(l[2].selectionWeight({0.0, 0.0, 6.0}, nullptr, 0.0), 0.0);  // in front of it
  // A point light just below the horizon: its cone has no width, so nothing is above it.
  EXPECT_EQ(l[3].selectionWeight(q, &up, 0.0), 0.0);
  // A receiver facing the light weighs it as I/r² (the cosine's bound is 1 along the normal).
  const Receiver toward{glm::normalize(glm::dvec3(0.1, 0.3, -0.7)), false};
  EXPECT_NEAR(l[1].selectionWeight(q, &toward, 0.0), 300.0 / (0.01 + 0.09 + 0.49), 1e-8 * 300.0 / 0.59);
  // A point in a medium on the light itself (d = 0), or 10⁻²⁰⁰ m off it (d² underflows to 0):
  // the weight stops growing at 1 pm² rather than overflowing, I/(10⁻²⁴ m²).
  EXPECT_DOUBLE_EQ(l[1].selectionWeight({0.1, 0.3, -0.7}, nullptr, 0.0), 300.0 / 1e-24);
  const test::Built bright = test::build("lights: [{type: point, position_m: [0, 0, 0], intensity_W_per_sr: 1e15}]\n");
  // (band values are floats: 10¹⁵ W/sr is held to 2⁻²⁴ relative)
  EXPECT_NEAR(bright.scene->lights()[0].selectionWeight({1e-200, 0.0, 0.0}, nullptr, 0.0), 1e39, 1e39 * 0x1p-24);
}

TEST(LightSelection, AutoPicksByContributionAboveSixteenLights) {
  auto scene = [](int n, const std::string& mode) {
    std::string lights;
    for (int i = 0; i < n; ++i) lights += fmt::format("{}{{type: point, position_m: [{}, 0, 1], power_W: 10}}", i ? ", " : "", i);
    return fmt::format("render: {{light_selection: {}}}\nlights: [{}, {{type: environment, radiance_W_per_sr_m2: 0.1}}]\n", mode,
                       lights);
  };
  EXPECT_FALSE(test::build(scene(16, "auto")).job.sampling.integrator.selectLights);  // the environment does not count
  EXPECT_TRUE(test::build(scene(17, "auto")).job.sampling.integrator.selectLights);
  EXPECT_FALSE(test::build(scene(30, "all")).job.sampling.integrator.selectLights);
  EXPECT_TRUE(test::build(scene(1, "contribution")).job.sampling.integrator.selectLights);
  EXPECT_NE(test::configError("render: {light_selection: nearest}\n").find("light_selection"), std::string::npos)
      << test::configError("render: {light_selection: nearest}\n");
}

}  // namespace camsim
