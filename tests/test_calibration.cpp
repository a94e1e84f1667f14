// camsim as ground truth for OpenCV calibration: checkerboard views rendered through a thin lens
// with Brown–Conrady distortion and through a Kannala–Brandt fisheye are calibrated with
// cv::findChessboardCorners + cv::calibrateCamera (cv::fisheye::calibrate), which must recover
// what they were rendered with (the bounds are in each test).
#include <gtest/gtest.h>
#include <fmt/format.h>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <opencv2/calib3d.hpp>
#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>

#include "scene/geometry.h"
#include "test_util.h"

namespace camsim {
namespace {

constexpr int kSquaresX = 9, kSquaresY = 7;
constexpr double kSquare = 0.04;

// 16 samples a pixel: the board is lit by a directional light (no sampling noise in its shading)
// in front of an emissive backdrop, so what noise remains is the pixels' estimate of where the
// squares' edges cross them.
int spp() { return std::getenv("CAMSIM_CAL_SPP") ? std::atoi(std::getenv("CAMSIM_CAL_SPP")) : 16; }

// One view of the board (in the world xz plane at y = 0, facing −y), rendered to 8 bits.
cv::Mat renderView(const std::string& camera, const glm::dvec3& eye, const glm::dvec3& target) {
  const test::Built b = test::build(fmt::format(R"(
render: {{spp: {}, max_bounces: 0}}
camera: {{position_m: [{}, {}, {}], look_at_m: [{}, {}, {}], up: [0, 0, 1], {}}}
sensor: {{resolution_px: [640, 480], pixel_pitch_um: 6}}
materials: {{board: {{type: lambert, albedo: {{checker: {{a: 0.05, b: 0.9, square_size_m: {}}}}}}},
             backdrop: {{type: emissive, radiance_W_per_sr_m2: 3}}}}
objects: [{{shape: rectangle, size_m: [{}, {}], material: board, transform: {{rotate_deg: [90, 0, 0]}}}},
          {{shape: rectangle, size_m: [8, 8], material: backdrop, transform: {{rotate_deg: [90, 0, 0], translate_m: [0, 0.5, 0]}}}}]
lights: [{{type: directional, direction: [0, 1, 0], irradiance_W_per_m2: 10}}]
)", spp(), eye.x, eye.y, eye.z, target.x, target.y, target.z, camera, kSquare, kSquaresX * kSquare, kSquaresY * kSquare));
  RenderStats st;
  const IrradianceImage img = test::render(b, 1, &st);
  float peak = 0.0f;
  for (float e : img.E) peak = std::max(peak, e);
  cv::Mat out(img.height, img.width, CV_32FC1);
  for (int y = 0; y < img.height; ++y)
    for (int x = 0; x < img.width; ++x) out.at<float>(y, x) = 255.0f * img.E[static_cast<size_t>(y) * img.width + x] / peak;
  return out;  // float: the sub-pixel corner fit sees the irradiance, not its 8-bit rounding
}

struct Views {
  std::vector<std::vector<cv::Point3f>> object;
  std::vector<std::vector<cv::Point2f>> image;
};

Views detect(const std::string& camera, const std::vector<std::pair<glm::dvec3, glm::dvec3>>& poses) {
  Views v;
  const cv::Size pattern(kSquaresX - 1, kSquaresY - 1);
  std::vector<cv::Point3f> grid;
  for (int j = 0; j < pattern.height; ++j)
    for (int i = 0; i < pattern.width; ++i) grid.emplace_back(static_cast<float>(i * kSquare), static_cast<float>(j * kSquare), 0.0f);
  for (const auto& [eye, target] : poses) {
    const cv::Mat img = renderView(camera, eye, target);
    cv::Mat img8;
    img.convertTo(img8, CV_8U);
    std::vector<cv::Point2f> corners;
    if (!cv::findChessboardCorners(img8, pattern, corners, cv::CALIB_CB_ADAPTIVE_THRESH | cv::CALIB_CB_NORMALIZE_IMAGE))
      continue;
    cv::cornerSubPix(img, corners, cv::Size(5, 5), cv::Size(-1, -1),
                     cv::TermCriteria(cv::TermCriteria::EPS + cv::TermCriteria::COUNT, 100, 1e-4));
    v.object.push_back(grid);
    v.image.push_back(corners);
  }
  return v;
}

// Twelve views: the board seen from left, right, above and below, near and far, tilted.
std::vector<std::pair<glm::dvec3, glm::dvec3>> poses(double distance) {
  std::vector<std::pair<glm::dvec3, glm::dvec3>> p;
  const double az[] = {-35, -20, -8, 0, 10, 25, 38, -28, 18, 4, -12, 30};
  const double el[] = {20, -15, 30, 0, -25, 12, -8, -30, 28, 18, -20, 25};
  const double dist[] = {1.0, 0.9, 1.1, 0.85, 1.0, 0.95, 1.05, 1.1, 0.9, 0.8, 0.85, 0.9};
  const double offX[] = {0.12, -0.1, 0.05, 0.15, -0.15, 0.0, -0.05, 0.1, -0.12, 0.08, 0.14, -0.14};
  const double offZ[] = {0.08, -0.06, -0.1, 0.0, 0.1, -0.09, 0.06, 0.02, -0.05, 0.1, -0.1, 0.1};
  for (int i = 0; i < 12; ++i) {
    const double a = az[i] * kPi / 180, e = el[i] * kPi / 180, r = dist[i] * distance;
    const glm::dvec3 eye(r * std::sin(a) * std::cos(e), -r * std::cos(a) * std::cos(e), r * std::sin(e));
    p.emplace_back(eye, glm::dvec3(offX[i], 0.0, offZ[i]));  // aim off the centre: the board moves in the frame
  }
  return p;
}

}  // namespace

TEST(Calibration, CalibrateCameraRecoversAThinLensWithBrownConradyDistortion) {
  // A thin lens (f = 4 mm, f/8, focused at 0.9 m: the board is within its depth of field) with
  // radial distortion, rendered and calibrated as a pinhole-plus-distortion camera. Focused at
  // u = 0.9 m the image plane is at v = 1/(1/f − 1/u) = 4.0179 mm, so fx = fy = v/p = 669.64 px.
  const double k1 = -0.2, k2 = 0.05, f = 4e-3, u = 0.9, p = 6e-6;
  const double v = 1.0 / (1.0 / f - 1.0 / u), fx = v / p;
  const std::string camera = fmt::format(
      "model: thin_lens, focal_length_mm: 4, f_number: 8, focus_distance_m: 0.9, principal_point_px: [325.5, 236.0], "
      "distortion: {{model: brown_conrady, k1: {}, k2: {}}}", k1, k2);
  const Views views = detect(camera, poses(0.9));
  ASSERT_GE(views.image.size(), 10u) << "the checkerboard must be found in at least 10 of 12 views";
  cv::Mat K, dist;
  std::vector<cv::Mat> rv, tv;
  // The model the views were rendered with: radial k1, k2 (no tangential terms, no k3).
  const double rms = cv::calibrateCamera(views.object, views.image, cv::Size(640, 480), K, dist, rv, tv,
                                         cv::CALIB_FIX_K3 | cv::CALIB_ZERO_TANGENT_DIST);
  if (std::getenv("CAMSIM_VERBOSE"))
    std::printf("rms %.4f fx %.3f (%.3f) fy %.3f cx %.3f cy %.3f k1 %.4f k2 %.4f\n", rms, K.at<double>(0, 0), fx,
                K.at<double>(1, 1), K.at<double>(0, 2), K.at<double>(1, 2), dist.at<double>(0), dist.at<double>(1));
  EXPECT_LT(rms, 0.15) << "px";
  EXPECT_NEAR(K.at<double>(0, 0) / fx, 1.0, 0.002);
  EXPECT_NEAR(K.at<double>(1, 1) / fx, 1.0, 0.002);
  EXPECT_NEAR(K.at<double>(0, 2), 325.5, 0.5);
  EXPECT_NEAR(K.at<double>(1, 2), 236.0, 0.5);
  EXPECT_NEAR(dist.at<double>(0), k1, 0.01);
  // k2 trades off against k1 and fx (at the frame's corner k2·r⁴ moves a point by 0.13·k2·fx
  // px), so the distortion is judged by where it puts points: the recovered model's projection
  // of every direction out to the frame's corner within 0.5 px of the true one (measured 0.4).
  double worst = 0.0;
  for (double r = 0.0; r <= std::hypot(320.0, 240.0) / fx + 1e-9; r += 0.01) {
    const double truth = fx * r * (1 + k1 * r * r + k2 * r * r * r * r);
    const double a = dist.at<double>(0), b = dist.at<double>(1);
    const double got = K.at<double>(0, 0) * r * (1 + a * r * r + b * r * r * r * r);
    worst = std::max(worst, std::abs(got - truth));
  }
  EXPECT_LT(worst, 0.5) << "px";
}

TEST(Calibration, FisheyeCalibrateRecoversIntrinsicsAndKannalaBrandtDistortion) {
  const double k1 = 0.05, k2 = -0.01;
  const std::string camera = fmt::format(
      "focal_length_mm: 1.8, distortion: {{model: kannala_brandt, k1: {}, k2: {}, k3: 0, k4: 0}}", k1, k2);
  const Views v = detect(camera, poses(0.45));
  ASSERT_GE(v.image.size(), 10u) << "the checkerboard must be found in at least 10 of 12 views";
  std::vector<std::vector<cv::Point3d>> obj;
  std::vector<std::vector<cv::Point2d>> img;
  for (size_t i = 0; i < v.image.size(); ++i) {
    obj.emplace_back(v.object[i].begin(), v.object[i].end());
    img.emplace_back(v.image[i].begin(), v.image[i].end());
  }
  cv::Mat K, D;
  std::vector<cv::Mat> rv, tv;
  const int flags = cv::fisheye::CALIB_RECOMPUTE_EXTRINSIC | cv::fisheye::CALIB_FIX_SKEW | cv::fisheye::CALIB_FIX_K3 |
                    cv::fisheye::CALIB_FIX_K4;
  const double rms = cv::fisheye::calibrate(obj, img, cv::Size(640, 480), K, D, rv, tv, flags,
                                            cv::TermCriteria(cv::TermCriteria::COUNT + cv::TermCriteria::EPS, 200, 1e-12));
  if (std::getenv("CAMSIM_VERBOSE"))
    std::printf("rms %.4f fx %.3f fy %.3f cx %.3f cy %.3f k1 %.5f k2 %.5f\n", rms, K.at<double>(0, 0), K.at<double>(1, 1),
                K.at<double>(0, 2), K.at<double>(1, 2), D.at<double>(0), D.at<double>(1));
  EXPECT_LT(rms, 0.15) << "px";
  // The issue's bounds: the principal point within 0.2 px and k2 within 0.003 (measured at
  // 16 spp: 0.013 and 0.01 px, k2 0.0009 off); f within 0.1 % (measured 0.02 %), k1 within 0.003.
  const double fx = 1.8e-3 / 6e-6;
  EXPECT_NEAR(K.at<double>(0, 0) / fx, 1.0, 0.001);
  EXPECT_NEAR(K.at<double>(1, 1) / fx, 1.0, 0.001);
  EXPECT_NEAR(K.at<double>(0, 2), 319.5, 0.2);
  EXPECT_NEAR(K.at<double>(1, 2), 239.5, 0.2);
  EXPECT_NEAR(D.at<double>(0), k1, 0.003);
  EXPECT_NEAR(D.at<double>(1), k2, 0.003);
}

}  // namespace camsim
