// Shadow rays deferred and traced in packets (PathIntegrator::resolveShadows): each ray's answer
// against the occluder's geometry in closed form, and the deferred radiance against the same
// path traced at once, bit for bit.
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <glm/geometric.hpp>

#include "test_util.h"

namespace camsim {
namespace {

// A floor, a sphere above it and a point light above that: the sphere's shadow on the floor.
const char* kScene = R"(
render: {bands: 1}
materials: {grey: {type: lambert, albedo: 0.5}}
objects:
  - {shape: rectangle, size_m: [4, 4], material: grey}
  - {shape: sphere, radius_m: 0.3, material: grey, transform: {translate_m: [0, 0, 1]}}
lights:
  - {type: point, position_m: [0, 0, 2], power_W: 10}
)";

}  // namespace

TEST(ShadowPackets, EachRayIsBlockedExactlyWhereItMeetsTheSphere) {
  const test::Built b = test::build(kScene);
  const PathIntegrator integ(*b.scene, {0, 3});
  ASSERT_TRUE(integ.defersShadows());
  // 81 rays from a 9 × 9 grid on the floor to the light, dealt to 16 paths in turn (groups of
  // 16 in packets, the last one alone), and 3 more toward a second key (traced one by one).
  // Blocked, by the closed form, where the line from p to the light passes within 0.3 m of the
  // sphere's centre (the centre lies between them).
  const glm::dvec3 light(0, 0, 2), centre(0, 0, 1);
  DeferredPath paths[16];
  double expected[16] = {};
  int blocked = 0, rays = 0;
  auto addRay = [&](int k, const glm::dvec3& p, int key) {
    DeferredPath& dp = paths[k % 16];
    const glm::dvec3 toward = glm::normalize(light - p);
    const double reach = glm::length(light - p) - 1e-4;
    const double miss = glm::length(glm::cross(centre - p, toward));
    ASSERT_GT(std::abs(miss - 0.3), 1e-2) << "a grazing ray: its answer would depend on rounding";
    const bool visible = miss > 0.3;
    const float value = static_cast<float>(k + 1);
    dp.add(BandValues(1, value), static_cast<int>(dp.rays.size()));
    dp.rays.push_back({p, toward, reach, 0.0f, key});
    if (visible) expected[k % 16] += value;
    blocked += !visible;
    ++rays;
  };
  int k = 0;
  for (int iy = 0; iy < 9; ++iy)
    for (int ix = 0; ix < 9; ++ix) addRay(k++, {-1.0 + 0.25 * ix + 0.01, -1.0 + 0.25 * iy + 0.02, 1e-3}, 0);
  for (int j = 0; j < 3; ++j) addRay(k++, {0.05 * j + 0.01, 0.02, 1e-3}, 1);  // under the sphere: blocked
  // A term with no shadow ray (an emitter found) counts whatever the rays say.
  paths[5].add(BandValues(1, 1000.0f), -1);
  expected[5] += 1000.0;
  ASSERT_EQ(rays, 84);
  ASSERT_GT(blocked, 10);
  ASSERT_LT(blocked, rays - 10);
  BandValues L[16];
  integ.resolveShadows(paths, 16, L);
  for (int i = 0; i < 16; ++i) EXPECT_EQ(L[i][0], expected[i]) << "path " << i;  // sums of small integers: exact
}

TEST(ShadowPackets, DeferredRadianceIsTheRadianceTracedAtOnceBitForBit) {
  // Floor, sphere, a rectangle and a point light and an environment, 16 bands, two bounces: rays
  // from the first hits toward the rectangle and the point are deferred, the rest traced at once.
  const std::string yaml = R"(
render: {bands: 16}
materials:
  grey: {type: lambert, albedo: 0.5}
  shiny: {type: phong, albedo: 0.3, specular: 0.4, exponent: 20}
objects:
  - {shape: rectangle, size_m: [4, 4], material: grey}
  - {shape: sphere, radius_m: 0.3, material: shiny, transform: {translate_m: [0, 0, 0.6]}}
lights:
  - {type: rectangle, size_m: [0.4, 0.4], power_W: 30, transform: {rotate_deg: [180, 0, 0], translate_m: [0.1, 0.1, 1.6]}}
  - {type: point, position_m: [-0.3, 0.2, 1.4], power_W: 5}
  - {type: environment, radiance_W_per_sr_m2: 0.2}
)";
  const test::Built b = test::build(yaml);
  const PathIntegrator integ(*b.scene, {2, 3});
  ASSERT_TRUE(integ.defersShadows());
  const glm::dvec3 eye(0.0, -2.5, 1.5);
  int blocked = 0, visible = 0, compared = 0;
  for (int packet = 0; packet < 64; ++packet) {
    DeferredPath paths[16];
    BandValues direct[16], deferred[16];
    bool hitSomething[16] = {};
    for (int i = 0; i < 16; ++i) {
      // 4 × 4 neighbouring targets on the floor around the sphere's shadows.
      const glm::dvec3 target(-0.8 + 0.1 * (packet % 8) + 0.02 * (i % 4), -0.6 + 0.15 * (packet / 8) + 0.02 * (i / 4), 0.0);
      const glm::dvec3 d = glm::normalize(target - eye);
      SurfaceHit hit;
      hitSomething[i] = b.scene->intersect(eye, d, 1e30, hit);
      RayCounts c1, c2;
      Sampler s1(7, static_cast<uint64_t>(packet * 16 + i), 0), s2 = s1;
      direct[i] = integ.radiance(eye, d, hitSomething[i] ? &hit : nullptr, s1, c1);
      integ.radiance(eye, d, hitSomething[i] ? &hit : nullptr, s2, c2, 0.0f, 0.0, &paths[i]);
      EXPECT_EQ(c1.shadow, c2.shadow);
      EXPECT_EQ(c1.bounce, c2.bounce);
    }
    integ.resolveShadows(paths, 16, deferred);
    for (int i = 0; i < 16; ++i) {
      ASSERT_TRUE(hitSomething[i]);
      ASSERT_EQ(deferred[i].n, 16);
      EXPECT_EQ(std::memcmp(direct[i].v.data(), deferred[i].v.data(), 16 * sizeof(float)), 0)
          << "packet " << packet << " lane " << i << ": " << direct[i].sum() << " against " << deferred[i].sum();
      for (uint8_t v : paths[i].visible) (v ? visible : blocked) += 1;
      ++compared;
    }
  }
  EXPECT_EQ(compared, 1024);
  // Both answers occur among the deferred rays, or the comparison would prove little.
  EXPECT_GT(blocked, 100);
  EXPECT_GT(visible, 100);
}

TEST(ShadowPackets, ScenesWithMediaOrMotionTraceTheirShadowRaysAtOnce) {
  // A medium's transmittance draws from the path's stream only where the ray runs free, and
  // Embree's packet occlusion did not finish on moving instances: neither defers.
  const std::string fog = std::string(kScene) + "media: {fog: {sigma_s_per_m: 0.1, fills_scene: true}}\n";
  // The sphere moving 0.3 m over a two-frame sequence with motion blur.
  std::string moving = std::string(kScene) + "sequence: {frames: 2, fps: 30, motion_blur: true}\n";
  const std::string placed = "transform: {translate_m: [0, 0, 1]}";
  moving.replace(moving.find(placed), placed.size(),
                 "motion: [{t_s: 0.0, translate_m: [0, 0, 1]}, {t_s: 1.0, translate_m: [0.3, 0, 1]}]");
  const test::Built a = test::build(fog), b = test::build(moving), c = test::build(kScene);
  ASSERT_TRUE(a.scene->hasMedia());
  ASSERT_TRUE(b.scene->hasMovingObjects());
  EXPECT_FALSE(PathIntegrator(*a.scene, {0, 3}).defersShadows());
  EXPECT_FALSE(PathIntegrator(*b.scene, {0, 3}).defersShadows());
  EXPECT_TRUE(PathIntegrator(*c.scene, {0, 3}).defersShadows());
}

}  // namespace camsim
