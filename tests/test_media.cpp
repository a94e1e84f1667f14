// Participating media against closed forms: the Henyey–Greenstein phase function's
// normalisation, mean cosine and sampler (by quadrature written here); Beer–Lambert transmittance
// of camera rays through a scene-filling spectral absorber and of camera and shadow rays through
// an absorbing slab bounded by a `none` box; the single-scattering radiance of a collimated beam
// seen from the side, L = σs·p(90°)·E·e^{−σt·a}·(1 − e^{−σt·w})/σt, band by band; and a furnace: a
// sphere of an albedo-1 medium of spectral σ inside a uniform sky returns the sky's radiance in
// every band. Metadata reports the meteorological visibility 3.912/σ_ext; bad media are
// file:line errors.
#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <nlohmann/json.hpp>
#include <random>
#include <string>

#include "scene/geometry.h"
#include "scene/medium.h"
#include "sim/pipeline.h"
#include "test_util.h"

namespace camsim {
namespace {



// A 200 mm pinhole at the origin looking along +y on 64 × 64 px of 10 µm: ±0.09° about the axis.
const std::string kNarrow = R"(
camera: {model: pinhole, position_m: [0, 0, 0], look_at_m: [0, 1, 0], up: [0, 0, 1], focal_length_mm: 200}
sensor: {enabled: false, resolution_px: [64, 64], pixel_pitch_um: 10}
)";
// An emitter of radiance 1 (over the reference range) filling the view 3 m ahead.
const std::string kLamp = R"(
  - {shape: rectangle, size_m: [4, 4], material: lamp, transform: {rotate_deg: [90, 0, 0], translate_m: [0, 3, 0]}}
)";

// The band mean of f(λ) over [lo, hi] nm, by the midpoint rule on 400 points.
template <class F>
double bandMean(F f, double lo, double hi) {
  double s = 0.0;
  for (int i = 0; i < 400; ++i) s += f(lo + (hi - lo) * (i + 0.5) / 400.0);
  return s / 400.0;
}

}  // namespace

TEST(Media, HenyeyGreensteinIsNormalisedWithMeanCosineG) {
  // ∫p dω = 2π∫p(μ)dμ = 1 and 2π∫μ·p(μ)dμ = g (the definition of the asymmetry parameter), by
  // Simpson's rule on 20000 intervals (the integrand is smooth for |g| ≤ 0.9: error < 1e-9).
  for (double g : {-0.7, 0.0, 0.3, 0.9}) {
    const int n = 20000;
    double norm = 0.0, mean = 0.0;
    for (int i = 0; i <= n; ++i) {
      const double mu = -1.0 + 2.0 * i / n, w = (i == 0 || i == n) ? 1.0 : (i % 2 ? 4.0 : 2.0);
      const double p = henyeyGreenstein(mu, g);
      norm += w * p;
      mean += w * mu * p;
    }
    norm *= 2.0 * kPi * (2.0 / n) / 3.0;
    mean *= 2.0 * kPi * (2.0 / n) / 3.0;
    EXPECT_NEAR(norm, 1.0, 1e-8) << "g = " << g;
    EXPECT_NEAR(mean, g, 1e-8) << "g = " << g;
  }
}

TEST(Media, HenyeyGreensteinSamplesFollowItsDensity) {
  // 4·10⁵ draws about a tilted axis, in 20 bins of the cosine to that axis, against each bin's
  // probability 2π∫p dμ by Simpson's rule: χ² with 19 degrees of freedom below 43.8 (p = 0.001);
  // the azimuth about the axis uniform (its mean sine and cosine within 5σ of 0).
  const glm::dvec3 axis = glm::normalize(glm::dvec3(0.3, -0.5, 0.8));
  std::mt19937_64 rng(7);
  std::uniform_real_distribution<double> U(0.0, 1.0);
  for (double g : {-0.5, 0.0, 0.4, 0.85}) {
    const int n = 400000, bins = 20;
    std::vector<double> count(bins, 0.0);
    const Frame f(axis);
    double sumC = 0.0, sumS = 0.0;
    for (int i = 0; i < n; ++i) {
      const glm::dvec3 w = sampleHenyeyGreenstein(axis, g, {U(rng), U(rng)});
      ASSERT_NEAR(glm::length(w), 1.0, 1e-12);
      const double mu = glm::dot(w, axis);
      count[std::min(bins - 1, static_cast<int>((mu + 1.0) / 2.0 * bins))] += 1.0;
      const double phi = std::atan2(glm::dot(w, f.t), glm::dot(w, f.s));
      sumC += std::cos(phi);
      sumS += std::sin(phi);
    }
    double chi2 = 0.0;
    for (int b = 0; b < bins; ++b) {
      const double lo = -1.0 + 2.0 * b / bins, hi = lo + 2.0 / bins;
      double p = 0.0;
      const int m = 200;
      for (int i = 0; i <= m; ++i)
        p += ((i == 0 || i == m) ? 1.0 : (i % 2 ? 4.0 : 2.0)) * henyeyGreenstein(lo + (hi - lo) * i / m, g);
      p *= 2.0 * kPi * (hi - lo) / m / 3.0;
      const double want = p * n;
      chi2 += (count[b] - want) * (count[b] - want) / want;
    }
    EXPECT_LT(chi2, 43.8) << "g = " << g;
    EXPECT_LT(std::abs(sumC / n), 5.0 * std::sqrt(0.5 / n)) << "g = " << g;
    EXPECT_LT(std::abs(sumS / n), 5.0 * std::sqrt(0.5 / n)) << "g = " << g;
  }
}

TEST(Media, ASceneFillingAbsorberAttenuatesEachBandByBeerLambert) {
  // A pure absorber everywhere, σa rising linearly from 0.1 to 0.8 m⁻¹ over 380–730 nm, between
  // the camera and the lamp 3 m away (3/cos 0.13° = 3.000008 m at the corners). A band attenuates
  // by exp(−σ̄·d) of its mean σ̄; the band's mean of exp(−σ(λ)·d) exceeds that by the second-order
  // term (Δσ·d)²/24 (Δσ the band's range of σ), which bounds the model's error: 5.3·10⁻⁴ here.
  // A pure absorber takes no random decisions: the frame is exact to float rounding.
  const std::string base = kNarrow + "render: {spp: 4, bands: 16}\nmaterials: {lamp: {type: emissive, radiance_W_per_sr_m2: 1}}\nobjects:" + kLamp;
  const std::string fog = "media: {ink: {sigma_a_per_m: {tabulated: [[380, 0.1], [730, 0.8]]}, fills_scene: true}}\n";
  const test::Built openB = test::build(base), fogB = test::build(base + fog);
  ASSERT_EQ(fogB.grid.bands(), 16);
  const test::BandStats open = test::bandStats(test::render(openB, 2)), through = test::bandStats(test::render(fogB, 2));
  const double d = 3.0;
  const auto sigma = [](double nm) { return 0.1 + 0.7 * (nm - 380.0) / 350.0; };
  double worst = 0.0;
  for (int b = 0; b < 16; ++b) {
    const double lo = fogB.grid.lower_nm(b), hi = fogB.grid.upper_nm(b);
    const double want = bandMean([&](double nm) { return std::exp(-sigma(nm) * d); }, lo, hi);
    const double model = std::pow((sigma(hi) - sigma(lo)) * d, 2) / 24.0;
    const double got = through.mean[b] / open.mean[b];
    worst = std::max(worst, std::abs(got / want - 1.0));
    EXPECT_NEAR(got / want, 1.0, model + 1e-5) << "band " << b;
  }
  std::printf("scene-filling absorber: worst band %.2e from the band-mean Beer-Lambert transmittance\n", worst);
}

TEST(Media, AnAbsorbingSlabAttenuatesCameraAndShadowRays) {
  // A white Lambert wall 3 m ahead, lit by a point light at 0.5 m on the axis; a 0.2 m slab of
  // σa = 2 m⁻¹ (a box whose surface is `none`) at 2 m. The camera ray and the light's shadow ray
  // each cross it once: the wall reads exp(−2·σa·0.2) = e^{−0.8} of its open value (the rays'
  // slopes, below 1.3 mrad, lengthen the paths by < 10⁻⁶). Deterministic, but each ray entering
  // the slab starts its inside stretch rayOffset (16 float ulps of the ~3 m scale, 5.7 µm) past
  // the boundary: two entries skip up to 2·5.7·10⁻⁶·σa = 2.3·10⁻⁵ of the optical depth. Bound 3·10⁻⁵.
  const std::string base = kNarrow + R"(
render: {spp: 1, max_bounces: 0}
materials: {white: {type: lambert, albedo: 1}}
lights: [{type: point, position_m: [0, 0.5, 0], intensity_W_per_sr: 10}]
objects:
  - {shape: rectangle, size_m: [4, 4], material: white, transform: {rotate_deg: [90, 0, 0], translate_m: [0, 3, 0]}}
)";
  const std::string slab = R"(
  - {shape: box, size_m: [3, 0.2, 3], material: none, interior_medium: ink, transform: {translate_m: [0, 2, 0]}}
media: {ink: {sigma_a_per_m: 2}}
)";
  const test::BandStats open = test::bandStats(test::render(test::build(base), 2)), through = test::bandStats(test::render(test::build(base + slab), 2));
  ASSERT_EQ(open.mean.size(), 1u);
  EXPECT_GT(open.mean[0], 0.0);
  EXPECT_NEAR(through.mean[0] / open.mean[0], std::exp(-0.8), 3e-5 * std::exp(-0.8));
}

TEST(Media, TheCamerasMediumIsFoundForEachScene) {
  // The medium a camera starts in is remembered per thread for its centre: a second scene with
  // the camera at the same point, now inside an absorbing box (edge 5 m, σa = 0.4 m⁻¹) instead of
  // outside one, must see the lamp 3 m away through 2.5 m of it: e^{−1} (offsets: 10⁻⁵).
  const std::string base = kNarrow + "render: {spp: 1}\nmaterials: {lamp: {type: emissive, radiance_W_per_sr_m2: 1}}\n"
                                     "media: {ink: {sigma_a_per_m: 0.4}}\nobjects:" + kLamp;
  double open = 0.0;
  {
    const test::Built a = test::build(base + "  - {shape: box, size_m: [1, 1, 1], material: none, interior_medium: ink, "
                                             "transform: {translate_m: [0, -3, 0]}}\n");
    open = test::bandStats(test::render(a, 1)).mean[0];
  }
  const test::Built b = test::build(base + "  - {shape: box, size_m: [5, 5, 5], material: none, interior_medium: ink}\n");
  EXPECT_NEAR(test::bandStats(test::render(b, 1)).mean[0] / open, std::exp(-1.0), 1e-5);
}

TEST(Media, ImageOutputsSeeThroughAMediumsBareBoundary) {
  // Depth, normal and ids come from the first real surface: a wall 3 m ahead behind a fog box
  // of material none (1.9–2.1 m) reads depth 3 m and the wall's id, not the box's.
  const test::Built b = test::build(kNarrow + R"(
render: {spp: 1, max_bounces: 0}
materials: {white: {type: lambert, albedo: 1}}
lights: [{type: point, position_m: [0, 0.5, 0], intensity_W_per_sr: 10}]
media: {ink: {sigma_a_per_m: 2}}
objects:
  - {shape: rectangle, size_m: [4, 4], material: white, transform: {rotate_deg: [90, 0, 0], translate_m: [0, 3, 0]}}
  - {shape: box, size_m: [3, 0.2, 3], material: none, interior_medium: ink, transform: {translate_m: [0, 2, 0]}}
)");
  const IrradianceImage img = test::render(b, 2);
  for (size_t p : {size_t{0}, img.pixels() / 2 + 32, img.pixels() - 1}) {
    EXPECT_EQ(img.objectId[p], 1u) << "pixel " << p;
    EXPECT_NEAR(img.depth_m[p], 3.0, 1e-5) << "pixel " << p;  // depth along the axis: the wall's plane
    EXPECT_NEAR(std::abs(img.normal[p * 3 + 1]), 1.0, 1e-6) << "pixel " << p;
  }
}

TEST(Media, SingleScatteringOfACollimatedBeamSeenFromTheSide) {
  // A beam of irradiance E = 1 W/m² travelling along +x through a box of fog 0.4 m wide along x
  // and w = 0.5 m deep along the line of sight (y), seen from the side at the box's middle, where
  // the beam has crossed a = 0.2 m of fog. Direct light of the first scattering only
  // (max_bounces 0): L = σs·p(90°)·E·e^{−σt·a}·(1 − e^{−σt·w})/σt, p the HG phase at 90°
  // (the line of sight is ±0.09° from perpendicular: cos θ ≤ 1.6·10⁻³ tilts p by up to 2·10⁻³ and
  // the sun's path by ±3 mm, both linear across the symmetric view, so they cancel in the mean to
  // second order, < 10⁻⁵).
  // σs falls linearly from 0.9 to 0.2 m⁻¹ over the range, σa = 0.1 m⁻¹, g = 0.6, 8 bands: the
  // closed form's band mean against each band, within 5 standard errors (from the pixels' spread)
  // plus 10⁻⁵ for those second-order terms.
  const std::string cal = kNarrow + "render: {spp: 4, bands: 8}\nmaterials: {lamp: {type: emissive, radiance_W_per_sr_m2: 1}}\nobjects:" + kLamp;
  const std::string fog = kNarrow + R"(
render: {spp: 256, bands: 8, max_bounces: 0}
media: {fog: {sigma_s_per_m: {tabulated: [[380, 0.9], [730, 0.2]]}, sigma_a_per_m: 0.1, g: 0.6}}
lights: [{type: directional, direction: [1, 0, 0], irradiance_W_per_m2: 1}]
objects:
  - {shape: box, size_m: [0.4, 0.5, 0.4], material: none, interior_medium: fog, transform: {translate_m: [0, 2, 0]}}
)";
  const test::Built calB = test::build(cal), fogB = test::build(fog);
  ASSERT_EQ(fogB.grid.bands(), 8);
  const test::BandStats lamp = test::bandStats(test::render(calB, 2)), seen = test::bandStats(test::render(fogB, 2));
  const double g = 0.6, p90 = (1.0 - g * g) / (4.0 * kPi * std::pow(1.0 + g * g, 1.5)), a = 0.2, w = 0.5;
  double worst = 0.0;
  for (int b = 0; b < 8; ++b) {
    const double lo = fogB.grid.lower_nm(b), hi = fogB.grid.upper_nm(b);
    const double want = bandMean(
        [&](double nm) {
          const double ss = 0.9 - 0.7 * (nm - 380.0) / 350.0, st = ss + 0.1;
          return ss * p90 * std::exp(-st * a) * (1.0 - std::exp(-st * w)) / st;
        },
        lo, hi);
    // Both frames' radiance per unit of the band's share of the reference range: the lamp's
    // radiance 1 and the beam's irradiance 1 spread over the bands alike.
    const double got = seen.mean[b] / lamp.mean[b];
    const double tol = 5.0 * seen.se[b] / lamp.mean[b] + 1e-5 * want;
    worst = std::max(worst, std::abs(got / want - 1.0));
    EXPECT_NEAR(got, want, tol) << "band " << b << ": σ " << seen.se[b] / lamp.mean[b];
  }
  std::printf("single scattering: worst band %.2e from the closed form\n", worst);
}

TEST(Media, AFurnaceInsideAnAlbedoOneMediumReturnsTheSkysRadiance) {
  // A sphere (r = 0.5 m, surface `none`) of a medium that scatters and never absorbs, σs from 1
  // to 6 m⁻¹ over the range (optical radius 0.5 to 3), g = 0.5, in a uniform sky: nothing is
  // lost, so every band of every pixel sees the sky's radiance (energy conservation), however
  // many times its light scattered. 4 bands: the distances drawn by one band's σ and weighted
  // by the balance heuristic over all must leave each band unbiased. max_bounces 1000 (the
  // chance of more scatterings is far below the noise).
  const std::string open = kNarrow + "render: {spp: 4, bands: 4}\nlights: [{type: environment, radiance_W_per_sr_m2: 1}]\n";
  const std::string ball = kNarrow + R"(
render: {spp: 64, bands: 4, max_bounces: 1000}
lights: [{type: environment, radiance_W_per_sr_m2: 1}]
media: {cloud: {sigma_s_per_m: {tabulated: [[380, 1], [730, 6]]}, g: 0.5}}
objects:
  - {shape: sphere, radius_m: 0.5, material: none, interior_medium: cloud, transform: {translate_m: [0, 2, 0]}}
)";
  const test::BandStats sky = test::bandStats(test::render(test::build(open), 2)), seen = test::bandStats(test::render(test::build(ball), 2));
  ASSERT_EQ(seen.mean.size(), 4u);
  for (int b = 0; b < 4; ++b) {
    const double got = seen.mean[b] / sky.mean[b], se = seen.se[b] / sky.mean[b];
    std::printf("furnace band %d: %.5f +- %.5f\n", b, got, se);
    EXPECT_NEAR(got, 1.0, 5.0 * se) << "band " << b;
    EXPECT_LT(se, 5e-3) << "band " << b;  // the check has power
  }
}

TEST(Media, MetadataReportsTheMeteorologicalVisibility) {
  // Koschmieder's visibility 3.912/σ_ext at 550 nm: a fog given by visibility_m keeps it
  // (σ_ext = ln 50/25 = 0.156481 m⁻¹); one given by coefficients gets it (σ = 0.3 + 0.091 m⁻¹
  // at 550 nm: 10.005 m).
  const std::filesystem::path d = test::tempDir("media", "visibility");
  RunOptions opts;
  opts.outDir = (d / "out").string();
  opts.threads = 2;
  runRender(test::configFrom(kNarrow + R"(
render: {spp: 1}
media:
  fog: {visibility_m: 25, albedo: 0.9, g: 0.7}
  haze: {sigma_s_per_m: 0.3, sigma_a_per_m: {tabulated: [[380, 0.074], [730, 0.109]]}, fills_scene: true}
objects:
  - {shape: sphere, radius_m: 0.5, material: none, interior_medium: fog, transform: {translate_m: [0, 2, 0]}}
lights: [{type: point, position_m: [0, 0, 2], intensity_W_per_sr: 1}]
)"),
            opts);
  std::ifstream f(d / "out" / "metadata.json");
  const nlohmann::json m = nlohmann::json::parse(f)["media"];
  ASSERT_EQ(m.size(), 2u);
  EXPECT_EQ(m[0]["name"], "fog");
  EXPECT_NEAR(m[0]["visibility_m"].get<double>(), 25.0, 1e-9);
  EXPECT_NEAR(m[0]["sigma_ext_550nm_per_m"].get<double>(), std::log(50.0) / 25.0, 1e-12);
  EXPECT_NEAR(m[0]["albedo_550nm"].get<double>(), 0.9, 1e-12);
  EXPECT_EQ(m[0]["fills"][0], "objects: object0");
  EXPECT_EQ(m[1]["fills"][0], "the scene");
  const double ext = 0.3 + 0.074 + (0.109 - 0.074) * (550.0 - 380.0) / 350.0;
  EXPECT_NEAR(m[1]["visibility_m"].get<double>(), 3.912023005 / ext, 1e-6);
  std::filesystem::remove_all(d);
}

TEST(Media, BadMediaAreFileLineErrors) {
  struct Case {
    const char* yaml;
    const char* message;
  };
  const Case cases[] = {
      {"media: {f: {visibility_m: 10, sigma_s_per_m: 1}}", "media.f: a medium takes visibility_m (with albedo) or its sigma_a_per_m and sigma_s_per_m"},
      {"media: {f: {sigma_s_per_m: 0}}", "media.f: the medium neither absorbs nor scatters"},
      {"media: {f: {sigma_s_per_m: -1}}", "media.f.sigma_s_per_m: out of range"},
      {"media: {f: {sigma_s_per_m: 1, g: 1}}", "media.f.g: out of range"},
      {"media: {f: {sigma_s_per_m: 1, albedo: 0.5}}", "media.f.albedo: albedo goes with visibility_m"},
      {"media: {f: {visibility_m: 0}}", "media.f.visibility_m: out of range"},
      {"media: {f: {sigma_s_per_m: 1, fills_scene: true}, h: {sigma_a_per_m: 1, fills_scene: true}}",
       "media.h.fills_scene: only one medium fills the scene"},
      {"media: {f: {sigma_s_per_m: {tabulated: [[400, 1], [600, 1]]}}}",
       "media.f.sigma_s_per_m.tabulated: the table covers 400–600 nm"},
      {"objects: [{shape: sphere, material: none}]", "objects.0.material: material none is a medium's boundary only"},
      {"objects: [{shape: sphere, material: none, interior_medium: fog}]", "objects.0.interior_medium: no medium named 'fog'"},
      {"media: {f: {sigma_s_per_m: 1, fills_scene: true}}\nobjects: [{shape: sphere, material: none, interior_medium: f}]",
       "objects.0.interior_medium: 'f' fills the scene"},
  };
  for (const Case& c : cases) {
    const std::string e = test::configError(c.yaml);
    EXPECT_NE(e.find(c.message), std::string::npos) << c.yaml << "\n -> " << e;
    EXPECT_EQ(e.rfind("test.yaml:", 0), 0u) << e;
  }
}

}  // namespace camsim
