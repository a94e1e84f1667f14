// Equirectangular environment maps, against closed forms and quadratures written here: the
// radiance seen along a texel's direction is the configured mean scaled by the texel over the
// map's solid-angle-weighted mean; the importance sampler's density integrates to 1 and is the
// density its draws report; radiance over density estimates 4π × the mean almost without
// variance; and a white furnace: a Lambertian sphere of albedo 1 in a strongly non-uniform map,
// averaged over its whole surface, returns the map's mean radiance (the mean over normals of the
// irradiance E(n)/π is ∫L·⟨max(0, n·ω)⟩_n dω/π = ∫L dω/(4π)).
#include <gtest/gtest.h>
#include <fmt/format.h>

#include <cmath>
#include <filesystem>
#include <random>

#include "scene/geometry.h"
#include "scene/integrator.h"
#include "sim/exr_io.h"
#include "test_util.h"

namespace camsim {
namespace {

namespace fs = std::filesystem;

constexpr int kW = 64, kH = 32;

// A grey map: a dim gradient from zenith to nadir, and a patch 400× brighter (a low sun).
float mapValue(int x, int y) {
  const bool sun = x >= 40 && x < 43 && y >= 9 && y < 11;
  return sun ? 200.0f : 0.1f + 0.4f * static_cast<float>(kH - y) / kH;
}

fs::path writeMap(const fs::path& dir) {
  std::vector<float> y(static_cast<size_t>(kW) * kH);
  for (int j = 0; j < kH; ++j)
    for (int i = 0; i < kW; ++i) y[static_cast<size_t>(j) * kW + i] = mapValue(i, j);
  const fs::path p = dir / "sky.exr";
  writeFloatChannelsExr(p.string(), kW, kH, {{"Y", &y}}, "relative radiance");
  return p;
}

// The map's mean over the sphere, each texel weighted by its solid angle.
double mapMean() {
  double s = 0.0;
  for (int j = 0; j < kH; ++j) {
    const double omega = 2.0 * kPi / kW * (std::cos(j * kPi / kH) - std::cos((j + 1) * kPi / kH));
    for (int i = 0; i < kW; ++i) s += mapValue(i, j) * omega;
  }
  return s / (4.0 * kPi);
}

glm::dvec3 texelCentre(int x, int y, double rotate = 0.0) {
  const double th = (y + 0.5) / kH * kPi, ph = (x + 0.5) / kW * 2.0 * kPi + rotate;
  return {std::sin(th) * std::cos(ph), std::sin(th) * std::sin(ph), std::cos(th)};
}

std::string envYaml(const fs::path& map, double rotate_deg = 0.0, const char* sampling = "importance") {
  return fmt::format("lights: [{{type: environment, radiance_W_per_sr_m2: 2.0, map: {{file: {}, rotate_deg: {}, sampling: {}}}}}]\n",
                     map.string(), rotate_deg, sampling);
}

// The white sphere's mean radiance over its surface and its standard error, kN points.
std::pair<double, double> whiteSphere(const std::string& env, int n) {
  const test::Built b = test::build(env + R"(
materials: {white: {type: lambert, albedo: 1.0}}
objects: [{shape: sphere, radius_m: 0.5, material: white}]
)");
  const PathIntegrator integ(*b.scene, {0, 3});
  double sum = 0.0, sum2 = 0.0;
  RayCounts c;
  for (int i = 0; i < n; ++i) {
    Sampler s(3, static_cast<uint64_t>(i), 0);
    const glm::dvec3 nrm = sampleUniformSphere(s.next2D());
    const glm::dvec3 eye = 2.0 * nrm;
    SurfaceHit hit;
    if (!b.scene->intersect(eye, -nrm, 1e9, hit)) continue;
    const double L = integ.radiance(eye, -nrm, &hit, s, c).sum();
    sum += L;
    sum2 += L * L;
  }
  const double mean = sum / n;
  return {mean, std::sqrt((sum2 / n - mean * mean) / n)};
}

}  // namespace

TEST(EnvironmentMap, TexelsCarryTheConfiguredMeanTimesTheirShareAndTheSamplerIsConsistent) {
  const fs::path d = test::tempDir("envmap", "texels");
  const fs::path map = writeMap(d);
  const test::Built b = test::build(envYaml(map, 30.0));
  const Light& env = b.scene->lights()[b.scene->environment()];
  ASSERT_TRUE(env.hasMap());
  const double mean = mapMean(), rot = 30.0 * kPi / 180.0;
  // Along each texel's centre: 2 W·sr⁻¹·m⁻² × value/mean, summed over the bands.
  for (auto [x, y] : {std::pair{0, 0}, {41, 10}, {10, 20}, {63, 31}})
    EXPECT_NEAR(env.environmentRadiance(texelCentre(x, y, rot)).sum(), 2.0 * mapValue(x, y) / mean,
                2e-6 * 2.0 * mapValue(x, y) / mean)
        << x << ", " << y;
  // ∫ pdf dω = 1 (midpoint quadrature fine enough to resolve the 3 × 2 texel sun).
  double integral = 0.0;
  const int nz = 2048, nphi = 2048;
  for (int i = 0; i < nz; ++i) {
    const double z = -1.0 + (i + 0.5) * 2.0 / nz, r = std::sqrt(1.0 - z * z);
    for (int j = 0; j < nphi; ++j) {
      const double phi = (j + 0.5) * 2.0 * kPi / nphi;
      integral += env.pdf({}, {r * std::cos(phi), r * std::sin(phi), z}, {});
    }
  }
  integral *= (2.0 / nz) * (2.0 * kPi / nphi);
  EXPECT_NEAR(integral, 1.0, 2e-3);
  // Each draw's density is pdf() of its direction; radiance/density estimates 4π·2 W·sr⁻¹·m⁻²
  // with the variance of sinθ within a texel only (10⁴ draws: 10⁻³), and the sun, 2.9 % of
  // the map's power in 6 of its 2048 texels, draws its share.
  std::mt19937_64 rng(5);
  std::uniform_real_distribution<double> U(0.0, 1.0);
  double sum = 0.0, sunDraws = 0.0;
  constexpr int kN = 10000;
  for (int i = 0; i < kN; ++i) {
    LightSample ls;
    ASSERT_TRUE(env.sample({0, 0, 0}, {U(rng), U(rng)}, ls));
    EXPECT_NEAR(ls.pdf, env.pdf({}, ls.wi, {}), 1e-9 * ls.pdf);
    sum += ls.Li.sum() / ls.pdf;
    const double th = std::acos(ls.wi.z) / kPi * kH;
    double ph = std::atan2(ls.wi.y, ls.wi.x) - rot;
    ph = (ph - 2.0 * kPi * std::floor(ph / (2.0 * kPi))) / (2.0 * kPi) * kW;
    sunDraws += (ph >= 40 && ph < 43 && th >= 9 && th < 11);
  }
  EXPECT_NEAR(sum / kN, 4.0 * kPi * 2.0, 1e-3 * 4.0 * kPi * 2.0);
  double sunShare = 0.0;
  for (int j = 9; j < 11; ++j)
    sunShare += 3 * 200.0 * 2.0 * kPi / kW * (std::cos(j * kPi / kH) - std::cos((j + 1) * kPi / kH)) / (4.0 * kPi * mean);
  EXPECT_NEAR(sunDraws / kN, sunShare, 4.0 * std::sqrt(sunShare * (1 - sunShare) / kN));
}

TEST(EnvironmentMap, AWhiteSphereAveragedOverItsSurfaceReturnsTheMapsMeanRadiance) {
  // Each sample: a normal n uniform on the sphere, the camera ray straight at that point. The
  // spread is mostly the sphere's own (its sunlit side is bright): σ of the mean over 1.6·10⁵
  // points 0.3 %; bound 1.5 % (5σ).
  const fs::path d = test::tempDir("envmap", "furnace");
  const auto [mean, se] = whiteSphere(envYaml(writeMap(d)), 160000);
  std::printf("white sphere in a sky map: mean radiance %.4f ± %.4f (the map's mean 2)\n", mean, se);
  EXPECT_NEAR(mean, 2.0, 0.015 * 2.0);
  EXPECT_LT(se, 0.004 * 2.0);
}

TEST(EnvironmentMap, UniformSamplingIsUnbiasedButNoisierThanTheMaps) {
  // The same furnace with light samples drawn uniformly over the sphere (sampling: uniform)
  // instead of by the map's radiance × sinθ: the mean is still the map's, 2 (5σ), but the
  // sun patch that holds 44 % of the power on 0.15 % of the sphere is found by chance, so the
  // per-point variance is larger: measured 76× the importance-sampled variance (1.6·10⁵ points,
  // seed 3); asserted > 10×. (A uniform estimate of a peaked map is heavy-tailed, so its
  // standard error is itself uncertain: the mean lies 1.1 of them from 2.)
  const fs::path d = test::tempDir("envmap", "uniform");
  const fs::path map = writeMap(d);
  const int n = 160000;
  const auto [mi, si] = whiteSphere(envYaml(map), n);
  const auto [mu, su] = whiteSphere(envYaml(map, 0.0, "uniform"), n);
  std::printf("white sphere: importance %.4f ± %.4f, uniform %.4f ± %.4f: variance ratio %.2f\n", mi, si, mu, su, su * su / (si * si));
  EXPECT_NEAR(mu, 2.0, 5.0 * su);
  EXPECT_GT(su * su, 10.0 * si * si);
}

TEST(EnvironmentMap, AUniformSkyIsSampledByTheReceiversCosine) {
  // A Lambertian floor (albedo 0.5) under a uniform sky of 4 W/(m²·sr), direct light only. Open,
  // it reflects ρ·L = 2 exactly, and the estimate L·f·cosθ/pdf is constant for samples drawn ∝
  // cosθ: through point-like pixels (fill factor 10⁻⁶, so the camera's weight is the same for
  // every sample) no noise at all (relative error below 10⁻⁶, float rounding), where samples uniform
  // over the sphere waste half their draws below the floor and weight the rest by 2cosθ. With a
  // sphere on it, occlusion adds noise to both: the frame's variance still falls (measured
  // 1.74×, asserted > 1.3×). Frame means agree within 4 combined standard errors.
  const char* scene = R"(
render: {spp: 16, max_bounces: 0}
camera: {position_m: [0, -2, 1.5], look_at_m: [0, 0, 0.2], focal_length_mm: 12}
sensor: {resolution_px: [40, 30], pixel_pitch_um: 200, fill_factor: 1e-6, enabled: false}
materials: {m: {type: lambert, albedo: 0.5}}
)";
  const char* floor = "objects: [{shape: rectangle, size_m: [20, 20], material: m}]\n";
  const char* withSphere = R"(objects:
  - {shape: rectangle, size_m: [20, 20], material: m}
  - {shape: sphere, radius_m: 0.3, material: m, transform: {translate_m: [0, 0, 0.3]}}
)";
  struct Frame {
    double mean, se, var, worstRel;
  };
  auto run = [&](const char* objects, const char* sampling) {
    const test::Built b = test::build(std::string(scene) + objects +
                                      fmt::format("lights: [{{type: environment, radiance_W_per_sr_m2: 4, sampling: {}}}]\n", sampling));
    const IrradianceImage img = test::render(b, 2);
    Frame f{0.0, 0.0, 0.0, 0.0};
    size_t lit = 0;
    for (size_t p = 0; p < img.pixels(); ++p) {
      const double e = img.totalIrradiance(p);
      f.mean += e;
      f.var += img.variance[p];
      if (e > 0.0) {
        f.worstRel = std::max(f.worstRel, std::sqrt(static_cast<double>(img.variance[p])) / e);
        ++lit;
      }
    }
    EXPECT_GT(lit, img.pixels() / 2);
    f.se = std::sqrt(f.var) / img.pixels();
    f.mean /= img.pixels();
    return f;
  };
  const Frame oc = run(floor, "cosine"), ou = run(floor, "uniform");
  const Frame sc = run(withSphere, "cosine"), su = run(withSphere, "uniform");
  std::printf("uniform sky, open floor: cosine %.6g (worst relative error %.1e), uniform %.6g ± %.2g (%.1e); "
              "with a sphere: cosine %.6g ± %.2g, uniform %.6g ± %.2g, variance ratio %.2f\n",
              oc.mean, oc.worstRel, ou.mean, ou.se, ou.worstRel, sc.mean, sc.se, su.mean, su.se, su.var / sc.var);
  EXPECT_LT(oc.worstRel, 1e-6);
  EXPECT_GT(ou.worstRel, 1e-3);
  EXPECT_NEAR(oc.mean, ou.mean, 4.0 * std::hypot(oc.se, ou.se));
  EXPECT_NEAR(sc.mean, su.mean, 4.0 * std::hypot(sc.se, su.se));
  EXPECT_GT(su.var / sc.var, 1.3);
}

TEST(EnvironmentMap, BadMapsAreFileLineErrorsNamingTheKeyAndThePixel) {
  const fs::path d = test::tempDir("envmap", "bad");
  std::vector<float> y(8 * 4, 1.0f);
  y[5] = -1.0f;
  writeFloatChannelsExr((d / "negative.exr").string(), 8, 4, {{"Y", &y}}, "");
  std::vector<float> zero(8 * 4, 0.0f);
  writeFloatChannelsExr((d / "black.exr").string(), 8, 4, {{"Y", &zero}}, "");
  writeFloatChannelsExr((d / "other.exr").string(), 8, 4, {{"Z", &zero}}, "");
  const auto err = [&](const std::string& file) {
    return test::configError(fmt::format("lights: [{{type: environment, radiance_W_per_sr_m2: 1, map: {{file: {}}}}}]",
                                         (d / file).string()));
  };
  EXPECT_NE(err("negative.exr").find("lights.0.map.file: " + (d / "negative.exr").string() +
                                     ": pixel (5, 0) of channel Y is -1: a radiance map holds finite values ≥ 0"),
            std::string::npos)
      << err("negative.exr");
  EXPECT_NE(err("black.exr").find("is black"), std::string::npos);
  EXPECT_NE(err("other.exr").find("has no R, G, B or Y channels"), std::string::npos);
  EXPECT_NE(err("missing.exr").find("lights.0.map.file"), std::string::npos);
  EXPECT_EQ(err("negative.exr").rfind("test.yaml:1:", 0), 0u);
}

}  // namespace camsim

namespace camsim {

TEST(EnvironmentMap, ASunDiscGivesItsIrradianceAndItsRadiance) {
  // A directional light of angular diameter 0.533° and 1000 W/m² at normal incidence is a disc
  // of radiance L = E/(π·sin²α), α = 0.2665°: 1.4713·10⁷ W·sr⁻¹·m⁻². On a plane tilted 40° from
  // it the disc (wholly above the horizon) gives E·cos 40°, as the delta direction does: the
  // frames agree to the cone's spread of cosines (±0.3 % per sample, 10⁻⁴ over the frame).
  // Looking at it through a 200 mm lens (93 px of radius), the disc's pixels read L against an
  // emitter of radiance 1 seen by the same camera.
  const std::string plane = R"(
render: {spp: 16}
camera: {model: pinhole, position_m: [0, -2, 2], look_at_m: [0, 0, 0], up: [0, 0, 1], focal_length_mm: 20}
sensor: {enabled: false, resolution_px: [48, 32], pixel_pitch_um: 20}
materials: {m: {type: lambert, albedo: 0.5}}
objects: [{shape: rectangle, size_m: [4, 4], material: m}]
lights: [{type: directional, direction: [0, 0.6427876, -0.7660444], irradiance_W_per_m2: 1000)";
  const IrradianceImage delta = test::render(test::build(plane + "}]\n"), 2);
  const IrradianceImage disc = test::render(test::build(plane + ", angular_diameter_deg: 0.533}]\n"), 2);
  double worst = 0.0, sum = 0.0;
  for (size_t p = 0; p < delta.pixels(); ++p) {
    const double r = disc.totalIrradiance(p) / delta.totalIrradiance(p);
    worst = std::max(worst, std::abs(r - 1.0));
    sum += r;
  }
  std::printf("sun disc on a plane: mean ratio to the delta sun %.6f, worst pixel %.2e\n", sum / delta.pixels(), worst);
  EXPECT_NEAR(sum / delta.pixels(), 1.0, 2e-4);
  EXPECT_LT(worst, 2e-3);
  const std::string view = R"(
render: {spp: 4}
camera: {model: pinhole, position_m: [0, 0, 0], look_at_m: [0, 1, 0], up: [0, 0, 1], focal_length_mm: 200}
sensor: {enabled: false, resolution_px: [16, 16], pixel_pitch_um: 10}
)";
  const IrradianceImage sun =
      test::render(test::build(view + "lights: [{type: directional, direction: [0, -1, 0], irradiance_W_per_m2: 1000, "
                                      "angular_diameter_deg: 0.533}]\n"), 2);
  const IrradianceImage lamp = test::render(test::build(view + R"(
materials: {lamp: {type: emissive, radiance_W_per_sr_m2: 1}}
objects: [{shape: rectangle, size_m: [4, 4], material: lamp, transform: {rotate_deg: [90, 0, 0], translate_m: [0, 2, 0]}}]
)"), 2);
  const double a = 0.5 * 0.533 * kPi / 180.0, L = 1000.0 / (kPi * std::sin(a) * std::sin(a));
  for (size_t p = 0; p < sun.pixels(); ++p)
    EXPECT_NEAR(sun.totalIrradiance(p) / lamp.totalIrradiance(p), L, 2e-5 * L) << "pixel " << p;
}

}  // namespace camsim
