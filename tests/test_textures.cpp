// Texture filtering against independent references: the mip-map's levels against OpenCV's
// area resampling (cv::resize INTER_AREA) and its bilinear lookups against cv::remap with
// wrapping; the checkerboard's box filter against a numerical integral of the point-sampled
// board; the footprint a ray cone leaves on a plane and on a sphere against its closed form; and
// the issue's aliasing test: a finely checkered plane at grazing angles, whose pixels vary across
// seeds far less with footprint filtering than without, whose variance falls at least as 1/spp,
// and which converges to the same picture as the point-sampled board.
#include <gtest/gtest.h>

#include <cmath>
#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <random>
#include <string>

#include "scene/geometry.h"
#include "scene/mipmap.h"
#include "scene/texture.h"
#include "test_util.h"

namespace camsim {
namespace {

std::vector<float> randomImage(int w, int h, uint32_t seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<float> U(0.0f, 1.0f);
  std::vector<float> v(static_cast<size_t>(w) * h * 3);
  for (float& x : v) x = U(rng);
  return v;
}

}  // namespace

TEST(Textures, MipLevelsAreOpenCvAreaResamplingAndKeepTheMean) {
  // Each level from the one before by area-weighted averaging: cv::resize's INTER_AREA does the
  // same for any scale (exact box weights), so the levels agree to float rounding (2e-6). Odd
  // sizes (37 × 21 → 19 × 11 → …) take fractional texel weights. Every level's mean is the
  // image's, and the last is 1 × 1.
  const int w = 37, h = 21;
  const std::vector<float> rgb = randomImage(w, h, 3);
  const MipMap mip(w, h, rgb);
  cv::Mat prev(h, w, CV_32FC3, const_cast<float*>(rgb.data()));
  prev = prev.clone();
  double mean0 = 0.0;
  for (float v : rgb) mean0 += v;
  mean0 /= rgb.size();
  ASSERT_EQ(mip.levels(), 7);  // 37×21, 19×11, 10×6, 5×3, 3×2, 2×1, 1×1
  for (int l = 1; l < mip.levels(); ++l) {
    const int lw = (prev.cols + 1) / 2, lh = (prev.rows + 1) / 2;
    cv::Mat next;
    cv::resize(prev, next, cv::Size(lw, lh), 0, 0, cv::INTER_AREA);
    double mean = 0.0, worst = 0.0;
    for (int y = 0; y < lh; ++y)
      for (int x = 0; x < lw; ++x) {
        const glm::vec3 t = mip.texel(l, x, y);
        const cv::Vec3f c = next.at<cv::Vec3f>(y, x);
        for (int k = 0; k < 3; ++k) {
          worst = std::max(worst, static_cast<double>(std::abs(t[k] - c[k])));
          mean += t[k];
        }
      }
    mean /= 3.0 * lw * lh;
    EXPECT_LT(worst, 2e-6) << "level " << l;
    // Area weights keep the mean exactly for any size (OpenCV's too): float rounding only.
    EXPECT_NEAR(mean, mean0, 1e-5) << "level " << l;
    prev = next;
  }
}

TEST(Textures, BilinearLookupsAreOpenCvRemapWithWrapping) {
  // uv (v up) to OpenCV's pixel coordinates: x = u·w − ½, y = (1 − v)·h − ½; cv::remap with
  // INTER_LINEAR and BORDER_WRAP interpolates the same four texels with the same weights (its
  // weights are quantised to 1/32 of a texel: INTER_BITS = 5, so points are put on that lattice
  // and the two agree to float rounding). Points outside [0,1]² repeat the image.
  const int w = 16, h = 9;
  const std::vector<float> rgb = randomImage(w, h, 5);
  const MipMap mip(w, h, rgb);
  cv::Mat img(h, w, CV_32FC3, const_cast<float*>(rgb.data()));
  std::mt19937 rng(11);
  std::uniform_int_distribution<int> Ix(-w * 32, 2 * w * 32), Iy(-h * 32, 2 * h * 32);
  const int n = 400;
  cv::Mat mapX(1, n, CV_32F), mapY(1, n, CV_32F);
  std::vector<glm::dvec2> uv(n);
  for (int i = 0; i < n; ++i) {
    const double x = Ix(rng) / 32.0, y = Iy(rng) / 32.0;  // on the 1/32-texel lattice
    mapX.at<float>(0, i) = static_cast<float>(x - std::floor(x / w) * w);
    mapY.at<float>(0, i) = static_cast<float>(y - std::floor(y / h) * h);
    uv[i] = {(x + 0.5) / w, 1.0 - (y + 0.5) / h};
  }
  cv::Mat out;
  cv::remap(img, out, mapX, mapY, cv::INTER_LINEAR, cv::BORDER_WRAP);
  double worst = 0.0;
  for (int i = 0; i < n; ++i) {
    const glm::vec3 got = mip.lookup(uv[i], Footprint{});
    const cv::Vec3f want = out.at<cv::Vec3f>(0, i);
    for (int k = 0; k < 3; ++k) worst = std::max(worst, static_cast<double>(std::abs(got[k] - want[k])));
  }
  EXPECT_LT(worst, 1e-5);
  // At a texel's centre, the texel itself.
  const glm::vec3 c = mip.lookup({(3 + 0.5) / w, 1.0 - (4 + 0.5) / h}, Footprint{});
  for (int k = 0; k < 3; ++k) EXPECT_NEAR(c[k], rgb[(4 * w + 3) * 3 + k], 1e-6);
}

TEST(Textures, AFootprintAsWideAsTheImageGivesItsMean) {
  // A footprint covering many repeats of the image falls to the 1 × 1 level: the image's mean.
  const int w = 32, h = 32;
  const std::vector<float> rgb = randomImage(w, h, 9);
  const MipMap mip(w, h, rgb);
  double mean[3] = {0, 0, 0};
  for (size_t i = 0; i < rgb.size(); ++i) mean[i % 3] += rgb[i] / (w * h);
  const glm::vec3 got = mip.lookup({0.3, 0.7}, Footprint{{4.0, 0.0}, {0.0, 4.0}});
  for (int k = 0; k < 3; ++k) EXPECT_NEAR(got[k], mean[k], 1e-5);
}

TEST(Textures, TheCheckerboardIsAveragedOverItsFootprintExactly) {
  // A footprint along the board's axes, w × h: the filtered value is the board's mean over that
  // box, here by a 2000 × 2000 midpoint integral of the point-sampled board (error below the
  // squares' edge length over the box's, 1/2000 per crossed edge: < 2e-3). Long boxes split
  // into probes that tile the box, so the result is the box mean still.
  TextureDesc d;
  d.kind = TextureDesc::Kind::Checker;
  d.a = Spectrum::constant(0.9);
  d.b = Spectrum::constant(0.1);
  d.squareSize_m = 0.01;
  const WavelengthGrid grid(380, 730, 1);
  const Texture tex(d, grid);
  const double cases[][4] = {{0.0123, 0.0071, 0.004, 0.003},
                             {0.05, -0.033, 0.027, 0.009},
                             {0.3333, 0.1, 0.2, 0.011},
                             {-0.0021, 0.0173, 0.0007, 0.0005},
                             {0.1, 0.1, 1.0, 0.02}};
  for (const auto& c : cases) {
    const double x = c[0], y = c[1], bw = c[2], bh = c[3];
    TexCoord tc;
    tc.uv_m = {x, y};
    tc.fpM = {{bw, 0.0}, {0.0, bh}};
    const int n = 2000;
    double sum = 0.0;
    TexCoord pt;
    for (int i = 0; i < n; ++i)
      for (int j = 0; j < n; ++j) {
        pt.uv_m = {x + bw * ((i + 0.5) / n - 0.5), y + bh * ((j + 0.5) / n - 0.5)};
        sum += tex.eval(pt)[0];
      }
    const double want = sum / (static_cast<double>(n) * n);
    EXPECT_NEAR(tex.eval(tc)[0], want, 2e-3) << "box " << bw << " × " << bh << " at " << x << ", " << y;
  }
  // A point footprint is the board itself.
  TexCoord p0;
  p0.uv_m = {0.005, 0.005};
  EXPECT_FLOAT_EQ(tex.eval(p0)[0], 0.9f);
  p0.uv_m = {0.015, 0.005};
  EXPECT_FLOAT_EQ(tex.eval(p0)[0], 0.1f);
}

TEST(Textures, ARayConesFootprintOnAPlaneAndASphere) {
  // A cone of width W hits a plane at θ from its normal: the footprint is W/cosθ along the plane
  // of incidence and W across it. The 2 × 1 m rectangle's uv_m are metres and its uv01 the
  // metres over its size. On a sphere of radius r hit head-on at its equator uv_m = (φr, θr) is
  // locally isometric: W along both axes, W/(2πr) and W/(πr) in uv01.
  const std::string yaml = R"(
camera: {model: pinhole, position_m: [0, -3, 1], look_at_m: [0, 0, 0], focal_length_mm: 20}
sensor: {enabled: false, resolution_px: [32, 32], pixel_pitch_um: 10}
materials: {m: {type: lambert, albedo: {checker: {square_size_m: 0.1}}}}
objects:
  - {shape: rectangle, size_m: [2, 1], material: m}
  - {shape: sphere, radius_m: 0.5, material: m, transform: {translate_m: [10, 0, 0]}}
)";
  const test::Built b = test::build(yaml);
  ASSERT_TRUE(b.scene->needsFootprints());
  const double W = 1e-3;
  for (double deg : {0.0, 30.0, 60.0, 85.0}) {
    const double t = deg * kPi / 180.0;
    const glm::dvec3 d(std::sin(t), 0.0, -std::cos(t));
    const glm::dvec3 o = glm::dvec3(0.1, 0.2, 0.0) - d * 2.0;
    SurfaceHit hit;
    ASSERT_TRUE(b.scene->intersect(o, d, 1e9, hit));
    const TexCoord tc = withFootprint(hit, d, W);
    EXPECT_NEAR(glm::length(tc.fpM.a), W / std::cos(t), 1e-12) << deg;
    EXPECT_NEAR(std::abs(tc.fpM.a.x), W / std::cos(t), 1e-12) << deg;  // along x, the plane of incidence
    EXPECT_NEAR(glm::length(tc.fpM.b), W, 1e-12) << deg;
    EXPECT_NEAR(std::abs(tc.fpM.b.y), W, 1e-12) << deg;
    EXPECT_NEAR(std::abs(tc.fp01.a.x), W / std::cos(t) / 2.0, 1e-12) << deg;
    EXPECT_NEAR(std::abs(tc.fp01.b.y), W / 1.0, 1e-12) << deg;
  }
  SurfaceHit hit;
  const glm::dvec3 d(0.0, 1.0, 0.0);
  ASSERT_TRUE(b.scene->intersect({10.0, -5.0, 0.0}, d, 1e9, hit));
  const TexCoord tc = withFootprint(hit, d, W);
  EXPECT_NEAR(glm::length(tc.fpM.a), W, 1e-9);
  EXPECT_NEAR(glm::length(tc.fpM.b), W, 1e-9);
  EXPECT_NEAR(std::abs(tc.fp01.a.x) + std::abs(tc.fp01.b.x), W / (2.0 * kPi * 0.5), 1e-9);
  EXPECT_NEAR(std::abs(tc.fp01.a.y) + std::abs(tc.fp01.b.y), W / (kPi * 0.5), 1e-9);
}

namespace {

// A checkerboard of 20 mm squares (0.9 / 0.05) on the ground, seen from 0.1 m above it toward
// the horizon (96 × 96 px of 10 µm behind 4 mm: 2.5 mrad a pixel, the view 0.6° to 14.4° below
// the horizon), lit from straight above by a directional light (no random light sampling: the
// only randomness is where in its pixel a sample falls). The bottom rows see the ground at about
// 0.4 m, where a pixel spans 5 × 1 mm: the squares are resolved. The top rows see it at 2–10 m,
// where a pixel spans 0.2–2.3 m along the view: tens to a hundred squares.
std::string groundScene(int spp, uint64_t seed, const std::string& filter) {
  return R"(
camera: {model: pinhole, position_m: [0, 0, 0.1], look_at_m: [0, 1, -0.03217], up: [0, 0, 1], focal_length_mm: 4}
sensor: {enabled: false, resolution_px: [96, 96], pixel_pitch_um: 10}
render: {spp: )" + std::to_string(spp) + ", seed: " + std::to_string(seed) + ", max_bounces: 0, texture_filter: " + filter + R"(}
materials: {ground: {type: lambert, albedo: {checker: {a: 0.9, b: 0.05, square_size_m: 0.02}}}}
objects: [{shape: rectangle, size_m: [100, 100], material: ground, transform: {translate_m: [0, 50, 0]}}]
lights: [{type: directional, direction: [0, 0, -1], irradiance_W_per_m2: 1}]
)";
}

// Per pixel, the mean and the variance across seeds of a frame's pixels.
struct SeedStats {
  std::vector<double> mean, var;
  /// The variance's mean over rows [r0, r1) of a w-wide frame.
  double rows(int r0, int r1, int w) const {
    double s = 0.0;
    for (int i = r0 * w; i < r1 * w; ++i) s += var[i];
    return s / ((r1 - r0) * w);
  }
};
template <class Scene>
SeedStats acrossSeeds(Scene scene, int seeds, uint64_t firstSeed) {
  std::vector<std::vector<double>> v;
  for (int s = 0; s < seeds; ++s) {
    const IrradianceImage img = test::render(test::build(scene(firstSeed + s)), 2);
    std::vector<double> p(img.pixels());
    for (size_t i = 0; i < img.pixels(); ++i) p[i] = img.totalIrradiance(i);
    v.push_back(std::move(p));
  }
  SeedStats st;
  const size_t n = v[0].size();
  st.mean.assign(n, 0.0);
  st.var.assign(n, 0.0);
  for (size_t i = 0; i < n; ++i) {
    for (int s = 0; s < seeds; ++s) st.mean[i] += v[s][i] / seeds;
    for (int s = 0; s < seeds; ++s) st.var[i] += (v[s][i] - st.mean[i]) * (v[s][i] - st.mean[i]) / (seeds - 1);
  }
  return st;
}

}  // namespace

TEST(Textures, AFineCheckerAtGrazingAnglesDoesNotAlias) {
  // The issue's test, from the variance of each pixel across 8 seeds:
  //  - far (the top 16 rows, tens of squares a pixel): point sampling reads a or b per sample,
  //    aliasing noise near ((a − b)/2)²/spp that only samples cure; a filtered sample averages
  //    its stratum's squares, so its variance is many times smaller at equal spp (asserted: below
  //    1/10 of point sampling's, at 1 and at 16 spp);
  //  - near (the bottom 16 rows, squares resolved), where both are Monte Carlo estimates of a
  //    pixel's edges: both variances fall at least as fast as 1/spp from 1 to 16 spp (stratified
  //    samples fall faster), with 20 % slack for the estimates (√(2/7) / √(pixels with an edge)).
  // And the filtered frame converges to the same picture: its 16-spp pixels lie nearer the 1024-
  // spp point-sampled reference than the 16-spp point-sampled ones (expected squared error, RMS
  // over the frame), and the frame's mean agrees with the reference's within 1.5·10⁻³: 5 standard
  // errors of the reference's own mean (a point sample's relative spread about 0.9, over 9216 px
  // × 1024 spp: 2.8·10⁻⁴; the filtered 8 × 16-spp mean's is smaller).
  const int seeds = 8, w = 96;
  auto run = [&](int spp, const std::string& filter) {
    return acrossSeeds([&](uint64_t seed) { return groundScene(spp, seed, filter); }, seeds, 101);
  };
  const SeedStats point1 = run(1, "point"), filt1 = run(1, "footprint"), point16 = run(16, "point"), filt16 = run(16, "footprint");
  std::printf("far rows: variance across seeds, point %.3e (1 spp) %.3e (16 spp), footprint %.3e (1 spp) %.3e (16 spp)\n",
              point1.rows(0, 16, w), point16.rows(0, 16, w), filt1.rows(0, 16, w), filt16.rows(0, 16, w));
  std::printf("near rows: point %.3e (1 spp) %.3e (16 spp), footprint %.3e (1 spp) %.3e (16 spp)\n", point1.rows(80, 96, w),
              point16.rows(80, 96, w), filt1.rows(80, 96, w), filt16.rows(80, 96, w));
  EXPECT_LT(filt1.rows(0, 16, w), 0.1 * point1.rows(0, 16, w));
  EXPECT_LT(filt16.rows(0, 16, w), 0.1 * point16.rows(0, 16, w));
  EXPECT_LT(point16.rows(80, 96, w), 1.2 * point1.rows(80, 96, w) / 16.0);
  EXPECT_LT(filt16.rows(80, 96, w), 1.2 * filt1.rows(80, 96, w) / 16.0);

  const IrradianceImage ref = test::render(test::build(groundScene(1024, 7, "point")), 2);
  double ePoint = 0.0, eFilt = 0.0, mRef = 0.0, mFilt = 0.0;
  const size_t n = ref.pixels();
  for (size_t i = 0; i < n; ++i) {
    const double r = ref.totalIrradiance(i);
    // A single 16-spp frame's expected squared error: its variance across seeds plus the squared
    // bias of its mean (the reference's own noise, at 1024 spp, adds the same to both).
    ePoint += point16.var[i] + std::pow(point16.mean[i] - r, 2);
    eFilt += filt16.var[i] + std::pow(filt16.mean[i] - r, 2);
    mRef += r;
    mFilt += filt16.mean[i];
  }
  std::printf("RMS from the 1024-spp reference at 16 spp: point %.3e, footprint %.3e; frame mean %.6f vs %.6f\n",
              std::sqrt(ePoint / n), std::sqrt(eFilt / n), mFilt / n, mRef / n);
  EXPECT_LT(eFilt, ePoint);
  EXPECT_NEAR(mFilt / mRef, 1.0, 1.5e-3);
}

TEST(Textures, AFineImageBoardAtGrazingAnglesDoesNotAliasEither) {
  // The board as a 256 × 256 linear PNG of 1-texel squares on a 0.256 m tile (a texel a
  // millimetre), seen from 1 m at 30° above it through 100 µm pixels (12.5 mrad: a pixel spans
  // about 12 × 25 texels): its mip-map's coarse levels hold the board's mean, so a filtered
  // pixel's variance across seeds is far below a point-sampled one's (asserted: below 1/10, at
  // 1 spp, over the pixels inside the tile).
  const auto dir = test::tempDir("textures", "image_board");
  cv::Mat img(256, 256, CV_8UC3);
  for (int y = 0; y < 256; ++y)
    for (int x = 0; x < 256; ++x) {
      const uint8_t v = ((x + y) & 1) == 0 ? 230 : 13;  // 0.902, 0.051
      img.at<cv::Vec3b>(y, x) = {v, v, v};
    }
  const std::string file = (dir / "board.png").string();
  ASSERT_TRUE(cv::imwrite(file, img));
  auto scene = [&](const std::string& filter) {
    return [&, filter](uint64_t seed) {
      return R"(
camera: {model: pinhole, position_m: [0, -0.866, 0.5], look_at_m: [0, 0, 0], up: [0, 0, 1], focal_length_mm: 8}
sensor: {enabled: false, resolution_px: [32, 32], pixel_pitch_um: 100}
render: {spp: 1, seed: )" + std::to_string(seed) + ", max_bounces: 0, texture_filter: " + filter + R"(}
materials: {ground: {type: lambert, albedo: {image: {file: )" + file + R"(, encoding: linear}}}}
objects: [{shape: rectangle, size_m: [0.256, 0.256], material: ground}]
lights: [{type: directional, direction: [0, 0, -1], irradiance_W_per_m2: 1}]
)";
    };
  };
  const SeedStats point = acrossSeeds(scene("point"), 8, 301), filt = acrossSeeds(scene("footprint"), 8, 301);
  double vp = 0.0, vf = 0.0;
  int n = 0;
  // Pixels inside the tile: two pixels from any that sees none of it (the tile's edges are
  // Monte Carlo noise of their own).
  auto inside = [&](int x, int y) {
    for (int dy = -2; dy <= 2; ++dy)
      for (int dx = -2; dx <= 2; ++dx) {
        const int xx = x + dx, yy = y + dy;
        if (xx < 0 || yy < 0 || xx >= 32 || yy >= 32 || !(point.mean[yy * 32 + xx] > 0.0)) return false;
      }
    return true;
  };
  for (size_t i = 0; i < point.mean.size(); ++i) {
    if (!inside(static_cast<int>(i % 32), static_cast<int>(i / 32))) continue;
    vp += point.var[i];
    vf += filt.var[i];
    ++n;
  }
  ASSERT_GT(n, 100);
  std::printf("image board, variance across seeds at 1 spp over %d px: point %.3e, footprint %.3e\n", n, vp / n, vf / n);
  EXPECT_LT(vf, 0.1 * vp);
}


namespace {

// A constant image (every texel the same RGB in [0,1]) as a 16-bit linear PNG: values to 1/65535.
std::string constantPng(const std::filesystem::path& dir, const std::string& name, glm::dvec3 rgb) {
  cv::Mat img(8, 8, CV_16UC3);
  const cv::Vec3w v(static_cast<uint16_t>(std::lround(rgb.z * 65535)), static_cast<uint16_t>(std::lround(rgb.y * 65535)),
                    static_cast<uint16_t>(std::lround(rgb.x * 65535)));  // OpenCV's BGR
  img.setTo(cv::Scalar(v[0], v[1], v[2]));
  const std::string file = (dir / name).string();
  cv::imwrite(file, img);
  return file;
}

// An image whose left half (u < ½) is one 8-bit value and its right half another, in every channel.
std::string halvesPng(const std::filesystem::path& dir, const std::string& name, uint8_t left, uint8_t right) {
  cv::Mat img(64, 64, CV_8UC3);
  for (int y = 0; y < 64; ++y)
    for (int x = 0; x < 64; ++x) {
      const uint8_t v = x < 32 ? left : right;
      img.at<cv::Vec3b>(y, x) = {v, v, v};
    }
  const std::string file = (dir / name).string();
  cv::imwrite(file, img);
  return file;
}

// Directional albedo of a GGX reflector with F = 1 seen at θo, E = ∫ D(h)·G2·(o·h)/cosθo dω_h
// over half vectors whose mirror direction is above the surface (dωi = 4(o·h)dω_h), with the
// isotropic D and Smith Λ written out here (Walter et al. 2007 eq. 33; Heitz 2014 eq. 72):
// D = α²/(π·(cos²θ(α² − 1) + 1)²), Λ = (√(1 + α²tan²θ) − 1)/2. Midpoint rule in s with θh = (π/2)s²
// (fine cells near the normal, where a sharp lobe lives) and in φ.
double ggxAlbedo(double thetaO, double alpha) {
  const glm::dvec3 o(std::sin(thetaO), 0.0, std::cos(thetaO));
  auto lambda = [&](double c) {
    const double t2 = (1.0 - c * c) / (c * c);
    return (std::sqrt(1.0 + alpha * alpha * t2) - 1.0) / 2.0;
  };
  const int ns = 4000, nphi = 720;
  double sum = 0.0;
  for (int i = 0; i < ns; ++i) {
    const double sv = (i + 0.5) / ns, th = 0.5 * kPi * sv * sv, dth = kPi * sv / ns;
    const double c = std::cos(th), sn = std::sin(th);
    const double D = alpha * alpha / (kPi * std::pow(c * c * (alpha * alpha - 1.0) + 1.0, 2));
    for (int j = 0; j < nphi; ++j) {
      const double phi = (j + 0.5) * 2.0 * kPi / nphi;
      const glm::dvec3 h(sn * std::cos(phi), sn * std::sin(phi), c);
      const double oh = glm::dot(o, h);
      if (oh <= 0.0) continue;
      const glm::dvec3 wi = 2.0 * oh * h - o;
      if (wi.z <= 0.0) continue;
      const double G2 = 1.0 / (1.0 + lambda(o.z) + lambda(wi.z));
      sum += D * G2 * oh / o.z * sn * dth * (2.0 * kPi / nphi);
    }
  }
  return sum;
}

// A 200 mm pinhole 2 m from `target` on a plane z = 0, looking down at θ from the normal in the
// xz plane (64 × 64 px of 10 µm: ±0.09°, a 3.5 mm patch).
std::string lookingAt(glm::dvec2 target, double thetaDeg) {
  const double t = thetaDeg * kPi / 180.0;
  const glm::dvec3 p(target.x - 2.0 * std::sin(t), target.y, 2.0 * std::cos(t));
  char buf[400];
  std::snprintf(buf, sizeof buf,
                "camera: {model: pinhole, position_m: [%.9f, %.9f, %.9f], look_at_m: [%.9f, %.9f, 0], up: [0, 1, 0], "
                "focal_length_mm: 200}\nsensor: {enabled: false, resolution_px: [64, 64], pixel_pitch_um: 10}\n",
                p.x, p.y, p.z, target.x, target.y);
  return buf;
}

// The frame's mean over that of a white Lambert plane in the same uniform sky (which returns the
// sky's radiance exactly), and the ratio's standard error: the radiance over the sky's.
std::pair<double, double> overWhite(const std::string& view, const std::string& material) {
  auto stats = [&](const std::string& m) {
    return test::bandStats(test::render(test::build(view + "render: {spp: 64, max_bounces: 0}\nmaterials: {m: " + m + "}\n" +
                                                    "objects: [{shape: rectangle, size_m: [1, 1], material: m}]\n" +
                                                    "lights: [{type: environment, radiance_W_per_sr_m2: 1}]\n"),
                                        2));
  };
  const test::BandStats a = stats(material), w = stats("{type: lambert, albedo: 1}");
  const double r = a.mean[0] / w.mean[0];
  return {r, r * std::hypot(a.se[0] / a.mean[0], w.se[0] / w.mean[0])};
}

}  // namespace

TEST(Textures, ANormalMapTiltsTheShadingNormalAlongUAndV) {
  // A white-ish Lambert plane (u along +x, v along +y) whose map holds one tilted normal, 30°
  // toward +u (n = (sin 30°, 0, cos 30°), stored as (n + 1)/2) or toward +v, lit by a directional
  // light from w. The shading normal sets the cosine: L = ρ·E·(n·w)/π, against the unmapped plane
  // lit from straight above (ρE/π): 1 with w along n, cos 60° = ½ from the mirrored side, and
  // cos²30° = ¾ from the other axis's tilt. Deterministic (one directional light, no bounces);
  // the 16-bit texels hold n to 1e-5.
  const auto dir = test::tempDir("textures", "normal_map");
  const double s30 = 0.5, c30 = std::sqrt(3.0) / 2.0;
  const std::string tiltU = constantPng(dir, "u.png", {(s30 + 1) / 2, 0.5, (c30 + 1) / 2});
  const std::string tiltV = constantPng(dir, "v.png", {0.5, (s30 + 1) / 2, (c30 + 1) / 2});
  auto frame = [&](const std::string& map, glm::dvec3 w) {
    char light[200];
    std::snprintf(light, sizeof light, "lights: [{type: directional, direction: [%.9f, %.9f, %.9f], irradiance_W_per_m2: 1}]\n",
                  -w.x, -w.y, -w.z);
    const std::string mat = map.empty() ? "{type: lambert, albedo: 0.8}" : "{type: lambert, albedo: 0.8, normal_map: {file: " + map + "}}";
    const std::string yaml = lookingAt({0.0, 0.0}, 0.0) + "render: {spp: 1, max_bounces: 0}\nmaterials: {m: " + mat + "}\n" +
                             "objects: [{shape: rectangle, size_m: [1, 1], material: m}]\n" + light;
    return test::bandStats(test::render(test::build(yaml), 2)).mean[0];
  };
  const double flat = frame("", {0, 0, 1});
  ASSERT_GT(flat, 0.0);
  struct Case {
    const std::string* map;
    glm::dvec3 w;
    double want;
  };
  const Case cases[] = {{&tiltU, {s30, 0, c30}, 1.0},  {&tiltU, {-s30, 0, c30}, 0.5}, {&tiltU, {0, s30, c30}, 0.75},
                        {&tiltV, {0, s30, c30}, 1.0},  {&tiltV, {0, -s30, c30}, 0.5}, {&tiltV, {s30, 0, c30}, 0.75}};
  for (const Case& c : cases)
    EXPECT_NEAR(frame(*c.map, c.w) / flat, c.want, 1e-4) << (c.map == &tiltU ? "+u tilt" : "+v tilt") << ", light from "
                                                          << c.w.x << ", " << c.w.y << ", " << c.w.z;
}

TEST(Textures, ARoughnessMapSetsEachPointsGgxRoughness) {
  // A conductor of n = 1, k = 100 (F = 0.9996 at normal incidence, nearer 1 beyond) with
  // roughness 0.8 times a map that is 64/255 on the left half and 1 on the right (the G channel,
  // glTF's), in a uniform sky, seen at 45°: each half returns its own GGX directional albedo
  // E(45°, α), α = (0.8·t)², by the quadrature above (F = 1), relative to a white Lambert plane's
  // return. Tolerance: 5 standard errors plus 2e-3 (F's 4e-4 and the quadrature's cells on the
  // sharp lobe).
  const auto dir = test::tempDir("textures", "roughness_map");
  const std::string map = halvesPng(dir, "rough.png", 64, 255);
  for (auto [u, t] : {std::pair{0.25, 64.0 / 255.0}, {0.75, 1.0}}) {
    const auto [got, se] = overWhite(lookingAt({u - 0.5, 0.0}, 45.0),
                                     "{type: conductor, n: 1, k: 100, roughness: 0.8, roughness_map: {file: " + map + "}}");
    const double alpha = (0.8 * t) * (0.8 * t), want = ggxAlbedo(kPi / 4.0, alpha);
    std::printf("roughness map %.3f (α %.4f): rendered %.5f ± %.5f, quadrature %.5f\n", t, alpha, got, se, want);
    EXPECT_NEAR(got, want, 5.0 * se + 2e-3) << "map value " << t;
  }
}

TEST(Textures, AMetallicMapMixesGltfsDielectricAndMetal) {
  // glTF's metallic-roughness with a white base colour and roughness 0.5, its metalness from a
  // map's B channel: 0 on the left half, 1 on the right. In a uniform sky, seen at 45°: the
  // dielectric half (a white base under its 4 % layer) returns all it receives, 1; the metal
  // half is a GGX reflector whose Schlick F with F0 = 1 is 1: E(45°, α = 0.25) by the quadrature
  // (relative to a white Lambert plane's return). Tolerance: 5 standard errors plus 3e-3 (the
  // dielectric's albedo table, 32 × 32 samples a cosine).
  const auto dir = test::tempDir("textures", "metallic_map");
  const std::string map = halvesPng(dir, "metal.png", 0, 255);
  for (auto [u, want] : {std::pair{0.25, 1.0}, {0.75, ggxAlbedo(kPi / 4.0, 0.25)}}) {
    const auto [got, se] = overWhite(lookingAt({u - 0.5, 0.0}, 45.0),
                                     "{type: metallic_roughness, base_color: 1, roughness: 0.5, metallic_map: {file: " + map + "}}");
    std::printf("metallic map at u = %.2f: rendered %.5f ± %.5f, expected %.5f\n", u, got, se, want);
    EXPECT_NEAR(got, want, 5.0 * se + 3e-3) << "u = " << u;
  }
}

TEST(Textures, BadMapsAreErrorsNamingTheKey) {
  const auto dir = test::tempDir("textures", "bad_maps");
  const std::string ok = halvesPng(dir, "ok.png", 10, 20);
  struct Case {
    std::string yaml;
    const char* message;
  };
  const Case cases[] = {
      {"materials: {m: {type: lambert, normal_map: {file: " + (dir / "missing.png").string() + "}}}", "materials.m.normal_map.file: "},
      {"materials: {m: {type: conductor, metal: Al, roughness_map: {file: " + ok + ", channel: a}}}",
       "materials.m.roughness_map.channel: "},
      {"materials: {m: {type: lambert, roughness_map: {file: " + ok + "}}}", "materials.m.roughness_map: "},
      {"materials: {m: {type: conductor, metal: Al, metallic_map: {file: " + ok + "}}}", "materials.m.metallic_map: "},
      {"materials: {m: {type: plastic, normal_map: {file: " + ok + ", scale: -1}}}", "materials.m.normal_map.scale: out of range"},
      {"materials: {m: {type: plastic, normal_map: {}}}", "materials.m.normal_map.file: required key is missing"},
  };
  for (const Case& c : cases) {
    const std::string e = test::configError(c.yaml);
    EXPECT_NE(e.find(c.message), std::string::npos) << c.yaml << "\n -> " << e;
    EXPECT_EQ(e.rfind("test.yaml:", 0), 0u) << e;
  }
}

}  // namespace camsim
