// Direct lighting against closed forms: inverse-square falloff, Lambert's cosine law,
// spot cones, directional irradiance, and area lights (rectangle form factor, sphere cap).
#include <gtest/gtest.h>
#include <fmt/format.h>

#include <cmath>

#include "scene/geometry.h"
#include "test_util.h"

namespace camsim {
namespace {

// Radiance seen along a ray that ends on the z = 0 plane at point q, from above.
// The eye sits `eyeHeight` above the plane, below every light of these scenes.
double radianceAt(const test::Built& b, const glm::dvec3& q, int samples = 1, double* stderrOut = nullptr,
                  double eyeHeight = 0.005) {
  const PathIntegrator integ(*b.scene, {0, 3});
  const glm::dvec3 eye = q + glm::dvec3(0.3, -0.2, 1.0) * eyeHeight;
  const test::RadianceStats r = test::sampleRadiance(integ, eye, glm::normalize(q - eye), samples, 3, 17);
  if (stderrOut) *stderrOut = r.se;
  return r.mean;
}

std::string planeWith(const std::string& light, double rho = 0.6, double size_m = 1000.0) {
  return fmt::format(R"(
materials: {{m: {{type: lambert, albedo: {}}}}}
objects: [{{shape: rectangle, size_m: [{}, {}], material: m}}]
lights: [{}]
)", rho, size_m, size_m, light);
}

}  // namespace

TEST(PointLight, LambertPlaneFollowsInverseSquareAndCosineLaws) {
  // E = I·cosθ/r², L = ρE/π (Lambert). Direct light of a delta source is exact: no noise.
  const double I = 2.5, rho = 0.6;
  for (double h : {0.01, 1.0, 100.0}) {
    const test::Built b = test::build(planeWith(fmt::format(
        "{{type: point, position_m: [0, 0, {}], intensity_W_per_sr: {}}}", h, I), rho, 15.0 * h));
    for (double thetaDeg : {0.0, 30.0, 60.0, 80.0}) {
      const double off = h * std::tan(thetaDeg * kPi / 180.0);
      const double r2 = h * h + off * off, cosT = h / std::sqrt(r2);
      const double expected = rho / kPi * I * cosT / r2;
      EXPECT_NEAR(radianceAt(b, {off, 0.0, 0.0}), expected, 1e-5 * expected)
          << "h " << h << " theta " << thetaDeg;
    }
  }
}

TEST(PointLight, PowerAndPhotometricInputsConvert) {
  // I = P/(4π); I[cd] = I[W/sr]·K; E at d on axis = I/d².
  auto value = [](const std::string& l) { return test::configFrom(planeWith(l)).scene.lights[0].intensity_W_per_sr; };
  EXPECT_NEAR(value("{type: point, power_W: 12.566370614359172}"), 1.0, 1e-12);
  EXPECT_NEAR(value("{type: point, spectrum: {monochromatic_nm: 555}, intensity_cd: 683}"), 1.0, 1e-9);
  EXPECT_NEAR(value("{type: point, spectrum: {monochromatic_nm: 555}, illuminance_lux: 683, distance_m: 2}"), 4.0, 1e-9);
  EXPECT_NEAR(value(fmt::format("{{type: point, spectrum: {{monochromatic_nm: 555}}, power_lm: {:.17g}}}",
                                683.0 * 4.0 * kPi)), 1.0, 1e-9);
}

TEST(SpotLight, FullInsideInnerConeZeroOutsideOuter) {
  const test::Built b = test::build(planeWith(
      "{type: spot, position_m: [0, 0, 1], direction: [0, 0, -1], intensity_W_per_sr: 1, "
      "inner_angle_deg: 20, outer_angle_deg: 30}"));
  const double rho = 0.6;
  const double in = std::tan(10.0 * kPi / 180.0), r2 = 1.0 + in * in;
  EXPECT_NEAR(radianceAt(b, {in, 0, 0}), rho / kPi / r2 / std::sqrt(r2), 1e-6 * rho / kPi);
  EXPECT_EQ(radianceAt(b, {std::tan(31.0 * kPi / 180.0), 0, 0}), 0.0);
  // Half-way in cosθ between the cones the intensity is half.
  const double c = 0.5 * (std::cos(20.0 * kPi / 180.0) + std::cos(30.0 * kPi / 180.0));
  const double x = std::sqrt(1.0 - c * c) / c, rr = 1.0 + x * x;
  EXPECT_NEAR(radianceAt(b, {x, 0, 0}), 0.5 * rho / kPi * c / rr, 1e-5 * rho / kPi);
}

TEST(DirectionalLight, IrradianceScalesWithCosine) {
  for (double deg : {0.0, 45.0, 89.0}) {
    const double t = deg * kPi / 180.0;
    const test::Built b = test::build(planeWith(fmt::format(
        "{{type: directional, direction: [{}, 0, {}], irradiance_W_per_m2: 100}}", std::sin(t), -std::cos(t))));
    EXPECT_NEAR(radianceAt(b, {0.2, 0.1, 0}), 0.6 / kPi * 100.0 * std::cos(t), 1e-4) << deg;
  }
}

TEST(AreaLight, RectangleMatchesTheParallelRectangleFormFactor) {
  // Point below the centre of an a×b emitter at height h: E = π·L·F with F = 4·F_corner and
  // F_corner = (1/2π)[A/√(1+A²)·atan(B/√(1+A²)) + B/√(1+B²)·atan(A/√(1+B²))], A = a/2h, B = b/2h
  // (Howell, A Catalog of Radiation Heat Transfer Configuration Factors, B-3).
  const double a = 0.6, bb = 0.4, h = 0.5, L = 10.0, rho = 0.6;
  const test::Built b = test::build(planeWith(fmt::format(
      "{{type: rectangle, size_m: [{}, {}], radiance_W_per_sr_m2: {}, "
      "transform: {{rotate_deg: [180, 0, 0], translate_m: [0, 0, {}]}}}}", a, bb, L, h)));
  const double A = a / (2 * h), B = bb / (2 * h);
  const double Fc = (A / std::sqrt(1 + A * A) * std::atan(B / std::sqrt(1 + A * A)) +
                     B / std::sqrt(1 + B * B) * std::atan(A / std::sqrt(1 + B * B))) / (2 * kPi);
  const double expected = rho / kPi * kPi * L * 4.0 * Fc;
  double se = 0.0;
  const double got = radianceAt(b, {0, 0, 0}, 40000, &se);
  EXPECT_NEAR(got, expected, 4.0 * se + 1e-4 * expected);
  EXPECT_LT(se, 0.01 * expected);
}

TEST(AreaLight, SphereIrradianceIsPiLTimesSinSquaredHalfAngle) {
  // A Lambertian sphere of radius R at distance d, wholly above the horizon: E = π·L·(R/d)².
  const double R = 0.2, d = 1.5, L = 3.0, rho = 0.6;
  const test::Built b = test::build(planeWith(fmt::format(
      "{{type: sphere, position_m: [0, 0, {}], radius_m: {}, radiance_W_per_sr_m2: {}}}", d, R, L)));
  double se = 0.0;
  const double got = radianceAt(b, {0, 0, 0}, 20000, &se);
  const double expected = rho / kPi * kPi * L * (R / d) * (R / d);
  EXPECT_NEAR(got, expected, 4.0 * se + 1e-4 * expected);
  // Power input: P = π·L·4πR².
  const Config c = test::configFrom(planeWith(fmt::format(
      "{{type: sphere, radius_m: {}, power_W: {}}}", R, kPi * L * 4 * kPi * R * R)));
  EXPECT_NEAR(c.scene.lights[0].radiance_W_per_sr_m2, L, 1e-9);
}

TEST(AreaLight, FarTinySphereKeepsPrecision) {
  // A sun-like disc: R/d = 4.65e-3 rad; E = π·L·(R/d)² must survive 1 − cosθmax ≈ 1e-5.
  const double R = 6.96e8 * 1e-6, d = 1.496e11 * 1e-6, L = 2.0e7;
  const test::Built b = test::build(planeWith(fmt::format(
      "{{type: sphere, position_m: [0, 0, {}], radius_m: {}, radiance_W_per_sr_m2: {}}}", d, R, L)));
  double se = 0.0;
  const double got = radianceAt(b, {0, 0, 0}, 2000, &se);
  const double expected = 0.6 / kPi * kPi * L * (R / d) * (R / d);
  EXPECT_NEAR(got, expected, 1e-3 * expected);
}

}  // namespace camsim

namespace camsim {

namespace {
// The solid angle of an a × b rectangle seen from a point at height h above one of its corners:
// Ω = arcsin(a·b / √((a² + h²)(b² + h²))) (e.g. Mathar, "Solid angle of a rectangular plate", 2014).
double cornerSolidAngle(double a, double b, double h) { return std::asin(a * b / std::sqrt((a * a + h * h) * (b * b + h * h))); }
}  // namespace

TEST(AreaLight, RectangleSamplesAreUniformInItsSolidAngle) {
  // A 0.6 × 0.4 m emitter facing down, 0.15 m above a point under its corner: every sample's
  // density is 1/Ω with Ω from the closed form, every sampled point lies on the emitter, and the
  // samples fall into a 4 × 4 grid of cells in proportion to each cell's solid angle (∫cosθ/r² dA
  // by a 200² midpoint rule here): each cell's count within 4.5σ of its binomial mean.
  const double a = 0.6, bb = 0.4, h = 0.15;
  const test::Built b = test::build(fmt::format(
      "lights: [{{type: rectangle, size_m: [{}, {}], radiance_W_per_sr_m2: 1, "
      "transform: {{rotate_deg: [180, 0, 0], translate_m: [0, 0, {}]}}}}]\n", a, bb, h));
  const Light& l = b.scene->lights()[0];
  // Under the corner at (−a/2, +b/2) (the emitter's frame is flipped about x).
  const glm::dvec3 p{-a / 2, bb / 2, 0.0};
  const double omega = cornerSolidAngle(a, bb, h);
  constexpr int kCells = 4, kN = 200000;
  std::vector<double> expected(kCells * kCells, 0.0);
  const int q = 200;
  for (int i = 0; i < q; ++i)
    for (int j = 0; j < q; ++j) {
      const double x = -a / 2 + (i + 0.5) * a / q, y = -bb / 2 + (j + 0.5) * bb / q;
      const glm::dvec3 d = glm::dvec3{x, y, h} - p;
      const double r2 = glm::dot(d, d);
      expected[(i * kCells / q) * kCells + j * kCells / q] += h / std::sqrt(r2) / r2 * (a / q) * (bb / q);
    }
  double total = 0.0;
  for (double e : expected) total += e;
  EXPECT_NEAR(total, omega, 1e-4 * omega);  // the quadrature agrees with the closed form
  std::vector<int> count(kCells * kCells, 0);
  for (int n = 0; n < kN; ++n) {
    Sampler s(2, 99, static_cast<uint32_t>(n));
    LightSample ls;
    ASSERT_TRUE(l.sample(p, s.next2D(), ls));
    ASSERT_NEAR(ls.pdf, 1.0 / omega, 1e-9 / omega);
    ASSERT_NEAR(ls.point.z, h, 1e-12);
    ASSERT_NEAR(l.pdf(p, ls.wi, ls.point), ls.pdf, 1e-9 * ls.pdf);
    const int ci = std::clamp(static_cast<int>((ls.point.x + a / 2) / a * kCells), 0, kCells - 1);
    const int cj = std::clamp(static_cast<int>((ls.point.y + bb / 2) / bb * kCells), 0, kCells - 1);
    ++count[ci * kCells + cj];
  }
  for (int c = 0; c < kCells * kCells; ++c) {
    const double f = expected[c] / total, mean = f * kN, sd = std::sqrt(kN * f * (1 - f));
    EXPECT_NEAR(count[c], mean, 4.5 * sd) << "cell " << c;
  }
}

TEST(AreaLight, SolidAngleSamplingIsUnbiasedAndQuieterThanAreaBesideALargeEmitter) {
  // A 2 × 2 m emitter 0.1 m above the plane; the point 0.2 m beyond its edge, where the distance
  // and the emitter's cosine vary most over it. The reference is Howell's corner factor (B-3:
  // F_c(a, b) = (1/2π)[A/√(1+A²)·atan(B/√(1+A²)) + B/√(1+B²)·atan(A/√(1+B²))], A = a/h, B = b/h)
  // by superposition: 2·F_c(2.2, 1) − 2·F_c(0.2, 1). Both samplings agree with it (with MIS
  // against the BSDF's cosine samples); measured standard errors at 4·10⁴ samples 7·10⁻⁵ (solid
  // angle) and 4.4·10⁻⁴ (area): ratio 6.2, asserted > 3. (Under the emitter's centre the cosine
  // samples already cover it and the ratio is 1.35.)
  const double a = 2.0, h = 0.1, L = 1.0, rho = 0.6;
  const auto yaml = [&](const char* sampling) {
    return planeWith(fmt::format("{{type: rectangle, size_m: [{}, {}], radiance_W_per_sr_m2: {}, sampling: {}, "
                                 "transform: {{rotate_deg: [180, 0, 0], translate_m: [0, 0, {}]}}}}", a, a, L, sampling, h));
  };
  const auto Fc = [&](double w, double l) {
    const double A = w / h, B = l / h;
    return (A / std::sqrt(1 + A * A) * std::atan(B / std::sqrt(1 + A * A)) +
            B / std::sqrt(1 + B * B) * std::atan(A / std::sqrt(1 + B * B))) / (2 * kPi);
  };
  const double expected = rho * L * (2.0 * Fc(2.2, 1.0) - 2.0 * Fc(0.2, 1.0));
  double seSolid = 0.0, seArea = 0.0;
  const glm::dvec3 q{1.2, 0.0, 0.0};
  const double solid = radianceAt(test::build(yaml("solid_angle")), q, 40000, &seSolid);
  const double area = radianceAt(test::build(yaml("area")), q, 40000, &seArea);
  std::printf("beside a 2 m emitter 0.1 m up: solid angle %.5f ± %.5f, area %.5f ± %.5f, expected %.5f (ratio of errors %.2f)\n",
              solid, seSolid, area, seArea, expected, seArea / seSolid);
  EXPECT_NEAR(solid, expected, 4.0 * seSolid + 1e-4 * expected);
  EXPECT_NEAR(area, expected, 4.0 * seArea + 1e-4 * expected);
  EXPECT_GT(seArea, 3.0 * seSolid);
}

TEST(AreaLight, SmallSphereLampIsNeverShadowedByItself) {
  // A 5 cm lamp 3.5 m up and 3 m aside from the lit point: every light sample lies on the cap the
  // point sees, so no shadow ray may end on the lamp itself. Its shadow ray used to end short
  // along the ray, from the origin lifted off the floor, and grazed the sphere before samples
  // near its silhouette, which came back black (2 of these 10⁵ before the fix). Now none may; the mean
  // meets E = π·L·(R/d)²·cosθ (wholly above the horizon) within 4 standard errors and 10⁻⁵.
  const double R = 0.05, h = 3.5, x = 3.0, L = 2000.0, rho = 0.6;
  const test::Built b = test::build(planeWith(
      fmt::format("{{type: sphere, position_m: [{}, 0.4, {}], radius_m: {}, radiance_W_per_sr_m2: {}}}", x, h, R, L)));
  const PathIntegrator integ(*b.scene, {0, 3});
  const glm::dvec3 q(0.0, 0.4, 0.0), eye = q + glm::dvec3(0.003, -0.002, 0.01);
  const glm::dvec3 dir = glm::normalize(q - eye);
  const int n = 100000;
  const test::RadianceStats r = test::sampleRadiance(integ, eye, dir, n, 11, 3);
  EXPECT_EQ(r.zeros, 0) << "of " << n;
  const double d2 = x * x + h * h;
  const double expected = rho / kPi * kPi * L * R * R / d2 * (h / std::sqrt(d2));
  EXPECT_NEAR(r.mean, expected, 4.0 * r.se + 1e-5 * expected) << "se " << r.se;
}

}  // namespace camsim
