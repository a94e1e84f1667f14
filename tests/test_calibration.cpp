// camsim as ground truth for OpenCV calibration: checkerboard views rendered through a pinhole
// with Brown–Conrady distortion (and through a Kannala–Brandt fisheye) are calibrated with
// cv::findChessboardCorners + cv::calibrateCamera (cv::fisheye::calibrate), which must recover
// the intrinsics within 0.5% and k1, k2 within 0.01.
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

// One view of the board (in the world xz plane at y = 0, facing −y), rendered to 8 bits.
cv::Mat renderView(const std::string& camera, const glm::dvec3& eye, const glm::dvec3& target) {
  const test::Built b = test::build(fmt::format(R"(
render: {{spp: 4, max_bounces: 0}}
camera: {{position_m: [{}, {}, {}], look_at_m: [{}, {}, {}], up: [0, 0, 1], {}}}
sensor: {{resolution_px: [640, 480], pixel_pitch_um: 6}}
materials: {{board: {{type: lambert, albedo: {{checker: {{a: 0.05, b: 0.9, square_size_m: {}}}}}}}}}
objects: [{{shape: rectangle, size_m: [{}, {}], material: board, transform: {{rotate_deg: [90, 0, 0]}}}}]
lights: [{{type: environment, radiance_W_per_sr_m2: 1}}]
)", eye.x, eye.y, eye.z, target.x, target.y, target.z, camera, kSquare, kSquaresX * kSquare, kSquaresY * kSquare));
  RenderStats st;
  const IrradianceImage img = test::render(b, 1, &st);
  float peak = 0.0f;
  for (float e : img.E) peak = std::max(peak, e);
  cv::Mat out(img.height, img.width, CV_8UC1);
  for (int y = 0; y < img.height; ++y)
    for (int x = 0; x < img.width; ++x)
      out.at<uint8_t>(y, x) = static_cast<uint8_t>(std::lround(255.0 * img.E[static_cast<size_t>(y) * img.width + x] / peak));
  return out;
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
    std::vector<cv::Point2f> corners;
    if (!cv::findChessboardCorners(img, pattern, corners, cv::CALIB_CB_ADAPTIVE_THRESH | cv::CALIB_CB_NORMALIZE_IMAGE))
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

// fx, fy, cx, cy within 0.5% and the first two radial coefficients within 0.01.
void expectRecovered(const cv::Mat& K, const cv::Mat& dist, double fx, double cx, double cy, double k1, double k2) {
  if (std::getenv("CAMSIM_VERBOSE"))
    std::printf("fx %.5f fy %.5f cx %.5f cy %.5f (ratios) k1 %+.4f k2 %+.4f (differences)\n", K.at<double>(0, 0) / fx,
                K.at<double>(1, 1) / fx, K.at<double>(0, 2) / cx, K.at<double>(1, 2) / cy, dist.at<double>(0) - k1,
                dist.at<double>(1) - k2);
  EXPECT_NEAR(K.at<double>(0, 0) / fx, 1.0, 0.005);
  EXPECT_NEAR(K.at<double>(1, 1) / fx, 1.0, 0.005);
  EXPECT_NEAR(K.at<double>(0, 2) / cx, 1.0, 0.005);
  EXPECT_NEAR(K.at<double>(1, 2) / cy, 1.0, 0.005);
  EXPECT_NEAR(dist.at<double>(0), k1, 0.01);
  EXPECT_NEAR(dist.at<double>(1), k2, 0.01);
}

}  // namespace

TEST(Calibration, CalibrateCameraRecoversIntrinsicsAndBrownConradyDistortion) {
  const double k1 = -0.2, k2 = 0.05;
  const std::string camera = fmt::format(
      "focal_length_mm: 4, principal_point_px: [325.5, 236.0], distortion: {{model: brown_conrady, k1: {}, k2: {}}}", k1, k2);
  const Views v = detect(camera, poses(0.9));
  std::printf("views %zu\n", v.image.size());
  ASSERT_GE(v.image.size(), 10u) << "the checkerboard must be found in at least 10 of 12 views";
  cv::Mat K, dist;
  std::vector<cv::Mat> rv, tv;
  // The model the views were rendered with: radial k1, k2 (no tangential terms, no k3).
  const double rms = cv::calibrateCamera(v.object, v.image, cv::Size(640, 480), K, dist, rv, tv,
                                         cv::CALIB_FIX_K3 | cv::CALIB_ZERO_TANGENT_DIST);
  std::printf("rms %.4f fx %.3f fy %.3f cx %.3f cy %.3f k1 %.4f k2 %.4f\n", rms, K.at<double>(0, 0), K.at<double>(1, 1),
              K.at<double>(0, 2), K.at<double>(1, 2), dist.at<double>(0), dist.at<double>(1));
  EXPECT_LT(rms, 0.3) << "px";
  expectRecovered(K, dist, 4e-3 / 6e-6, 325.5, 236.0, k1, k2);
}

TEST(Calibration, FisheyeCalibrateRecoversIntrinsicsAndKannalaBrandtDistortion) {
  const double k1 = 0.05, k2 = -0.01;
  const std::string camera = fmt::format(
      "focal_length_mm: 1.8, distortion: {{model: kannala_brandt, k1: {}, k2: {}, k3: 0, k4: 0}}", k1, k2);
  const Views v = detect(camera, poses(0.45));
  std::printf("fisheye views %zu\n", v.image.size());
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
  EXPECT_LT(rms, 0.3) << "px";
  expectRecovered(K, D, 1.8e-3 / 6e-6, 319.5, 239.5, k1, k2);
}

}  // namespace camsim
