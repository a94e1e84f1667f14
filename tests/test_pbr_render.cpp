// Physically based materials in rendered frames, against closed forms: a smooth glass slab at
// normal incidence transmits (1 − R)²/(1 − R²) = (1 − R)/(1 + R) with R = ((η − 1)/(η + 1))²
// (the incoherent sum of its inner reflections), band by band for a dispersive glass whose η
// follows Sellmeier's formula; a gold mirror reflects ((n − 1)² + k²)/((n + 1)² + k²) of
// Johnson & Christy's n, k in each band; and a white plastic (a smooth coating over a Lambertian
// base of albedo 1) inside a uniform sky returns the sky's radiance, as energy conservation
// demands.
#include <gtest/gtest.h>

#include <cmath>
#include <string>

#include "scene/geometry.h"
#include "scene/metals.h"
#include "test_util.h"

namespace camsim {
namespace {

// The mean of each band over the frame.
std::vector<double> bandMeans(const IrradianceImage& img) {
  std::vector<double> m(img.bands, 0.0);
  for (size_t p = 0; p < img.pixels(); ++p)
    for (int b = 0; b < img.bands; ++b) m[b] += img.E[p * img.bands + b];
  for (double& v : m) v /= static_cast<double>(img.pixels());
  return m;
}

// A 200 mm pinhole at the origin looking along +y on 64 × 64 px of 10 µm: ±0.09°, normal incidence.
const std::string kNarrow = R"(
camera: {model: pinhole, position_m: [0, 0, 0], look_at_m: [0, 1, 0], up: [0, 0, 1], focal_length_mm: 200}
sensor: {enabled: false, resolution_px: [64, 64], pixel_pitch_um: 10}
)";

// An emitter of radiance 1 filling the view 3 m ahead, and optionally a 5 cm slab of `glass` at 1 m.
std::string slabScene(const std::string& glass, int spp, int bands = 0) {
  return kNarrow + "render: {spp: " + std::to_string(spp) + (bands ? ", bands: " + std::to_string(bands) : "") + "}\n" + R"(
materials: {lamp: {type: emissive, radiance_W_per_sr_m2: 1}, glass: )" +
         glass + R"(}
objects:
  - {shape: rectangle, size_m: [4, 4], material: lamp, transform: {rotate_deg: [90, 0, 0], translate_m: [0, 3, 0]}}
)";
}
constexpr const char* kSlab = "  - {shape: box, size_m: [0.5, 0.05, 0.5], material: glass, transform: {translate_m: [0, 1, 0]}}\n";

}  // namespace

TEST(PbrRender, ASmoothGlassSlabTransmitsOneMinusROverOnePlusR) {
  // η = 1.5: R = 0.04, T = 0.96/1.04 = 0.923077. Each path either gets through (weight 1) or
  // not: a Bernoulli of σ = √(T(1 − T)) = 0.27 over 64²·256 = 1.05·10⁶ paths, 2.6·10⁻⁴; bound 5σ.
  const std::string scene = slabScene("{type: dielectric, ior: 1.5}", 256);
  const std::vector<double> open = bandMeans(test::render(test::build(scene), 2));
  const std::vector<double> through = bandMeans(test::render(test::build(scene + kSlab), 2));
  ASSERT_EQ(open.size(), 1u);  // a grey scene: one band
  const double R = 0.04, T = (1.0 - R) / (1.0 + R);
  std::printf("glass slab: T = %.6f (closed form %.6f)\n", through[0] / open[0], T);
  EXPECT_NEAR(through[0] / open[0], T, 1.3e-3);
}

TEST(PbrRender, ADispersiveSlabTransmitsEachBandByItsOwnIndex) {
  // N-BK7 by SCHOTT's Sellmeier coefficients over 16 bands of 380–730 nm: η from 1.5337 to
  // 1.5128, T from 0.9203 to 0.9237. A path refracting into the glass keeps one band, chosen in
  // proportion to 1 − F, weighted by the band count: each band's T is unbiased, with σ ≈
  // √(16·T)/√N = 1.9·10⁻³ over N = 64²·1024 paths (bound 4.5σ), and the bands' mean as a grey slab's.
  const std::string yaml = slabScene("{type: dielectric, ior: N-BK7}", 1024, 16);
  const test::Built openB = test::build(yaml), slabB = test::build(yaml + kSlab);
  ASSERT_EQ(slabB.grid.bands(), 16);
  const std::vector<double> open = bandMeans(test::render(openB, 2)), through = bandMeans(test::render(slabB, 2));
  double meanT = 0.0, meanWant = 0.0, worst = 0.0;
  for (int b = 0; b < 16; ++b) {
    const double l2 = std::pow(slabB.grid.centre_nm(b) * 1e-3, 2);
    const double n = std::sqrt(1.0 + 1.03961212 * l2 / (l2 - 0.00600069867) + 0.231792344 * l2 / (l2 - 0.0200179144) +
                               1.01046945 * l2 / (l2 - 103.560653));
    const double R = std::pow((n - 1.0) / (n + 1.0), 2), want = (1.0 - R) / (1.0 + R), got = through[b] / open[b];
    meanT += got / 16.0;
    meanWant += want / 16.0;
    worst = std::max(worst, std::abs(got - want));
    EXPECT_NEAR(got, want, 8.5e-3) << "band " << b << " at " << slabB.grid.centre_nm(b) << " nm, n = " << n;
  }
  std::printf("dispersive slab: mean T %.5f (closed form %.5f), worst band %.2e\n", meanT, meanWant, worst);
  EXPECT_NEAR(meanT, meanWant, 1e-3);
}

TEST(PbrRender, AGoldMirrorReflectsTheFresnelReflectanceOfItsTabulatedIndex) {
  // The camera sees an emitter behind it in a smooth gold mirror 1 m ahead, against seeing the
  // emitter directly: each band's ratio is R = ((n − 1)² + k²)/((n + 1)² + k²) of the band's
  // mean n and k (Johnson & Christy 1972), within float rounding: the mirror is a delta and the
  // emitter uniform, so there is no sampling noise.
  const std::string head = kNarrow + "render: {spp: 4, bands: 16}\n";
  const std::string mirror = head + R"(
materials: {lamp: {type: emissive, radiance_W_per_sr_m2: 1}, gold: {type: conductor, metal: Au, roughness: 0}}
objects:
  - {shape: rectangle, size_m: [4, 4], material: lamp, transform: {rotate_deg: [-90, 0, 0], translate_m: [0, -1, 0]}}
  - {shape: rectangle, size_m: [1, 1], material: gold, transform: {rotate_deg: [90, 0, 0], translate_m: [0, 1, 0]}}
)";
  const std::string direct = head + R"(
materials: {lamp: {type: emissive, radiance_W_per_sr_m2: 1}}
objects:
  - {shape: rectangle, size_m: [4, 4], material: lamp, transform: {rotate_deg: [90, 0, 0], translate_m: [0, 2, 0]}}
)";
  const test::Built mb = test::build(mirror);
  const std::vector<double> seen = bandMeans(test::render(mb, 2)), lamp = bandMeans(test::render(test::build(direct), 2));
  const MetalIndex au = *tabulatedMetal("Au");
  for (int b = 0; b < 16; ++b) {
    const double lo = mb.grid.lower_nm(b), hi = mb.grid.upper_nm(b);
    const double n = au.n.integral(lo, hi) / (hi - lo), k = au.k.integral(lo, hi) / (hi - lo);
    const double R = ((n - 1) * (n - 1) + k * k) / ((n + 1) * (n + 1) + k * k);
    EXPECT_NEAR(seen[b] / lamp[b], R, 2e-6) << "band " << b << " at " << mb.grid.centre_nm(b) << " nm";
  }
  // Gold's colour: red light reflects far more than blue.
  EXPECT_GT(seen[14] / lamp[14], 0.9);
  EXPECT_LT(seen[2] / lamp[2], 0.45);
}

TEST(PbrRender, WhitePlasticInAUniformSkyReturnsTheSkysRadiance) {
  // A sphere of albedo 1 under a smooth η = 1.5 coating, filling a 4 mm pinhole's view from 3 m,
  // in a sky of radiance 1: the coating reflects F, passes 1 − F in and out, and the light
  // bouncing under it is all returned (the base absorbs nothing), so the exitance is the
  // irradiance and the frame is the open sky's. σ of the frame mean 3·10⁻⁴ (measured over seeds);
  // bound 1.5·10⁻³. A rough coating loses what its microfacets' masking hides: less, never more.
  const std::string head = R"(
render: {spp: 64}
camera: {model: pinhole, position_m: [0, -3, 0], look_at_m: [0, 0, 0], up: [0, 0, 1], focal_length_mm: 4}
sensor: {enabled: false, resolution_px: [64, 64], pixel_pitch_um: 10}
lights: [{type: environment, radiance_W_per_sr_m2: 1}]
)";
  const double sky = bandMeans(test::render(test::build(head), 2))[0];
  auto plastic = [&](double roughness) {
    const std::string yaml = head + "materials: {white: {type: plastic, albedo: 1, ior: 1.5, roughness: " + std::to_string(roughness) +
                             "}}\nobjects: [{shape: sphere, radius_m: 0.5, material: white}]\n";
    return bandMeans(test::render(test::build(yaml), 2))[0] / sky;
  };
  const double smooth = plastic(0.0), rough = plastic(0.6);
  std::printf("white plastic in a white sky: smooth coating %.5f, rough %.5f\n", smooth, rough);
  EXPECT_NEAR(smooth, 1.0, 1.5e-3);
  EXPECT_LT(rough, 1.0);
  EXPECT_GT(rough, 0.9);
}

}  // namespace camsim

namespace camsim {

TEST(PbrRender, BadMaterialKeysAreErrorsNamingTheKey) {
  struct Case {
    const char* yaml;
    const char* message;
  };
  const Case cases[] = {
      {"materials: {m: {type: conductor, metal: Au, n: 0.2}}", "materials.m: a conductor takes metal (Ag, Al, Au, Cu) or its n and k spectra"},
      {"materials: {m: {type: conductor}}", "materials.m: a conductor takes metal"},
      {"materials: {m: {type: conductor, metal: Pt}}", "materials.m.metal: 'Pt' is not one of: Ag, Al, Au, Cu"},
      {"materials: {m: {type: conductor, metal: Au, roughness: 1.5}}", "materials.m.roughness: out of range"},
      {"materials: {m: {type: dielectric, ior: crown}}", "materials.m.ior: 'crown' is not a known glass"},
      {"materials: {m: {type: dielectric, ior: 0.1}}", "materials.m.ior: out of range"},
      {"materials: {m: {type: dielectric, ior: {sellmeier: {B: [1, 0, 0], C_um2: [0.25, 0, 0]}}}}",
       "materials.m.ior: the formula has a pole at 500 nm"},
      {"materials: {m: {type: plastic, ior: N-BK7}}", "materials.m.ior: a plastic's coating takes a constant index"},
      {"materials: {m: {type: conductor, n: {tabulated: [[400, 1], [600, 1]]}, k: 3}}",
       "materials.m.n.tabulated: the table covers 400–600 nm but the render's wavelength grid is 380–730 nm"},
  };
  for (const Case& c : cases) {
    const std::string e = test::configError(std::string(c.yaml) + "\nobjects: [{shape: sphere, radius_m: 1, material: m}]");
    EXPECT_NE(e.find(c.message), std::string::npos) << c.yaml << "\n -> " << e;
    EXPECT_EQ(e.rfind("test.yaml:", 0), 0u) << e;  // file:line:column first
  }
}

}  // namespace camsim

namespace camsim {

TEST(PbrRender, AnisotropicRoughnessRunsAlongTheSurfacesUDirection) {
  // The shading frame of an anisotropic material takes its x axis from ∂p/∂u: a rectangle's
  // local x axis as its transform turns it, and a sphere's φ direction about its local z axis.
  const test::Built b = test::build(R"(
materials: {brushed: {type: conductor, metal: Al, roughness: [0.1, 0.5]}}
objects:
  - {shape: rectangle, size_m: [1, 1], material: brushed, transform: {rotate_deg: [0, 0, 30], translate_m: [0, 0, 0]}}
  - {shape: sphere, radius_m: 0.5, material: brushed, transform: {rotate_deg: [90, 0, 0], translate_m: [3, 0, 0]}}
)");
  EXPECT_TRUE(b.scene->materials()[0].anisotropic());
  SurfaceHit hit;
  ASSERT_TRUE(b.scene->intersect({0.1, 0.05, 1.0}, {0, 0, -1}, 1e9, hit));
  const glm::dvec3 u = glm::normalize(hit.dpdu);
  EXPECT_NEAR(u.x, std::cos(30.0 * kPi / 180.0), 1e-6);
  EXPECT_NEAR(u.y, std::sin(30.0 * kPi / 180.0), 1e-6);
  EXPECT_NEAR(u.z, 0.0, 1e-9);
  // The sphere turned 90° about x: its local z axis is the world's −y, so at its top (on its
  // equator) u is along ±x, perpendicular to both the normal and −y.
  ASSERT_TRUE(b.scene->intersect({3.0, 0.0, 5.0}, {0, 0, -1}, 1e9, hit));
  const glm::dvec3 v = glm::normalize(hit.dpdu);
  EXPECT_NEAR(std::abs(glm::dot(v, hit.ns)), 0.0, 1e-9);
  EXPECT_NEAR(std::abs(glm::dot(v, glm::dvec3(0, 1, 0))), 0.0, 1e-9);
  EXPECT_NEAR(std::abs(v.x), 1.0, 1e-9);
}

}  // namespace camsim
