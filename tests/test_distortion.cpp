// Lens distortion in OpenCV's own models: the ray camsim traces through a pixel is the one whose
// world point cv::projectPoints (Brown–Conrady) or cv::fisheye::projectPoints (Kannala–Brandt)
// maps back to that pixel; rendered geometry lands where OpenCV predicts; a folding mapping is
// refused.
#include <gtest/gtest.h>
#include <fmt/format.h>

#include <cmath>
#include <opencv2/calib3d.hpp>
#include <opencv2/core.hpp>

#include "scene/geometry.h"
#include "test_util.h"

namespace camsim {
namespace {

struct CvPose {
  cv::Mat rvec, tvec, K;
};

CvPose poseOf(const Camera& cam) {
  // Camera-from-world rotation: rows are the camera's x (right), y (down), z (axis) in world.
  cv::Mat R = (cv::Mat_<double>(3, 3) << cam.right().x, cam.right().y, cam.right().z, cam.down().x, cam.down().y,
               cam.down().z, cam.axis().x, cam.axis().y, cam.axis().z);
  CvPose p;
  cv::Rodrigues(R, p.rvec);
  const cv::Mat C = (cv::Mat_<double>(3, 1) << cam.position().x, cam.position().y, cam.position().z);
  p.tvec = -R * C;
  const Intrinsics& K = cam.intrinsics();
  p.K = (cv::Mat_<double>(3, 3) << K.fx, 0, K.cx, 0, K.fy, K.cy, 0, 0, 1);
  return p;
}

std::vector<cv::Point2d> pixelGrid(const Intrinsics& K) {
  std::vector<cv::Point2d> px;
  for (double v = -0.5; v <= K.height - 0.5; v += (K.height) / 8.0)
    for (double u = -0.5; u <= K.width - 0.5; u += (K.width) / 8.0) px.emplace_back(u, v);
  return px;
}

}  // namespace

TEST(Distortion, BrownConradyRaysReprojectThroughCvProjectPoints) {
  const test::Built b = test::build(R"(
camera: {position_m: [0.3, -2, 0.7], look_at_m: [0, 0, 0.2], focal_length_mm: 4,
         distortion: {model: brown_conrady, k1: -0.28, k2: 0.09, p1: 0.0012, p2: -0.0007, k3: -0.012}}
sensor: {resolution_px: [640, 480], pixel_pitch_um: 6}
)");
  const CvPose p = poseOf(*b.camera);
  const cv::Mat dist = (cv::Mat_<double>(1, 5) << -0.28, 0.09, 0.0012, -0.0007, -0.012);
  std::vector<cv::Point3d> world;
  const std::vector<cv::Point2d> px = pixelGrid(b.camera->intrinsics());
  for (const auto& q : px) {
    const glm::dvec3 d = b.camera->direction(q.x, q.y);
    const glm::dvec3 X = b.camera->position() + d * 3.0;
    world.emplace_back(X.x, X.y, X.z);
  }
  std::vector<cv::Point2d> back;
  cv::projectPoints(world, p.rvec, p.tvec, p.K, dist, back);
  double worst = 0;
  for (size_t i = 0; i < px.size(); ++i) worst = std::max(worst, cv::norm(back[i] - px[i]));
  EXPECT_LT(worst, 1e-6) << "px";
  // The field really is distorted: the corner ray differs from the undistorted pinhole's.
  const Intrinsics& K = b.camera->intrinsics();
  const glm::dvec3 corner = b.camera->direction(-0.5, -0.5);
  const glm::dvec3 ideal = glm::normalize(b.camera->right() * ((-0.5 - K.cx) / K.fx) +
                                          b.camera->down() * ((-0.5 - K.cy) / K.fy) + b.camera->axis());
  EXPECT_GT(std::acos(std::min(1.0, glm::dot(corner, ideal))), 0.02);
}

TEST(Distortion, FisheyeRaysReprojectThroughCvFisheyeProjectPointsOver170Degrees) {
  // Corners at θ ≈ 85°: a 170° field.
  const test::Built b = test::build(R"(
camera: {position_m: [0, 0, 0], look_at_m: [0, 1, 0], focal_length_mm: 1.56,
         distortion: {model: kannala_brandt, k1: 0.02, k2: -0.004, k3: 0.0006, k4: -0.00005}}
sensor: {resolution_px: [640, 480], pixel_pitch_um: 6}
)");
  const CvPose p = poseOf(*b.camera);
  const cv::Mat D = (cv::Mat_<double>(1, 4) << 0.02, -0.004, 0.0006, -0.00005);
  std::vector<cv::Point3d> world;
  const std::vector<cv::Point2d> px = pixelGrid(b.camera->intrinsics());
  double widest = 0;
  for (const auto& q : px) {
    const glm::dvec3 d = b.camera->direction(q.x, q.y);
    widest = std::max(widest, std::acos(glm::dot(d, b.camera->axis())));
    const glm::dvec3 X = b.camera->position() + d * 2.0;
    world.emplace_back(X.x, X.y, X.z);
  }
  EXPECT_GT(widest * 180 / kPi, 84.0) << "the corners reach the edge of a 170° field";
  std::vector<cv::Point2d> back;
  cv::fisheye::projectPoints(world, back, p.rvec, p.tvec, p.K, D);
  double worst = 0;
  for (size_t i = 0; i < px.size(); ++i) worst = std::max(worst, cv::norm(back[i] - px[i]));
  EXPECT_LT(worst, 1e-6) << "px";
  // And the fisheye frame renders finite everywhere.
  test::Built r = test::build(R"(
render: {spp: 2}
camera: {position_m: [0, 0, 0.5], look_at_m: [0, 1, 0.5], focal_length_mm: 1.62,
         distortion: {model: kannala_brandt, k1: 0.02, k2: -0.004, k3: 0.0006, k4: -0.00005}}
sensor: {resolution_px: [64, 48], pixel_pitch_um: 60}
materials: {m: {type: lambert, albedo: 0.5}}
objects: [{shape: rectangle, size_m: [20, 20], material: m}]
lights: [{type: environment, radiance_W_per_sr_m2: 1}]
)");
  RenderStats st;
  const IrradianceImage img = test::render(r, 1, &st);
  for (float e : img.E) ASSERT_TRUE(std::isfinite(e) && e >= 0.0f);
}

TEST(Distortion, RenderedGeometryLandsWhereOpenCvProjectsIt) {
  // Small spheres near the corners of a strongly distorted view: the object-id AOV at the
  // pixel cv::projectPoints predicts is the sphere.
  const std::string cam = R"(
camera: {position_m: [0, -3, 0], look_at_m: [0, 0, 0], up: [0, 0, 1], focal_length_mm: 3,
         distortion: {model: brown_conrady, k1: -0.3, k2: 0.1, p1: 0.0, p2: 0.0, k3: 0.0}}
sensor: {resolution_px: [320, 240], pixel_pitch_um: 10}
render: {spp: 1}
lights: [{type: environment, radiance_W_per_sr_m2: 1}]
materials: {m: {type: lambert, albedo: 0.5}}
)";
  const std::vector<cv::Point3d> centres = {{-1.5, 0, 1.0}, {1.4, 0.5, -1.0}, {0.4, 0, 0.3}};
  std::string objects = "objects:\n";
  for (const auto& c : centres)
    objects += fmt::format("  - {{shape: sphere, radius_m: 0.05, material: m, transform: {{translate_m: [{}, {}, {}]}}}}\n", c.x, c.y, c.z);
  const test::Built b = test::build(cam + objects);
  RenderStats st;
  const IrradianceImage img = test::render(b, 1, &st);
  const CvPose p = poseOf(*b.camera);
  const cv::Mat dist = (cv::Mat_<double>(1, 5) << -0.3, 0.1, 0.0, 0.0, 0.0);
  std::vector<cv::Point2d> uv;
  cv::projectPoints(centres, p.rvec, p.tvec, p.K, dist, uv);
  for (size_t i = 0; i < centres.size(); ++i) {
    const int x = static_cast<int>(std::lround(uv[i].x)), y = static_cast<int>(std::lround(uv[i].y));
    ASSERT_TRUE(x >= 0 && x < img.width && y >= 0 && y < img.height) << uv[i];
    EXPECT_EQ(img.objectId[static_cast<size_t>(y) * img.width + x], i + 1) << "sphere " << i << " at " << uv[i];
  }
}

TEST(Distortion, AFoldingMappingIsRefused) {
  try {
    test::configFrom(R"(
camera: {focal_length_mm: 2, distortion: {model: brown_conrady, k1: -1.5}}
sensor: {resolution_px: [640, 480], pixel_pitch_um: 6}
)");
    ADD_FAILURE() << "no error";
  } catch (const ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find("camera.distortion: the distortion is not invertible at pixel"), std::string::npos)
        << e.what();
  }
  EXPECT_THROW(test::configFrom("camera: {model: thin_lens, distortion: {model: kannala_brandt, k1: 0.1}}"), ConfigError);
}

}  // namespace camsim
