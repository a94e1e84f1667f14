// Image sequences: moving objects and cameras, motion blur over the exposure, rolling shutter
// from the sensor's line time, and the sequence's outputs (numbered frames, the TUM
// trajectory, per-frame timing). Against closed forms: a moving edge's blur ramp of v·t_exp
// px, a moving bar's rolling-shutter lean tan φ = v·t_line, the poses of a linear trajectory at
// each frame's mid-exposure; and against OpenCV: the camera's motion between two frames
// recovered by ORB, findEssentialMat and recoverPose.
#include <gtest/gtest.h>
#include <fmt/format.h>
#include <sys/wait.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <opencv2/calib3d.hpp>
#include <opencv2/core.hpp>
#include <opencv2/features2d.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <random>

#include "scene/motion.h"
#include "sim/default_config.h"
#include "sim/exr_io.h"
#include "sim/pipeline.h"
#include "test_util.h"

namespace camsim {
namespace {

namespace fs = std::filesystem;
constexpr double kPi = 3.14159265358979323846;

nlohmann::json metadataOf(const fs::path& p) { return nlohmann::json::parse(test::slurp(p)); }

RunSummary renderTo(const Config& cfg, const fs::path& out) {
  RunOptions o;
  o.outDir = out.string();
  o.threads = 2;
  return runRender(cfg, o);
}

// The luminance image of a frame's irradiance.exr.
cv::Mat luminance(const fs::path& exr) {
  const ExrChannels c = readExr(exr.string());
  cv::Mat m(c.height, c.width, CV_64F);
  const std::vector<float>& y = c.channels.at("Y");
  for (int j = 0; j < c.height; ++j)
    for (int i = 0; i < c.width; ++i) m.at<double>(j, i) = y[static_cast<size_t>(j) * c.width + i];
  return m;
}

// A texture of random blobs: `cells`² uniform values, upsampled (cubic) to size², blurred by σ px
// and spread over [lo, hi] of 8 bits.
void writeBlobTexture(const fs::path& p, unsigned seed, int cells, int size, double sigma, int lo, int hi) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<float> u(0.0f, 1.0f);
  cv::Mat noise(cells, cells, CV_32F);
  for (int j = 0; j < noise.rows; ++j)
    for (int i = 0; i < noise.cols; ++i) noise.at<float>(j, i) = u(rng);
  cv::Mat big;
  cv::resize(noise, big, {size, size}, 0, 0, cv::INTER_CUBIC);
  cv::GaussianBlur(big, big, {0, 0}, sigma);
  cv::normalize(big, big, lo, hi, cv::NORM_MINMAX);
  big.convertTo(big, CV_8U);
  cv::imwrite(p.string(), big);
}

// A 50 mm pinhole at the origin looking along +y (z up) on 10 µm pixels: 1 px is 0.2 mm at 1 m.
constexpr const char* kBench = R"(
render: {spp: 64}
camera: {model: pinhole, position_m: [0, 0, 0], look_at_m: [0, 1, 0], up: [0, 0, 1], focal_length_mm: 50}
materials: {lamp: {type: emissive, radiance_W_per_sr_m2: 1}}
)";

// A Lambertian plane seen from 2 m straight above (4 mm per px at the plane, 200 × 20 px),
// exposed for 10 ms: its lights are added after.
std::string planeUnderLights(int spp) {
  return fmt::format(R"(
render: {{spp: {}}}
camera: {{model: pinhole, position_m: [0, 0, 2], look_at_m: [0, 0, 0], up: [0, 1, 0], focal_length_mm: 10}}
sensor: {{enabled: false, resolution_px: [200, 20], pixel_pitch_um: 20, exposure_time_ms: 10}}
materials: {{m: {{type: lambert, albedo: 0.5}}}}
objects: [{{shape: rectangle, size_m: [4, 4], material: m}}]
)", spp);
}

}  // namespace

TEST(Sequence, AMovingEdgeBlursOverVTimesTheExposure) {
  // An emitting half-plane's edge at 1 m crosses the view at 0.8 m/s = 4000 px/s during a 10 ms
  // exposure: its image ramps over L = v·t_exp = 40 px. The profile's differences are the ramp's
  // density (a box of L) convolved with the pixel box twice (the pixel's own and the
  // difference), so their variance is (L² + 2)/12 (the sampling of the variance at whole pixels
  // errs by at most 1/4 px², 0.2 % of it). With motion blur off the edge is sharp.
  // Measured at 64 and 256 spp, seeds 1 and 2: L = 39.994–40.017 px. The emitter is an object
  // with an emissive material, or a rectangle light (geometry that is also sampled as a light).
  const fs::path d = test::tempDir("sequence", "blur");
  const std::string emitter = R"(
    size_m: [0.5, 0.1]
    transform: {rotate_deg: [90, 0, 0]}
    motion:
      - {t_s: 0, translate_m: [0.246, 1, 0]}
      - {t_s: 1, translate_m: [1.046, 1, 0]}
)";
  const std::string head = std::string(kBench) + R"(
sensor: {enabled: false, resolution_px: [160, 40], pixel_pitch_um: 10, exposure_time_ms: 10}
sequence: {frames: 1}
)";
  for (const bool light : {false, true})
  for (const bool blur : {true, false}) {
    SCOPED_TRACE(std::string(light ? "rectangle light, " : "emissive object, ") + (blur ? "motion blur" : "no motion blur"));
    const std::string yaml = head + (light ? "lights:\n  - type: rectangle\n    radiance_W_per_sr_m2: 1"
                                           : "objects:\n  - shape: rectangle\n    material: lamp") + emitter;
    const fs::path out = d / ((light ? "light_" : "object_") + std::string(blur ? "blur" : "sharp"));
    renderTo(test::configFrom(yaml, {{"sequence.motion_blur", blur ? "true" : "false", ""}}), out);
    cv::Mat y = luminance(out / "frames/000000/irradiance.exr");
    // The pinhole's cos⁴θ falloff taken out (tan θ = r·pitch/f): over the frame it is 4·10⁻⁴,
    // which at 50–80 px from the ramp would bias its variance by −1.5 px².
    for (int j = 0; j < y.rows; ++j)
      for (int i = 0; i < y.cols; ++i) {
        const double r = std::hypot(i - 79.5, j - 19.5) * 10e-6 / 50e-3, c2 = 1.0 / (1.0 + r * r);
        y.at<double>(j, i) /= c2 * c2;
      }
    cv::Mat profile;
    cv::reduce(y, profile, 0, cv::REDUCE_AVG, CV_64F);
    const double lo = cv::mean(profile.colRange(0, 10))[0], hi = cv::mean(profile.colRange(150, 160))[0];
    ASSERT_GT(hi, 0.0);
    EXPECT_LT(lo, 1e-9 * hi);
    double s = 0, m1 = 0, m2 = 0;
    for (int x = 0; x + 1 < profile.cols; ++x) {
      const double dx = (profile.at<double>(0, x + 1) - profile.at<double>(0, x)) / (hi - lo);
      s += dx, m1 += dx * (x + 0.5), m2 += dx * (x + 0.5) * (x + 0.5);
    }
    const double mean = m1 / s, var = m2 / s - mean * mean;
    EXPECT_NEAR(s, 1.0, 1e-3);
    // The ramp is centred where the edge is at mid-exposure: the image centre, x = 79.5.
    EXPECT_NEAR(mean, 79.5, 0.05);
    if (blur) {
      const double L = std::sqrt(12.0 * var - 2.0);
      EXPECT_NEAR(L, 40.0, 0.02 * 40.0) << "ramp length " << L;
      EXPECT_NEAR(L, 40.0, 0.002 * 40.0) << "ramp length " << L;  // the spread over seeds and spp
    } else {
      EXPECT_LT(var, 2.5 / 12.0);  // the two pixel boxes' 2/12 and the edge's sub-pixel place
    }
  }
}

TEST(Sequence, ARollingShutterLeansAMovingBarByVTimesTheLineTime) {
  // A 4 mm bar at 1 m moving at 0.8 m/s (4000 px/s), rows read 20 µs apart: row y sees the bar
  // 4000·20e-6 = 0.08 px further right than row y − 1, tan φ = v·t_line. The 1 ms exposure blurs
  // each row's bar symmetrically about its mid-exposure place, so the centroids keep the lean. A
  // global shutter with the same line time does not lean.
  const fs::path d = test::tempDir("sequence", "rolling");
  const std::string yaml = std::string(kBench) + R"(
sensor: {enabled: false, resolution_px: [160, 100], pixel_pitch_um: 10, exposure_time_ms: 1,
         readout: {shutter: rolling, line_time_us: 20}}
objects:
  - shape: rectangle
    size_m: [0.004, 0.03]
    material: lamp
    transform: {rotate_deg: [90, 0, 0]}
    motion:
      - {t_s: 0, translate_m: [-0.0016, 1, 0]}
      - {t_s: 1, translate_m: [0.7984, 1, 0]}
sequence: {frames: 1}
)";
  for (const char* shutter : {"rolling", "global"}) {
    SCOPED_TRACE(shutter);
    const fs::path out = d / shutter;
    renderTo(test::configFrom(yaml, {{"sensor.readout.shutter", shutter, ""}}), out);
    const cv::Mat y = luminance(out / "frames/000000/irradiance.exr");
    // Least squares of the row centroids against the row.
    double sy = 0, sx = 0, syy = 0, sxy = 0;
    for (int j = 0; j < y.rows; ++j) {
      double w = 0, wx = 0;
      for (int i = 0; i < y.cols; ++i) w += y.at<double>(j, i), wx += y.at<double>(j, i) * i;
      ASSERT_GT(w, 0.0);
      const double cx = wx / w;
      sy += j, sx += cx, syy += double(j) * j, sxy += j * cx;
    }
    const double n = y.rows, slope = (n * sxy - sy * sx) / (n * syy - sy * sy);
    if (std::string(shutter) == "rolling") {
      EXPECT_NEAR(slope, 0.08, 0.02 * 0.08) << "tan φ " << slope;
      EXPECT_NEAR(slope, 0.08, 0.002 * 0.08) << "tan φ " << slope;  // centroids to ~0.005 px at 64 spp
      const nlohmann::json f = metadataOf(out / "frames/000000/metadata.json")["frame"];
      EXPECT_EQ(f["shutter"], "rolling");
      EXPECT_NEAR(f["last_row_exposure_s"][0].get<double>(), 99 * 20e-6, 1e-12);
      EXPECT_NEAR(f["last_row_exposure_s"][1].get<double>(), 99 * 20e-6 + 1e-3, 1e-12);
      EXPECT_NEAR(f["readout_s"].get<double>(), 100 * 20e-6, 1e-12);
    } else {
      EXPECT_NEAR(slope, 0.0, 2e-4);
    }
  }
}

TEST(Sequence, AFlickeringLightBandsARollingShutterFrameAsItsMeanOverEachRowsExposure) {
  // A pinhole seeing only a sky whose power is 1 + 0.5·cos(2π·100 Hz·t): a rolling shutter reads
  // row y over [y·t_line, y·t_line + T] (t_line = 50 µs, T = 1 ms, 200 rows: one flicker period
  // down the frame), so the row's irradiance over a steady sky's is the mean of the modulation
  // over that window, 1 + 0.5·[sin ω(t_y + T) − sin ω t_y]/(ωT) (written here in closed form). The
  // 64 stratified times per pixel leave ~10⁻⁴ of the integral (measured: 7.3·10⁻⁵ at worst).
  const fs::path d = test::tempDir("sequence", "flicker");
  const std::string yaml = R"(
render: {spp: 64}
camera: {model: pinhole, position_m: [0, 0, 0], look_at_m: [0, 1, 0], up: [0, 0, 1], focal_length_mm: 50}
sensor: {enabled: false, resolution_px: [32, 200], pixel_pitch_um: 10, exposure_time_ms: 1,
         readout: {shutter: rolling, line_time_us: 50}}
lights: [{type: environment, radiance_W_per_sr_m2: 1, flicker: {frequency_Hz: 100, depth: 0.5, phase_deg: 0}}]
sequence: {frames: 1}
)";
  renderTo(test::configFrom(yaml), d / "flicker");
  renderTo(test::configFrom(yaml, {{"lights.0.flicker.depth", "0", ""}}), d / "steady");
  const cv::Mat f = luminance(d / "flicker/frames/000000/irradiance.exr"), s = luminance(d / "steady/frames/000000/irradiance.exr");
  const double w = 2.0 * kPi * 100.0, T = 1e-3;
  double worst = 0.0, lo = 10, hi = 0;
  for (int y = 0; y < f.rows; ++y) {
    const double ty = y * 50e-6, want = 1.0 + 0.5 * (std::sin(w * (ty + T)) - std::sin(w * ty)) / (w * T);
    const double got = cv::mean(f.row(y))[0] / cv::mean(s.row(y))[0];
    worst = std::max(worst, std::abs(got - want));
    lo = std::min(lo, got), hi = std::max(hi, got);
  }
  std::printf("flicker bands: largest departure from the closed form %.2e, rows span %.4f..%.4f\n", worst, lo, hi);
  EXPECT_LT(worst, 3e-4) << "the largest row's departure from the closed form";
  EXPECT_GT(hi - lo, 0.9);  // 1 ± 0.492: the bands are there
  EXPECT_NE(test::configError("lights: [{type: environment, radiance_W_per_sr_m2: 1, flicker: {frequency_Hz: 100}}]")
                .find("lights.0.flicker: flicker needs a `sequence:` section"),
            std::string::npos);
}

TEST(Sequence, APointLightMovingDuringTheExposureGivesItsTimeAveragedIrradiance) {
  // A 1 W/sr point light 0.5 m above a Lambertian plane sweeps x from −0.5 to 0.5 m during a 10 ms
  // exposure; a camera 2 m up looks straight down (4 mm per px along x). The plane's irradiance
  // averaged over the sweep, over that of the light standing at x = 0, is in closed form
  // [F(x + 0.5) − F(x − 0.5)]·(x² + h²)^{3/2}/h with F(u) = u/(h·√(u² + h²)) (the time mean of
  // I·h/r³): every camera factor cancels in the ratio. Measured: 1.1·10⁻³ at worst (64 stratified
  // times per pixel over a peaked integrand).
  const fs::path d = test::tempDir("sequence", "moving_light");
  const std::string yaml = planeUnderLights(64) + "lights: [{type: point, position_m: [0, 0, 0.5], intensity_W_per_sr: 1}]\n";
  renderTo(test::configFrom(yaml), d / "still");
  renderTo(test::configFrom(yaml, {{"sequence.frames", "1", ""},
                                   {"lights.0.motion", "[{t_s: 0, position_m: [-0.5, 0, 0.5]}, {t_s: 0.01, position_m: [0.5, 0, 0.5]}]", ""}}),
           d / "moving");
  const cv::Mat a = luminance(d / "moving/frames/000000/irradiance.exr"), b = luminance(d / "still/irradiance.exr");
  cv::Mat pa, pb;
  cv::reduce(a, pa, 0, cv::REDUCE_AVG, CV_64F);
  cv::reduce(b, pb, 0, cv::REDUCE_AVG, CV_64F);
  const double h = 0.5;
  auto F = [&](double u) { return u / (h * std::sqrt(u * u + h * h)); };
  double worst = 0.0;
  for (int i = 0; i < pa.cols; ++i) {
    const double x = (i - 99.5) * 0.004;
    const double want = (F(x + 0.5) - F(x - 0.5)) * std::pow(x * x + h * h, 1.5) / h;
    worst = std::max(worst, std::abs(pa.at<double>(0, i) / pb.at<double>(0, i) / want - 1.0));
  }
  std::printf("moving light: largest relative departure from the time-averaged closed form %.2e\n", worst);
  EXPECT_LT(worst, 2e-3);
  // The same sweep from a TUM file renders the same bits.
  std::ofstream(d / "light.txt") << "# t x y z qx qy qz qw\n0 -0.5 0 0.5 0 0 0 1\n0.01 0.5 0 0.5 0 0 0 1\n";
  renderTo(test::configFrom(yaml, {{"sequence.frames", "1", ""}, {"lights.0.motion", "{tum_file: " + (d / "light.txt").string() + "}", ""}}),
           d / "tum");
  EXPECT_TRUE(cv::countNonZero(luminance(d / "tum/frames/000000/irradiance.exr") != a) == 0);
  EXPECT_NE(test::configError("lights: [{type: environment, radiance_W_per_sr_m2: 1, motion: [{t_s: 0}]}]\n"
                              "sequence: {frames: 1}")
                .find("lights.0.motion: an environment light surrounds the scene and does not move"),
            std::string::npos);
}

TEST(Sequence, MovingAreaLightsGiveTheirTimeAveragedIrradiance) {
  // Area lights 0.3 m to the side of a camera's view (h = 0.5 m above a Lambertian plane; 4 mm
  // per px) move during a 10 ms exposure. A still 1 W/sr point light at (0, y₀, h) calibrates
  // every pixel: its irradiance is I·h/r³. Then the moving lights' irradiance, per pixel, against
  //  - a sphere (r = 5 cm, radiance L) sweeping x over [−0.5, 0.5] m: a sphere above the horizon
  //    is exactly a point source of I = π·L·r², so the time mean is π·L·r²·h·[F(x + ½) − F(x − ½)]
  //    with F(u) = u/(c²·√(u² + c²)), c² = (y − y₀)² + h² (closed form);
  //  - a 0.2 m square emitting downward, sliding x over [−0.3, 0.3] m while turning 30° about x
  //    toward the view: L·∫∫ cosθ·cosθ'/d² dA dt, integrated numerically here (midpoints, 16² on the
  //    square, 100 in time: below 10⁻⁴).
  // Both are sampled as lights (their shadow rays must reach the moving geometry the rays see)
  // and found by the plane's BSDF rays (MIS, the light's pdf where it is at the ray's time).
  const fs::path d = test::tempDir("sequence", "moving_area_lights");
  const std::string head = planeUnderLights(256);
  const double h = 0.5, y0 = 0.3, L = 100.0, R = 0.05, side = 0.2;
  renderTo(test::configFrom(head + "lights: [{type: point, position_m: [0, 0.3, 0.5], intensity_W_per_sr: 1}]"), d / "point");
  renderTo(test::configFrom(head + R"(
sequence: {frames: 1}
lights:
  - {type: sphere, radius_m: 0.05, radiance_W_per_sr_m2: 100,
     motion: [{t_s: 0, position_m: [-0.5, 0.3, 0.5]}, {t_s: 0.01, position_m: [0.5, 0.3, 0.5]}]}
)"), d / "sphere");
  renderTo(test::configFrom(head + R"(
sequence: {frames: 1}
lights:
  - type: rectangle
    size_m: [0.2, 0.2]
    radiance_W_per_sr_m2: 100
    transform: {translate_m: [0, 0.3, 0.5], rotate_deg: [180, 0, 0]}
    motion:
      - {t_s: 0, translate_m: [-0.3, 0.3, 0.5], rotate_deg: [180, 0, 0]}
      - {t_s: 0.01, translate_m: [0.3, 0.3, 0.5], rotate_deg: [150, 0, 0]}
)"), d / "rect");
  const cv::Mat point = luminance(d / "point/irradiance.exr"), sphere = luminance(d / "sphere/frames/000000/irradiance.exr"),
                rect = luminance(d / "rect/frames/000000/irradiance.exr");
  // The pixel centres on the plane: x right, y up the image (the camera's up is +y).
  auto xOf = [](int i) { return (i - 99.5) * 0.004; };
  auto yOf = [](int j) { return (9.5 - j) * 0.004; };
  // The rectangle's irradiance at (x, y, 0), integrated over its surface and the exposure.
  auto rectIrradiance = [&](double x, double y) {
    constexpr int kT = 100, kA = 16;
    double sum = 0.0;
    for (int it = 0; it < kT; ++it) {
      const double tau = (it + 0.5) / kT, alpha = (180.0 - 30.0 * tau) * kPi / 180.0;
      const double cx = -0.3 + 0.6 * tau;
      const double nY = -std::sin(alpha), nZ = std::cos(alpha);  // R_x(α)·(0, 0, 1)
      for (int a = 0; a < kA; ++a)
        for (int b = 0; b < kA; ++b) {
          const double u = ((a + 0.5) / kA - 0.5) * side, v = ((b + 0.5) / kA - 0.5) * side;
          // R_x(α)·(u, v, 0) + centre
          const double qx = cx + u, qy = y0 + v * std::cos(alpha), qz = h + v * std::sin(alpha);
          const double dx = x - qx, dy = y - qy, dz = -qz, d2 = dx * dx + dy * dy + dz * dz, dist = std::sqrt(d2);
          const double cosLight = (nY * dy + nZ * dz) / dist, cosPlane = qz / dist;
          if (cosLight > 0.0) sum += cosLight * cosPlane / d2;
        }
    }
    return L * sum * (side * side) / (kA * kA) / kT;
  };
  cv::Mat sphereRatio(point.size(), CV_64F), rectRatio(point.size(), CV_64F);
  for (int j = 0; j < point.rows; ++j)
    for (int i = 0; i < point.cols; ++i) {
      const double x = xOf(i), y = yOf(j), c2 = (y - y0) * (y - y0) + h * h;
      const double ePoint = h / std::pow(x * x + c2, 1.5);
      const double k = point.at<double>(j, i) / ePoint;  // this pixel's output per W/m² on the plane
      auto F = [&](double u) { return u / (c2 * std::sqrt(u * u + c2)); };
      const double eSphere = kPi * L * R * R * h * (F(x + 0.5) - F(x - 0.5));
      sphereRatio.at<double>(j, i) = sphere.at<double>(j, i) / k / eSphere;
      rectRatio.at<double>(j, i) = rect.at<double>(j, i) / k / rectIrradiance(x, y);
    }
  // Column means (20 pixels, 5120 paths each) and the frame's mean. The bounds are the render
  // noise: the pixels' spread (σ 0.21 % sphere, 1.1 % square, measured) over √20 is 4.6·10⁻⁴ and
  // 2.5·10⁻³ per column, whose worst of 200 is ≈ 3σ: bounded at 4·10⁻³ and 1.2·10⁻²; the frame's
  // mean over 4000 pixels, σ 3.3·10⁻⁵ and 1.7·10⁻⁴: bounded at 3·10⁻⁴ and 8·10⁻⁴. Measured: worst
  // columns 1.6·10⁻³ and 6.8·10⁻³, frame means 0.99991 and 0.99984. A square that slid without
  // turning would read 12 % low (its cosine toward the view at mid-exposure, 0.86 against 0.96).
  struct Bound {
    const char* name;
    cv::Mat ratio;
    double column, frame;
  };
  for (const Bound& b : {Bound{"sphere", sphereRatio, 4e-3, 3e-4}, Bound{"square", rectRatio, 1.2e-2, 8e-4}}) {
    SCOPED_TRACE(b.name);
    cv::Mat col;
    cv::reduce(b.ratio, col, 0, cv::REDUCE_AVG, CV_64F);
    double worst = 0.0;
    for (int i = 0; i < col.cols; ++i) worst = std::max(worst, std::abs(col.at<double>(0, i) - 1.0));
    cv::Scalar mean, sd;
    cv::meanStdDev(b.ratio, mean, sd);
    std::printf("moving %s light: frame mean %.5f, pixels' sigma %.2e, worst column %.2e\n", b.name, mean[0], sd[0], worst);
    EXPECT_LT(worst, b.column);
    EXPECT_NEAR(mean[0], 1.0, b.frame);
  }
  // The sphere's sweep from a TUM file (positions; identity rotations) renders the same bits.
  std::ofstream(d / "sphere.txt") << "0 -0.5 0.3 0.5 0 0 0 1\n0.01 0.5 0.3 0.5 0 0 0 1\n";
  renderTo(test::configFrom(head + "sequence: {frames: 1}\nlights: [{type: sphere, radius_m: 0.05, radiance_W_per_sr_m2: 100, "
                                   "motion: {tum_file: " + (d / "sphere.txt").string() + "}}]"),
           d / "sphere_tum");
  EXPECT_EQ(cv::countNonZero(luminance(d / "sphere_tum/frames/000000/irradiance.exr") != sphere), 0);
  // Each kind of light takes its own keys: a sphere has no direction, a rectangle moves by its transform.
  EXPECT_NE(test::configError("lights: [{type: sphere, radius_m: 0.1, radiance_W_per_sr_m2: 1, motion: [{t_s: 0, direction: [0, 0, 1]}]}]\n"
                              "sequence: {frames: 1}")
                .find("lights.0.motion.0.direction: unknown key 'direction' (known here: hold, position_m, t_s)"),
            std::string::npos);
  EXPECT_NE(test::configError("lights: [{type: rectangle, radiance_W_per_sr_m2: 1, motion: [{t_s: 0, position_m: [0, 0, 1]}]}]\n"
                              "sequence: {frames: 1}")
                .find("lights.0.motion.0.position_m: unknown key 'position_m' (known here: hold, rotate_deg, t_s, translate_m)"),
            std::string::npos);
}

TEST(Sequence, AStillSceneWithMotionOnIsBitIdenticalToAStillRender) {
  // The default scene as a one-frame sequence with motion blur on, the camera and a ball given
  // keyframes that do not move: every ray carries a time, and nothing else changes.
  const fs::path d = test::tempDir("sequence", "still");
  const std::vector<Override> base = {{"render.spp", "4", ""}, {"sensor.roi_px", "[200, 120, 160, 120]", ""}};
  std::vector<Override> seq = base;
  seq.push_back({"sequence.frames", "1", ""});
  seq.push_back({"sequence.motion_blur", "true", ""});
  seq.push_back({"camera.motion", "[{t_s: 0}, {t_s: 0.5, hold: true}, {t_s: 1}]", ""});
  seq.push_back({"objects.2.motion", "[{t_s: 0}, {t_s: 1}]", ""});
  renderTo(parseConfig(defaultConfigYaml(), "default", ".", base), d / "still");
  renderTo(parseConfig(defaultConfigYaml(), "default", ".", seq), d / "seq");
  const ExrChannels a = readExr((d / "still/irradiance.exr").string());
  const ExrChannels b = readExr((d / "seq/frames/000000/irradiance.exr").string());
  ASSERT_EQ(a.channels.size(), b.channels.size());
  for (const auto& [name, data] : a.channels) EXPECT_TRUE(data == b.channels.at(name)) << name;
  EXPECT_EQ(test::slurp(d / "still/raw.png"), test::slurp(d / "seq/frames/000000/raw.png"));
}

TEST(Sequence, FramesTrajectoryAndTimingFollowTheSequence) {
  // A camera gliding 0.1 m/s along x and turning 10°/s about z (keyframes 0 s and 1 s), three
  // frames at 10 fps, 5 ms exposures: frame k's mid-exposure is k/10 + 2.5 ms, where the pose is
  // the linear and slerp interpolation of the keyframes (written here from the closed form).
  const fs::path d = test::tempDir("sequence", "trajectory");
  const std::string yaml = R"(
render: {spp: 2}
camera:
  position_m: [0, -1, 0.3]
  look_at_m: [0, 0, 0.3]
  motion:
    - {t_s: 0, position_m: [0, -1, 0.3], look_at_m: [0, 0, 0.3]}
    - {t_s: 1, position_m: [0.1, -1, 0.3], look_at_m: [-0.07632698, 0, 0.3]}
sensor: {resolution_px: [64, 48], exposure_time_ms: 5}
materials: {m: {type: lambert, albedo: 0.5}}
objects: [{shape: rectangle, size_m: [4, 4], material: m, transform: {rotate_deg: [90, 0, 0], translate_m: [0, 1, 0]}}]
lights: [{type: environment, radiance_W_per_sr_m2: 1}]
sequence: {frames: 3, fps: 10}
)";
  renderTo(test::configFrom(yaml), d / "a");
  const Trajectory tr = readTumTrajectory((d / "a/trajectory.txt").string());
  ASSERT_EQ(tr.keys().size(), 3u);
  const double yaw = std::atan(0.17632698);  // 10° to 1e-8
  for (int k = 0; k < 3; ++k) {
    SCOPED_TRACE(k);
    const double t = k / 10.0 + 0.0025;
    const Keyframe& key = tr.keys()[k];
    EXPECT_NEAR(key.t_s, t, 1e-9);
    EXPECT_NEAR(key.pose.t.x, 0.1 * t, 1e-11);
    EXPECT_NEAR(key.pose.t.y, -1.0, 1e-11);
    // The optical axis turned by t·yaw about +z from +y (leftwards: towards −x).
    const glm::dvec3 axis = key.pose.q.rotate({0, 0, 1});
    EXPECT_NEAR(axis.x, -std::sin(t * yaw), 1e-9);
    EXPECT_NEAR(axis.y, std::cos(t * yaw), 1e-9);
    EXPECT_NEAR(axis.z, 0.0, 1e-9);
    const nlohmann::json m = metadataOf(d / fmt::format("a/frames/{:06d}/metadata.json", k));
    EXPECT_NEAR(m["frame"]["start_s"].get<double>(), k / 10.0, 1e-12);
    EXPECT_NEAR(m["frame"]["frame_duration_s"].get<double>(), 0.1, 1e-12);
    EXPECT_NEAR(m["frame"]["first_row_exposure_s"][1].get<double>(), k / 10.0 + 0.005, 1e-12);
    EXPECT_NEAR(m["pose"]["position_m"][0].get<double>(), 0.1 * t, 1e-11);
    EXPECT_TRUE(fs::exists(d / fmt::format("a/frames/{:06d}/raw.png", k)));
  }
  const nlohmann::json top = metadataOf(d / "a/metadata.json");
  EXPECT_EQ(top["sequence"]["frame_count"], 3);
  int sceneBuilds = 0;
  for (const auto& st : top["stages"]) sceneBuilds += st["stage"] == "scene_build";
  EXPECT_EQ(sceneBuilds, 1);
  // The trajectory read back as the camera's motion: the same poses to the file's 12 digits.
  std::ofstream(d / "b.yaml") << std::string(yaml).replace(yaml.find("  motion:"), yaml.find("sensor:") - yaml.find("  motion:"),
                                                           "  motion: {tum_file: a/trajectory.txt}\n");
  renderTo(loadConfigFile((d / "b.yaml").string(), {}), d / "b");
  const Trajectory back = readTumTrajectory((d / "b/trajectory.txt").string());
  for (int k = 0; k < 3; ++k) {
    EXPECT_NEAR(back.keys()[k].pose.t.x, tr.keys()[k].pose.t.x, 1e-11);
    EXPECT_NEAR(std::abs(back.keys()[k].pose.q.dot(tr.keys()[k].pose.q)), 1.0, 1e-11);
  }
}

TEST(Sequence, ARigRidesTheMovingCameraFrameWithFixedExtrinsics) {
  // A stereo pair 0.12 m apart (the right camera toed in by 2°) on a rig moving from (0, −1.5,
  // 0.5) to (0.2, −1.4, 0.5) in 1 s while it turns: at every frame's mid-exposure the cameras'
  // midpoint is the rig's centre on that straight line, they stay 0.12 m apart along the left
  // camera's x axis and 2° apart in rotation; the scene is built once for both.
  const fs::path d = test::tempDir("sequence", "rig");
  const Config cfg = test::configFrom(R"(
render: {spp: 2}
camera: {position_m: [0, -1.5, 0.5], look_at_m: [0, 0, 0.3], up: [0, 0, 1], focal_length_mm: 4,
         motion: [{t_s: 0}, {t_s: 1, position_m: [0.2, -1.4, 0.5], look_at_m: [0.3, 0, 0.3]}]}
sensor: {resolution_px: [64, 48], pixel_pitch_um: 20}
materials: {m: {type: lambert, albedo: 0.5}}
objects: [{shape: rectangle, size_m: [3, 3], material: m, transform: {rotate_deg: [90, 0, 0], translate_m: [0, 1, 0]}}]
lights: [{type: environment, radiance_W_per_sr_m2: 1}]
rig:
  - {name: left, offset_m: [-0.06, 0, 0]}
  - {name: right, offset_m: [0.06, 0, 0], rotate_deg: [0, 2, 0]}
sequence: {frames: 3, fps: 10}
)");
  renderTo(cfg, d / "out");
  const Trajectory l = readTumTrajectory((d / "out/left/trajectory.txt").string());
  const Trajectory r = readTumTrajectory((d / "out/right/trajectory.txt").string());
  ASSERT_EQ(l.keys().size(), 3u);
  ASSERT_EQ(r.keys().size(), 3u);
  for (int k = 0; k < 3; ++k) {
    SCOPED_TRACE(k);
    const Pose a = l.keys()[k].pose, b = r.keys()[k].pose;
    const double t = l.keys()[k].t_s;
    EXPECT_NEAR(t, k / 10.0 + 0.0015, 1e-9);
    const glm::dvec3 mid = 0.5 * (a.t + b.t), want = glm::dvec3(0, -1.5, 0.5) + t * glm::dvec3(0.2, 0.1, 0.0);
    EXPECT_NEAR(glm::length(mid - want), 0.0, 1e-10);
    EXPECT_NEAR(glm::length(b.t - a.t), 0.12, 1e-10);
    EXPECT_NEAR(glm::dot(glm::normalize(b.t - a.t), a.q.rotate({1, 0, 0})), 1.0, 1e-10);
    EXPECT_NEAR(2.0 * std::acos(std::min(1.0, std::abs(a.q.dot(b.q)))) * 180.0 / kPi, 2.0, 1e-6);
    EXPECT_TRUE(fs::exists(d / fmt::format("out/right/frames/{:06d}/raw.png", k)));
  }
  const nlohmann::json top = metadataOf(d / "out/metadata.json");
  EXPECT_NEAR(top["rig"]["extrinsics"][1]["baseline_m"].get<double>(), 0.12, 1e-12);
  int builds = 0;
  for (const auto& st : top["stages"]) builds += st["stage"] == "scene_build";
  EXPECT_EQ(builds, 1);
  // In memory, frame by frame: every camera's frame k at once, the CLI's raw DN and timing.
  SequenceInMemory mem(cfg, 2);
  ASSERT_EQ(mem.cameras(), (std::vector<std::string>{"left", "right"}));
  EXPECT_THROW(mem.render(), std::logic_error);
  for (int k = 0; k < 3; ++k) {
    const std::vector<InMemoryFrame> frames = mem.renderCameras();
    ASSERT_EQ(frames.size(), 2u);
    for (int c = 0; c < 2; ++c) {
      const std::string name = mem.cameras()[c];
      SCOPED_TRACE(name + " frame " + std::to_string(k));
      const fs::path folder = d / "out" / name / fmt::format("frames/{:06d}", k);
      const cv::Mat png = cv::imread((folder / "raw.png").string(), cv::IMREAD_UNCHANGED);
      ASSERT_EQ(frames[c].raw.dn.size(), png.total());
      EXPECT_TRUE(std::equal(frames[c].raw.dn.begin(), frames[c].raw.dn.end(), png.ptr<uint16_t>()));
      const nlohmann::json meta = nlohmann::json::parse(frames[c].metadataJson);
      EXPECT_EQ(meta["frame"], metadataOf(folder / "metadata.json")["frame"]);
      EXPECT_EQ(meta["rig_camera"]["name"], name);
    }
  }
  EXPECT_THROW(mem.renderCameras(), std::out_of_range);
}

TEST(Sequence, TheMotionBetweenTwoFramesIsRecoveredByTheEssentialMatrix) {
  // A floor, a wall and two boxes textured with random blobs, seen by a 640×480 camera that moves
  // 0.3 m sideways and 0.05 m forward and turns 20.5° between two frames. SIFT features (Lowe's
  // ratio test, 0.75), cv::findEssentialMat (RANSAC, 1 px) and cv::recoverPose give the rotation
  // within 1° and the translation's direction within 2° of the ground truth in trajectory.txt
  // (measured over render seeds 1, 5, 9: rotation 0.91°, 0.90°, 0.17°, translation 0.48°, 1.27°,
  // 0.35° — the estimator's own spread on these planes, with LMedS or a 0.5 px threshold too;
  // ORB's corners on these blobs are too coarse: 2° and 5.6°).
  const fs::path d = test::tempDir("sequence", "essential");
  writeBlobTexture(d / "blobs.png", 7, 64, 1024, 4.0, 10, 245);
  std::ofstream(d / "room.yaml") << R"(
render: {spp: 8, bands: 3}
camera:
  position_m: [0, -1, 0.5]
  look_at_m: [0, 0, 0.3]
  focal_length_mm: 4
  motion:
    - {t_s: 0, position_m: [-0.15, -1.0, 0.5], look_at_m: [0.0, 0, 0.3]}
    - {t_s: 1, position_m: [0.15, -0.95, 0.53], look_at_m: [-0.05, 0, 0.3]}
sensor: {resolution_px: [640, 480], pixel_pitch_um: 6, exposure_time_ms: 0.2, cfa: mono, full_well_e: 20000}
materials: {tex: {type: lambert, albedo: {image: {file: blobs.png}}}}
objects:
  - {shape: rectangle, size_m: [3, 3], material: tex, transform: {translate_m: [0, 0.5, 0]}}
  - {shape: rectangle, size_m: [3, 1.5], material: tex, transform: {rotate_deg: [90, 0, 0], translate_m: [0, 1.0, 0.75]}}
  - {shape: box, size_m: [0.4, 0.4, 0.4], material: tex, transform: {rotate_deg: [0, 0, 20], translate_m: [-0.35, 0.2, 0.2]}}
  - {shape: box, size_m: [0.3, 0.3, 0.3], material: tex, transform: {rotate_deg: [0, 0, -30], translate_m: [0.4, -0.1, 0.15]}}
lights: [{type: environment, radiance_W_per_sr_m2: 20}]
sequence: {frame_times_s: [0, 0.997]}
)";
  renderTo(loadConfigFile((d / "room.yaml").string(), {}), d / "out");
  const cv::Mat a = cv::imread((d / "out/frames/000000/preview.png").string(), cv::IMREAD_GRAYSCALE);
  const cv::Mat b = cv::imread((d / "out/frames/000001/preview.png").string(), cv::IMREAD_GRAYSCALE);
  ASSERT_FALSE(a.empty());
  ASSERT_FALSE(b.empty());
  auto sift = cv::SIFT::create(3000);
  std::vector<cv::KeyPoint> ka, kb;
  cv::Mat da, db;
  sift->detectAndCompute(a, cv::noArray(), ka, da);
  sift->detectAndCompute(b, cv::noArray(), kb, db);
  std::vector<std::vector<cv::DMatch>> knn;
  cv::BFMatcher(cv::NORM_L2).knnMatch(da, db, knn, 2);
  std::vector<cv::Point2f> pa, pb;
  for (const auto& m : knn)
    if (m.size() == 2 && m[0].distance < 0.75f * m[1].distance)
      pa.push_back(ka[m[0].queryIdx].pt), pb.push_back(kb[m[0].trainIdx].pt);
  ASSERT_GT(pa.size(), 200u);
  const nlohmann::json meta = metadataOf(d / "out/frames/000000/metadata.json");
  cv::Mat K(3, 3, CV_64F);
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 3; ++c) K.at<double>(r, c) = meta["intrinsics"]["camera_matrix"][r][c].get<double>();
  cv::Mat inliers;
  const cv::Mat E = cv::findEssentialMat(pa, pb, K, cv::RANSAC, 0.9999, 1.0, inliers);
  cv::Mat R, t;
  const int good = cv::recoverPose(E, pa, pb, K, R, t, inliers);
  EXPECT_GT(good, 100);
  // Ground truth from the trajectory: X_k = R_kᵀ(X − C_k), so X_1 = R_1ᵀR_0·X_0 + R_1ᵀ(C_0 − C_1).
  const Trajectory tr = readTumTrajectory((d / "out/trajectory.txt").string());
  const Pose p0 = tr.keys()[0].pose, p1 = tr.keys()[1].pose;
  const Quat qRel = p1.q.conj() * p0.q;
  const glm::dvec3 tRel = p1.q.unrotate(p0.t - p1.t);
  cv::Mat Rt(3, 3, CV_64F);
  for (int c = 0; c < 3; ++c) {
    const glm::dvec3 col = qRel.rotate({c == 0, c == 1, c == 2});
    for (int r = 0; r < 3; ++r) Rt.at<double>(r, c) = col[r];
  }
  cv::Mat dR = R * Rt.t(), rvec;
  cv::Rodrigues(dR, rvec);
  const double rotErr = cv::norm(rvec) * 180.0 / kPi;
  const double truthAngle = 2.0 * std::acos(std::min(1.0, std::abs(qRel.w))) * 180.0 / kPi;
  const glm::dvec3 te(t.at<double>(0), t.at<double>(1), t.at<double>(2));
  const double tAngle = std::acos(std::clamp(glm::dot(glm::normalize(te), glm::normalize(tRel)), -1.0, 1.0)) * 180.0 / kPi;
  EXPECT_GT(truthAngle, 20.0);
  EXPECT_LT(rotErr, 1.0) << "rotation error (deg), truth " << truthAngle << "°";
  EXPECT_LT(tAngle, 2.0) << "translation direction error (deg)";
  RecordProperty("rotation_error_deg", fmt::format("{:.4f}", rotErr));
  RecordProperty("translation_angle_deg", fmt::format("{:.4f}", tAngle));
  std::printf("essential matrix (SIFT): %zu matches, %d inliers, rotation error %.4f deg (of %.3f), translation direction error %.4f deg\n",
              pa.size(), good, rotErr, truthAngle, tAngle);
}

TEST(Sequence, FlowOfASidestepIsFTimesTheStepOverTheDepth) {
  // A camera stepping 1 mm to the right per frame in front of a plane 1 m away: every point
  // moves by −fx·ΔX/Z = −5000·0.001/1 = −5 px, with a global shutter and with a rolling one (each
  // row is seen one frame period later in the next frame, whatever its line time); its depth stays
  // 1 m. Float32 channels: to 1e-5 px.
  const fs::path d = test::tempDir("sequence", "sidestep");
  const std::string yaml = std::string(kBench) + R"(
sensor: {enabled: false, resolution_px: [64, 48], pixel_pitch_um: 10, exposure_time_ms: 2,
         readout: {shutter: global, line_time_us: 50}}
objects: [{shape: rectangle, size_m: [1, 1], material: lamp, transform: {rotate_deg: [90, 0, 0], translate_m: [0, 1, 0]}}]
sequence: {frames: 2, fps: 10, flow_exr: true}
)";
  for (const char* shutter : {"global", "rolling"}) {
    SCOPED_TRACE(shutter);
    const fs::path out = d / shutter;
    renderTo(test::configFrom(yaml, {{"sensor.readout.shutter", shutter, ""},
                                     {"render.spp", "1", ""},
                                     {"camera.motion", "[{t_s: 0, position_m: [0, 0, 0], look_at_m: [0, 1, 0]}, "
                                                       "{t_s: 1, position_m: [0.01, 0, 0], look_at_m: [0.01, 1, 0]}]", ""}}),
             out);
    for (int k = 0; k < 2; ++k) {
      const ExrChannels f = readExr((out / fmt::format("frames/{:06d}/flow.exr", k)).string());
      for (size_t i = 0; i < f.channels.at("flow.u").size(); ++i) {
        ASSERT_EQ(f.channels.at("flow.valid")[i], 1.0f);
        ASSERT_NEAR(f.channels.at("flow.u")[i], -5.0, 1e-5) << i;
        ASSERT_NEAR(f.channels.at("flow.v")[i], 0.0, 1e-5) << i;
        ASSERT_NEAR(f.channels.at("sceneflow.Z")[i], 1.0, 1e-6) << i;
      }
    }
  }
}

TEST(Sequence, WarpingAFrameByItsFlowGivesTheNextFrame) {
  // A textured box turning and sliding before a textured wall, seen by a camera that moves and
  // turns, under a uniform sky (direct light only: a Lambertian surface's radiance depends on
  // its sky view alone). Frame 1 sampled at each pixel of frame 0 moved by frame 0's flow
  // (bilinear, cv::remap) reproduces frame 0 where the point stays visible (its depth in frame 1
  // equals sceneflow.Z within 1 %): the mean relative difference is no more than the two frames'
  // render noise predicts (from var.E), at most 1.15× it. Measured: 0.0328 against 0.0384 of
  // noise (the bilinear warp smooths frame 1's); the flow moved by 0.5 px gives 0.0442, by 1 px
  // 0.0606, and no flow 0.183.
  const fs::path d = test::tempDir("sequence", "warp");
  writeBlobTexture(d / "blobs.png", 3, 48, 768, 5.0, 20, 235);
  std::ofstream(d / "warp.yaml") << R"(
render: {spp: 64, bands: 1, max_bounces: 0}
camera:
  position_m: [0, -1, 0.4]
  look_at_m: [0, 0, 0.3]
  focal_length_mm: 8
  motion:
    - {t_s: 0, position_m: [-0.02, -1.0, 0.4], look_at_m: [0.0, 0, 0.3]}
    - {t_s: 1, position_m: [0.03, -0.98, 0.41], look_at_m: [0.01, 0, 0.3]}
sensor: {enabled: false, resolution_px: [320, 240], pixel_pitch_um: 10, exposure_time_ms: 1}
materials: {tex: {type: lambert, albedo: {image: {file: blobs.png, encoding: linear}}}}
objects:
  - {shape: rectangle, size_m: [3, 2], material: tex, transform: {rotate_deg: [90, 0, 0], translate_m: [0, 1.5, 0.3]}}
  - shape: box
    size_m: [0.25, 0.25, 0.25]
    material: tex
    motion:
      - {t_s: 0, translate_m: [-0.05, 0.2, 0.3], rotate_deg: [0, 0, 10]}
      - {t_s: 1, translate_m: [0.05, 0.15, 0.32], rotate_deg: [10, 0, 25]}
lights: [{type: environment, radiance_W_per_sr_m2: 1, sampling: uniform}]
sequence: {frame_times_s: [0, 0.1], motion_blur: false, flow_exr: true}
)";
  renderTo(loadConfigFile((d / "warp.yaml").string(), {}), d / "out");
  auto channel = [&](const fs::path& p, const char* name) {
    const ExrChannels c = readExr(p.string());
    return cv::Mat(c.height, c.width, CV_32F, const_cast<float*>(c.channels.at(name).data())).clone();
  };
  // Radiance up to a constant: the pinhole's cos⁴θ taken out of the irradiance.
  auto radiance = [&](const fs::path& p) {
    cv::Mat e = channel(p, "Y");
    for (int j = 0; j < e.rows; ++j)
      for (int i = 0; i < e.cols; ++i) {
        const double r2 = (std::pow(i - 159.5, 2) + std::pow(j - 119.5, 2)) / (800.0 * 800.0), c2 = 1.0 / (1.0 + r2);
        e.at<float>(j, i) = static_cast<float>(e.at<float>(j, i) / (c2 * c2));
      }
    return e;
  };
  const cv::Mat L0 = radiance(d / "out/frames/000000/irradiance.exr"), L1 = radiance(d / "out/frames/000001/irradiance.exr");
  const cv::Mat z1 = channel(d / "out/frames/000001/irradiance.exr", "depth.Z");
  const fs::path flow = d / "out/frames/000000/flow.exr";
  const cv::Mat fu = channel(flow, "flow.u"), fv = channel(flow, "flow.v"), valid = channel(flow, "flow.valid"),
                zNext = channel(flow, "sceneflow.Z");
  cv::Mat mapX(L0.size(), CV_32F), mapY(L0.size(), CV_32F), zeroX(L0.size(), CV_32F), zeroY(L0.size(), CV_32F);
  double maxFlow = 0.0;
  for (int j = 0; j < L0.rows; ++j)
    for (int i = 0; i < L0.cols; ++i) {
      mapX.at<float>(j, i) = i + fu.at<float>(j, i);
      mapY.at<float>(j, i) = j + fv.at<float>(j, i);
      zeroX.at<float>(j, i) = static_cast<float>(i);
      zeroY.at<float>(j, i) = static_cast<float>(j);
      maxFlow = std::max<double>(maxFlow, std::hypot(fu.at<float>(j, i), fv.at<float>(j, i)));
    }
  cv::Mat warped, unwarped, zWarped;
  cv::remap(L1, warped, mapX, mapY, cv::INTER_LINEAR, cv::BORDER_CONSTANT, -1);
  cv::remap(L1, unwarped, zeroX, zeroY, cv::INTER_LINEAR, cv::BORDER_CONSTANT, -1);
  cv::remap(z1, zWarped, mapX, mapY, cv::INTER_NEAREST, cv::BORDER_CONSTANT, -1);
  // The render noise's share: E|X − Y| = √(2/π)·√(σ₀² + σ₁²) for two independent estimates, σ²
  // from var.E (the variance of each pixel's mean total irradiance; Y/E converts it to Y).
  const cv::Mat var0 = channel(d / "out/frames/000000/irradiance.exr", "var.E"), var1 = channel(d / "out/frames/000001/irradiance.exr", "var.E");
  const cv::Mat E0 = channel(d / "out/frames/000000/irradiance.exr", "E.b00");
  double err = 0, base = 0, sum = 0, noise = 0;
  size_t n = 0;
  for (int j = 1; j + 1 < L0.rows; ++j)
    for (int i = 1; i + 1 < L0.cols; ++i) {
      if (valid.at<float>(j, i) != 1.0f || warped.at<float>(j, i) < 0) continue;
      if (std::abs(zWarped.at<float>(j, i) / zNext.at<float>(j, i) - 1.0f) > 0.01f) continue;  // occluded in frame 1
      err += std::abs(warped.at<float>(j, i) - L0.at<float>(j, i));
      base += std::abs(unwarped.at<float>(j, i) - L0.at<float>(j, i));
      const double k = L0.at<float>(j, i) / E0.at<float>(j, i);  // Y with cos⁴ out, per W/m²
      noise += std::sqrt(2.0 / kPi) * k * std::sqrt(var0.at<float>(j, i) + var1.at<float>(j, i));
      sum += L0.at<float>(j, i);
      ++n;
    }
  ASSERT_GT(n, 0.8 * L0.total());
  const double rel = err / sum, relBase = base / sum, relNoise = noise / sum;
  std::printf("flow warp: %zu px, max flow %.2f px, mean |warped - frame 0| / mean = %.4f (render noise alone: %.4f; "
              "zero flow: %.4f)\n",
              n, maxFlow, rel, relNoise, relBase);
  EXPECT_GT(maxFlow, 5.0);
  EXPECT_LT(rel, 1.15 * relNoise);  // the residue beyond noise: bilinear resampling of the texture
  EXPECT_LT(rel, 0.2 * relBase);
}

TEST(Sequence, BadTimingAndTrajectoriesAreFileLineErrors) {
  const fs::path d = test::tempDir("sequence", "bad");
  auto run = [&](const std::string& yaml, const std::string& tum, const std::vector<std::string>& want) {
    std::ofstream(d / "s.yaml") << yaml;
    if (!tum.empty()) std::ofstream(d / "traj.txt") << tum;
    const fs::path err = d / "stderr.txt";
    const int status = std::system((std::string(CAMSIM_EXE) + " render " + (d / "s.yaml").string() + " --out " +
                                    (d / "out").string() + " >/dev/null 2>" + err.string())
                                       .c_str());
    const std::string e = test::slurp(err);
    EXPECT_EQ(WIFEXITED(status) ? WEXITSTATUS(status) : -1, 2) << e;
    for (const auto& w : want) EXPECT_NE(e.find(w), std::string::npos) << "want '" << w << "' in: " << e;
    EXPECT_FALSE(fs::exists(d / "out"));
  };
  const std::string scene = "sensor: {resolution_px: [32, 24]}\nmaterials: {m: {type: lambert}}\n";
  const std::string seq = "sequence: {frames: 2, fps: 10}\n";
  // Keyframe times out of order: the second keyframe's t_s, at its line.
  run(scene + seq + "camera:\n  motion:\n    - {t_s: 0.2, position_m: [0, -1, 0.5]}\n    - {t_s: 0.1, position_m: [0.1, -1, 0.5]}\n",
      "", {"s.yaml:7:", "camera.motion.1.t_s", "does not follow the previous keyframe's 0.2 s"});
  // TUM files: NaN, a missing column, a zero quaternion, time going back.
  const std::string tumCamera = scene + seq + "camera: {motion: {tum_file: traj.txt}}\n";
  run(tumCamera, "# t x y z qx qy qz qw\n0 0 -1 0.5 0 0 0 1\n0.1 nan -1 0.5 0 0 0 1\n",
      {"camera.motion.tum_file", "traj.txt:3: column 2 (tx): 'nan' is not finite"});
  run(tumCamera, "0 0 -1 0.5 0 0 0 1\n0.1 0 -1 0.5 0 0 0\n", {"traj.txt:2: 7 columns, expected 8", "'qw' is missing"});
  run(tumCamera, "0 0 -1 0.5 0 0 0 0\n", {"traj.txt:1: the quaternion (qx qy qz qw) has norm 0"});
  run(tumCamera, "0 0 -1 0.5 0 0 0 1\n0 0 -1 0.6 0 0 0 1\n", {"traj.txt:2: timestamp 0 does not follow 0"});
  // Motion without a sequence; frame times out of order.
  run(scene + "objects: [{shape: sphere, radius_m: 0.1, material: m, motion: [{t_s: 0}, {t_s: 1, translate_m: [1, 0, 0]}]}]\n", "",
      {"s.yaml:3:", "objects.0.motion", "motion needs a `sequence:` section"});
  run(scene + "sequence: {frame_times_s: [0, 0.1, 0.05]}\n", "", {"s.yaml:3:", "sequence.frame_times_s[2]", "frame times must increase"});
  // Exposure plus readout longer than the frame period, as a sensor driver refuses it.
  run("sensor: {resolution_px: [32, 24], exposure_time_ms: 30, readout: {shutter: rolling, line_time_us: 200}}\n"
      "sequence: {frames: 3, fps: 30}\n",
      "", {"s.yaml:2:", "sequence:", "30 ms", "24 rows × 200 µs = 4.8 ms", "33.3333 ms frame period at 30 fps"});
  // A rolling shutter without a line time.
  run("sensor: {resolution_px: [32, 24], readout: {shutter: rolling}}\n", "", {"sensor.readout", "needs a line time"});
}

TEST(Sequence, TumTrajectoriesRoundTripAndInterpolate) {
  // Slerp at constant angular speed: halfway between 0° and 90° about z is 45°; a hold keeps
  // the pose until the next keyframe; the TUM line carries the pose to 12 significant digits.
  Keyframe a, b, c;
  a.t_s = 0;
  b.t_s = 2;
  b.pose.q = Quat::fromEulerXyz_deg({0, 0, 90});
  b.pose.t = {2, 0, 0};
  b.hold = true;
  c.t_s = 3;
  c.pose.t = {5, 0, 0};
  const Trajectory tr({a, b, c});
  const Pose h = tr.at(1.0);
  EXPECT_NEAR(h.t.x, 1.0, 1e-15);
  const glm::dvec3 x = h.q.rotate({1, 0, 0});
  EXPECT_NEAR(x.x, std::cos(kPi / 4), 1e-15);
  EXPECT_NEAR(x.y, std::sin(kPi / 4), 1e-15);
  EXPECT_NEAR(tr.at(2.9).t.x, 2.0, 0.0);  // held
  EXPECT_NEAR(tr.at(3.0).t.x, 5.0, 0.0);
  EXPECT_TRUE(tr.movesDuring(2.5, 3.5));
  EXPECT_FALSE(tr.movesDuring(2.1, 2.9));
  const Trajectory back = parseTumTrajectory(tumLine(1.0, h) + "\n", "line");
  EXPECT_NEAR(back.keys()[0].pose.t.x, 1.0, 1e-12);
  EXPECT_NEAR(std::abs(back.keys()[0].pose.q.dot(h.q)), 1.0, 1e-12);
  EXPECT_THROW(Trajectory({b, a}), std::invalid_argument);
}

}  // namespace camsim
