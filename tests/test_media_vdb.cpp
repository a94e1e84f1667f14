// Heterogeneous media from OpenVDB grids the test writes itself: on a constant grid, spectral
// delta tracking (camera and bounce rays) and ratio tracking (shadow rays) must give what the
// homogeneous medium gives, and the closed forms: the single-scattering radiance of a beam seen
// from the side, band by band, and an albedo-1 furnace; along a density ramp, ratio tracking
// must give Beer–Lambert's exp(−σ_a·∫ρ ds). Bad grids are file:line errors naming the grid.
#include <gtest/gtest.h>

#include <cmath>
#include <openvdb/io/File.h>
#include <openvdb/openvdb.h>
#include <string>

#include "test_util.h"

namespace camsim {
namespace {

// A grid of n³ voxels of edge vs (m), voxel (i, j, k) centred at corner + (i, j, k)·vs, each of
// density rho(i, j, k); written to `path` as grid `name`.
template <class F>
void writeGrid(const std::string& path, const std::string& name, int nx, int ny, int nz, double vs, openvdb::Vec3d corner,
               F rho) {
  openvdb::initialize();
  auto g = openvdb::FloatGrid::create(0.0f);
  g->setName(name);
  auto xf = openvdb::math::Transform::createLinearTransform(vs);
  xf->postTranslate(corner);
  g->setTransform(xf);
  auto acc = g->getAccessor();
  for (int k = 0; k < nz; ++k)
    for (int j = 0; j < ny; ++j)
      for (int i = 0; i < nx; ++i) acc.setValue({i, j, k}, static_cast<float>(rho(i, j, k)));
  openvdb::io::File f(path);
  f.write({g});
  f.close();
}


const std::string kNarrow = R"(
camera: {model: pinhole, position_m: [0, 0, 0], look_at_m: [0, 1, 0], up: [0, 0, 1], focal_length_mm: 200}
sensor: {enabled: false, resolution_px: [64, 64], pixel_pitch_um: 10}
)";

// A constant grid of density 1 over [−0.4, 0.4] × [1.5, 2.5] × [−0.4, 0.4] m (voxel centres),
// 5 cm voxels: trilinear density is exactly 1 inside the hull of the centres.
std::string constantGrid() {
  static const std::string path = [] {
    const auto d = test::tempDir("media_vdb", "constant");
    const std::string p = (d / "one.vdb").string();
    writeGrid(p, "density", 17, 21, 17, 0.05, {-0.4, 1.5, -0.4}, [](int, int, int) { return 1.0; });
    return p;
  }();
  return path;
}

}  // namespace

TEST(MediaVdb, AConstantGridScattersAsTheHomogeneousMediumAndTheClosedForm) {
  // The side view of Media.SingleScatteringOfACollimatedBeamSeenFromTheSide: a beam along +x
  // through a fog box 0.4 m wide, seen across its w = 0.5 m at a = 0.2 m from where it entered:
  // L = σs·p(90°)·E·e^{−σt·a}·(1 − e^{−σt·w})/σt, 8 bands of σs from 0.9 to 0.2 m⁻¹, σa 0.1 m⁻¹,
  // g = 0.6. The grid's medium is the same coefficients per unit density on a grid of 1s:
  // delta tracking along the line of sight, ratio tracking toward the sun. Each band within 5
  // combined standard errors of the homogeneous render, and within 5 of the closed form (+10⁻⁵
  // for the view's second-order terms, as there).
  const std::string coeff = "sigma_s_per_m: {tabulated: [[380, 0.9], [730, 0.2]]}, sigma_a_per_m: 0.1, g: 0.6";
  const auto scene = [&](const std::string& medium) {
    return kNarrow + "render: {spp: 256, bands: 8, max_bounces: 0}\nmedia: {fog: {" + coeff + medium + R"(}}
lights: [{type: directional, direction: [1, 0, 0], irradiance_W_per_m2: 1}]
objects:
  - {shape: box, size_m: [0.4, 0.5, 0.4], material: none, interior_medium: fog, transform: {translate_m: [0, 2, 0]}}
)";
  };
  const std::string cal = kNarrow + R"(
render: {spp: 4, bands: 8}
materials: {lamp: {type: emissive, radiance_W_per_sr_m2: 1}}
objects:
  - {shape: rectangle, size_m: [4, 4], material: lamp, transform: {rotate_deg: [90, 0, 0], translate_m: [0, 3, 0]}}
)";
  const test::Built calB = test::build(cal), homB = test::build(scene("")),
                    hetB = test::build(scene(", density: {file: " + constantGrid() + "}"));
  ASSERT_TRUE(hetB.scene->media()[0].heterogeneous());
  const test::BandStats lamp = test::bandStats(test::render(calB, 2)), hom = test::bandStats(test::render(homB, 2)),
                  het = test::bandStats(test::render(hetB, 2));
  const double g = 0.6, p90 = (1.0 - g * g) / (4.0 * 3.14159265358979323846 * std::pow(1.0 + g * g, 1.5));
  for (int b = 0; b < 8; ++b) {
    const double lo = hetB.grid.lower_nm(b), hi = hetB.grid.upper_nm(b);
    double want = 0.0;
    for (int i = 0; i < 400; ++i) {
      const double nm = lo + (hi - lo) * (i + 0.5) / 400.0, ss = 0.9 - 0.7 * (nm - 380.0) / 350.0, st = ss + 0.1;
      want += ss * p90 * std::exp(-st * 0.2) * (1.0 - std::exp(-st * 0.5)) / st / 400.0;
    }
    const double h = hom.mean[b] / lamp.mean[b], v = het.mean[b] / lamp.mean[b];
    const double sh = hom.se[b] / lamp.mean[b], sv = het.se[b] / lamp.mean[b];
    std::printf("band %d: closed form %.6f, homogeneous %.6f +- %.6f, grid %.6f +- %.6f\n", b, want, h, sh, v, sv);
    EXPECT_NEAR(v, h, 5.0 * std::hypot(sh, sv)) << "band " << b;
    EXPECT_NEAR(v, want, 5.0 * sv + 1e-5 * want) << "band " << b;
  }
}

TEST(MediaVdb, AConstantGridFurnaceReturnsTheSkysRadiance) {
  // An albedo-1 medium (σs 1 to 6 m⁻¹ per unit density, g = 0.5) on the grid of 1s, inside a
  // sphere of 0.35 m in a uniform sky: every band returns the sky's radiance (energy conservation).
  const std::string open = kNarrow + "render: {spp: 4, bands: 4}\nlights: [{type: environment, radiance_W_per_sr_m2: 1}]\n";
  const std::string ball = kNarrow + R"(
render: {spp: 64, bands: 4, max_bounces: 1000}
lights: [{type: environment, radiance_W_per_sr_m2: 1}]
media: {cloud: {sigma_s_per_m: {tabulated: [[380, 1], [730, 6]]}, g: 0.5, density: {file: )" +
                           constantGrid() + R"(}}}
objects:
  - {shape: sphere, radius_m: 0.35, material: none, interior_medium: cloud, transform: {translate_m: [0, 2, 0]}}
)";
  const test::BandStats sky = test::bandStats(test::render(test::build(open), 2)), seen = test::bandStats(test::render(test::build(ball), 2));
  for (int b = 0; b < 4; ++b) {
    const double got = seen.mean[b] / sky.mean[b], se = seen.se[b] / sky.mean[b];
    std::printf("grid furnace band %d: %.5f +- %.5f\n", b, got, se);
    EXPECT_NEAR(got, 1.0, 5.0 * se) << "band " << b;
    EXPECT_LT(se, 5e-3) << "band " << b;
  }
}

TEST(MediaVdb, RatioTrackingThroughADensityRampGivesBeerLambert) {
  // A pure absorber (σa = 3 m⁻¹ per unit density) whose density rises linearly along y, ρ = 2·(y −
  // 1.5) over voxel centres from y = 1.5 to 2.5 m (trilinear reproduces it exactly), inside a box
  // from y = 1.75 to 2.25: the camera ray's transmittance is exp(−σa·∫ρ dy) = exp(−3·0.5) (∫ρ dy
  // = 2·∫(y − 1.5)dy over [1.75, 2.25] = 0.5). Ratio tracking estimates it without bias: 5σ.
  const auto d = test::tempDir("media_vdb", "ramp");
  const std::string path = (d / "ramp.vdb").string();
  writeGrid(path, "density", 9, 21, 9, 0.05, {-0.2, 1.5, -0.2}, [](int, int j, int) { return 2.0 * 0.05 * j; });
  const std::string base = kNarrow + R"(
render: {spp: 16}
materials: {lamp: {type: emissive, radiance_W_per_sr_m2: 1}}
objects:
  - {shape: rectangle, size_m: [4, 4], material: lamp, transform: {rotate_deg: [90, 0, 0], translate_m: [0, 3, 0]}}
)";
  const std::string slab = "  - {shape: box, size_m: [0.3, 0.5, 0.3], material: none, interior_medium: ink, transform: {translate_m: [0, 2, 0]}}\n"
                           "media: {ink: {sigma_a_per_m: 3, density: {file: " + path + "}}}\n";
  const test::BandStats open = test::bandStats(test::render(test::build(base), 2)), through = test::bandStats(test::render(test::build(base + slab), 2));
  const double got = through.mean[0] / open.mean[0], se = through.se[0] / open.mean[0];
  std::printf("ramp: T = %.6f +- %.6f (closed form %.6f)\n", got, se, std::exp(-1.5));
  EXPECT_NEAR(got, std::exp(-1.5), 5.0 * se);
  EXPECT_GT(se, 0.0);
  std::filesystem::remove_all(d);
}

TEST(MediaVdb, BadGridsAreFileLineErrors) {
  const auto d = test::tempDir("media_vdb", "bad");
  const std::string good = (d / "good.vdb").string(), neg = (d / "neg.vdb").string(), vec = (d / "vec.vdb").string(),
                    junk = (d / "junk.vdb").string();
  writeGrid(good, "density", 2, 2, 2, 0.1, {0, 0, 0}, [](int, int, int) { return 1.0; });
  const std::string big = (d / "big.vdb").string();  // 2 voxels of 100 m: a 346 m diagonal
  writeGrid(big, "density", 2, 2, 2, 100.0, {0, 0, 0}, [](int, int, int) { return 1.0; });
  writeGrid(neg, "density", 2, 2, 2, 0.1, {0, 0, 0}, [](int i, int, int) { return i ? -1.0 : 1.0; });
  {
    auto g = openvdb::Vec3SGrid::create();
    g->setName("density");
    g->getAccessor().setValue({0, 0, 0}, openvdb::Vec3s(1, 0, 0));
    openvdb::io::File f(vec);
    f.write({g});
    f.close();
  }
  { std::ofstream(junk) << "not a grid"; }
  struct Case {
    std::string yaml, message;
  };
  const std::vector<Case> cases = {
      {"media: {f: {sigma_s_per_m: 1, density: {file: " + (d / "missing.vdb").string() + "}}}", "media.f.density.file: "},
      {"media: {f: {sigma_s_per_m: 1, density: {file: " + good + ", grid: smoke}}}",
       "media.f.density.grid: " + good + " has no grid named 'smoke' (it has: density)"},
      {"media: {f: {sigma_s_per_m: 1, density: {file: " + neg + "}}}", "voxel (1, 0, 0) is -1: a density is finite and ≥ 0"},
      {"media: {f: {sigma_s_per_m: 1, density: {file: " + vec + "}}}", "grid 'density' holds vec3s, not float densities"},
      {"media: {f: {sigma_s_per_m: 1, density: {file: " + junk + "}}}", "not a readable OpenVDB file"},
      {"media: {f: {sigma_s_per_m: 1, density: {grid: density}}}", "media.f.density.file: required key is missing"},
      {"media: {f: {sigma_s_per_m: 1e6, sigma_a_per_m: 1, density: {file: " + good + "}}}",
       "media.f.density: " + good + " (grid 'density'): its largest density 1 times the largest σ_t 1e+06 m⁻¹ is 1e+06"},
      {"media: {f: {sigma_s_per_m: 1e6, density: {file: " + big + "}}}", "tracking steps at the majorant 1e+06 m⁻¹, beyond 10⁷"},
  };
  for (const Case& c : cases) {
    const std::string e = test::configError(c.yaml);
    EXPECT_NE(e.find(c.message), std::string::npos) << c.yaml << "\n -> " << e;
    EXPECT_EQ(e.rfind("test.yaml:", 0), 0u) << e;
  }
  std::filesystem::remove_all(d);
}

}  // namespace camsim
