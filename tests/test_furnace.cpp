// White furnace: inside a uniform environment of radiance L, surfaces of albedo 1 return
// exactly L (energy is conserved, never created); any absorber returns less.
#include <gtest/gtest.h>
#include <fmt/format.h>

#include <cmath>

#include "scene/geometry.h"
#include "test_util.h"

namespace camsim {
namespace {

struct Estimate {
  double mean, se;
};

// Mean radiance over camera rays that hit geometry, from a camera looking at the origin.
Estimate furnace(const std::string& yaml, int maxBounces, int samples) {
  const test::Built b = test::build(yaml);
  const PathIntegrator integ(*b.scene, {maxBounces, 3});
  double sum = 0.0, sum2 = 0.0;
  int n = 0;
  RayCounts c;
  for (int i = 0; i < samples; ++i) {
    Sampler s(11, static_cast<uint64_t>(i), 0);
    // Rays from a ring of viewpoints toward points around the objects.
    const glm::dvec2 u = s.next2D();
    const glm::dvec3 eye(3.0 * std::cos(2 * kPi * u.x), 3.0 * std::sin(2 * kPi * u.x), 0.2 + 1.5 * u.y);
    const glm::dvec3 target(0.4 * (s.next1D() - 0.5), 0.4 * (s.next1D() - 0.5), 0.3 * s.next1D());
    const glm::dvec3 d = glm::normalize(target - eye);
    SurfaceHit hit;
    if (!b.scene->intersect(eye, d, 1e30, hit)) continue;
    const double L = integ.radiance(eye, d, &hit, s, c)[0];
    sum += L;
    sum2 += L * L;
    ++n;
  }
  const double mean = sum / n;
  return {mean, std::sqrt((sum2 / n - mean * mean) / n)};
}

const char* kEnv = "lights: [{type: environment, radiance_W_per_sr_m2: 2.0}]\n";

}  // namespace

TEST(Furnace, AlbedoOneSphereInUniformEnvironmentReturnsEnvironmentRadiance) {
  const std::string yaml = std::string(kEnv) + R"(
materials: {white: {type: lambert, albedo: 1.0}}
objects: [{shape: sphere, radius_m: 0.25, material: white, transform: {translate_m: [0, 0, 0.15]}}]
)";
  const Estimate e = furnace(yaml, 8, 20000);
  EXPECT_NEAR(e.mean, 2.0, 0.01 * 2.0);
  EXPECT_LT(e.se, 0.002 * 2.0);
}

TEST(Furnace, ConcaveAlbedoOneSceneConservesEnergyWithDeepPaths) {
  // A sphere resting in the corner of a box's lid and a floor: light bounces between them.
  // With 64 bounces and Russian roulette the estimate must stay at L (within 1%), not above.
  const std::string yaml = std::string(kEnv) + R"(
materials: {white: {type: lambert, albedo: 1.0}}
objects:
  - {shape: rectangle, size_m: [1.5, 1.5], material: white}
  - {shape: sphere, radius_m: 0.15, material: white, transform: {translate_m: [0, 0, 0.15]}}
  - {shape: box, size_m: [0.3, 0.3, 0.3], material: white, transform: {translate_m: [0.3, 0.1, 0.15]}}
)";
  const Estimate e = furnace(yaml, 64, 40000);
  EXPECT_NEAR(e.mean, 2.0, 0.01 * 2.0);
}

TEST(Furnace, RoughGlassReturnsTheEnvironmentWithCosineSamplesFromBothSides) {
  // A rough dielectric sphere (GGX α = 0.25, n = 1.5) absorbs nothing, so in the furnace it
  // returns at most L; single-scattering microfacets lose what scatters more than once between
  // facets (measured 1.675 of 2). It transmits, so the sky's light samples are drawn by |cosθ|
  // about either side of the surface: the same mean as samples uniform over the sphere, within
  // 4 combined standard errors.
  const std::string objects = R"(
materials: {glass: {type: dielectric, ior: 1.5, roughness: 0.5}}
objects: [{shape: sphere, radius_m: 0.25, material: glass, transform: {translate_m: [0, 0, 0.15]}}]
)";
  const Estimate c = furnace(std::string(kEnv) + objects, 32, 40000);
  const Estimate u = furnace("lights: [{type: environment, radiance_W_per_sr_m2: 2.0, sampling: uniform}]\n" + objects, 32, 40000);
  std::printf("rough glass furnace: cosine %.4f ± %.4f, uniform %.4f ± %.4f\n", c.mean, c.se, u.mean, u.se);
  EXPECT_NEAR(c.mean, u.mean, 4.0 * std::hypot(c.se, u.se));
  EXPECT_LE(c.mean, 2.0 + 3.0 * c.se);
}

TEST(Furnace, PhongNeverReturnsMoreThanItReceives) {
  // kd + ks = 1: the horizon clips the specular lobe, so the surface may lose energy, never gain;
  // its diffuse half alone returns kd·L on a convex object, so the estimate lies in [kd·L, L].
  // (Measured 1.7998 ± 0.0046 of 2: the lobe's cosθ factor costs the specular half ~20 %.)
  const std::string objects = R"(
materials: {glossy: {type: phong, albedo: 0.5, specular: 0.5, exponent: 200}}
objects: [{shape: sphere, radius_m: 0.25, material: glossy, transform: {translate_m: [0, 0, 0.15]}}]
)";
  const Estimate e = furnace(std::string(kEnv) + objects, 8, 20000);
  EXPECT_LE(e.mean, 2.0 + 3.0 * e.se);
  EXPECT_GT(e.mean, 0.5 * 2.0);
  // The environment's light samples drawn by the receiver's cosine (the default) or uniformly
  // over the sphere: two unbiased estimates of one quantity, within 4 standard errors.
  const Estimate u = furnace("lights: [{type: environment, radiance_W_per_sr_m2: 2.0, sampling: uniform}]\n" + objects, 8, 20000);
  EXPECT_NEAR(e.mean, u.mean, 4.0 * std::hypot(e.se, u.se));
}

}  // namespace camsim
