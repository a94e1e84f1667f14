// Multi-camera rigs: cameras placed in one rig frame render one scene in one run, each into its
// own folder, with the extrinsics between them in metadata. Against closed forms: a point's
// stereo disparity f·B/Z, and cv::stereoCalibrate on rendered checkerboard views recovering the
// baseline and the relative rotation.
#include <gtest/gtest.h>
#include <fmt/format.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <opencv2/calib3d.hpp>
#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "sim/cam/camera.h"
#include "sim/exr_io.h"
#include "sim/pipeline.h"
#include "test_util.h"

namespace camsim {
namespace {

namespace fs = std::filesystem;
constexpr double kPi = 3.14159265358979323846;

// The irradiance-weighted centroid of a channel of an EXR, px (OpenCV's convention: pixel
// centres at integer coordinates).
cv::Point2d centroid(const fs::path& exr) {
  const ExrChannels c = readExr(exr.string());
  const std::vector<float>& y = c.channels.at("Y");
  double sx = 0, sy = 0, s = 0;
  for (int j = 0; j < c.height; ++j)
    for (int i = 0; i < c.width; ++i) {
      const double v = y[static_cast<size_t>(j) * c.width + i];
      sx += v * i, sy += v * j, s += v;
    }
  return {sx / s, sy / s};
}

nlohmann::json metadataOf(const fs::path& p) { return nlohmann::json::parse(test::slurp(p)); }

}  // namespace

TEST(Rig, AStereoPairSeesAPointAtTheDisparityFBOverZ) {
  // Two cameras 0.12 m apart on the rig's x axis, 6 mm lenses on 3.45 µm pixels (fx = 1739.13
  // px), a small lamp 2 m ahead: its images lie fx·B/Z = 104.348 px apart along x, at one row.
  // The lamp's image is 8.7 px across; its centroid sits off its centre's projection by
  // f·tanθ·(r/d)² < 1e-4 px, and 64 spp leave ~0.005 px of rim noise.
  const fs::path d = test::tempDir("rig", "disparity");
  const Config cfg = test::configFrom(R"(
render: {spp: 64}
camera: {model: pinhole, position_m: [0, 0, 0], look_at_m: [0, 1, 0], up: [0, 0, 1], focal_length_mm: 6, f_number: 2.8}
sensor: {resolution_px: [320, 240], pixel_pitch_um: 3.45, cfa: mono}
materials: {lamp: {type: emissive, radiance_W_per_sr_m2: 10}}
objects: [{shape: sphere, radius_m: 0.01, material: lamp, transform: {translate_m: [0.03, 2, 0.01]}}]
rig:
  - {name: left, offset_m: [-0.06, 0, 0]}
  - {name: right, offset_m: [0.06, 0, 0], sensor: {cfa: RGGB}}
)");
  RunOptions opts;
  opts.outDir = (d / "out").string();
  opts.threads = 2;
  runRender(cfg, opts);
  const cv::Point2d l = centroid(d / "out" / "left" / "irradiance.exr"), r = centroid(d / "out" / "right" / "irradiance.exr");
  const nlohmann::json meta = metadataOf(d / "out" / "metadata.json");
  const double fx = meta["rig"]["cameras"][0]["intrinsics"]["fx"].get<double>();
  EXPECT_NEAR(fx, 6.0 / 3.45e-3, 1e-9);
  EXPECT_NEAR(l.x - r.x, fx * 0.12 / 2.0, 0.05) << "left " << l << " right " << r;
  EXPECT_NEAR(l.y, r.y, 0.05);
  // Where each image should be: cx + fx·X/Z with X the lamp's offset from that camera.
  const double cx = meta["rig"]["cameras"][0]["intrinsics"]["cx"].get<double>();
  EXPECT_NEAR(l.x, cx + fx * 0.09 / 2.0, 0.05);
  EXPECT_NEAR(r.x, cx - fx * 0.03 / 2.0, 0.05);
  std::printf("[ stereo  ] disparity %.4f px (f·B/Z = %.4f)\n", l.x - r.x, fx * 0.06);
  // The rig's metadata: the extrinsics from left to right, and each camera's own folder.
  const auto& e = meta["rig"]["extrinsics"][1];
  EXPECT_EQ(e["from"], "left");
  EXPECT_EQ(e["to"], "right");
  EXPECT_NEAR(e["baseline_m"].get<double>(), 0.12, 1e-12);
  EXPECT_NEAR(e["t_m"][0].get<double>(), -0.12, 1e-12);  // X_right = X_left − (B, 0, 0)
  EXPECT_NEAR(e["rotation_deg"].get<double>(), 0.0, 1e-9);
  for (const char* cam : {"left", "right"}) {
    EXPECT_TRUE(fs::exists(d / "out" / cam / "raw.png")) << cam;
    EXPECT_EQ(metadataOf(d / "out" / cam / "metadata.json")["rig_camera"]["name"], cam);
  }
  EXPECT_EQ(metadataOf(d / "out" / "right" / "metadata.json")["sensor"]["cfa"], "RGGB");  // its own sensor
  EXPECT_EQ(metadataOf(d / "out" / "left" / "metadata.json")["sensor"]["cfa"], "mono");
}

TEST(Rig, StereoCalibrateOnRenderedBoardsRecoversTheBaselineAndTheRotation) {
  // A rig of two cameras 0.12 m apart, the right one turned 1.5° about the rig's vertical (y)
  // axis, sees a 9×7 board of 40 mm squares (on a white mount, lit by a directional light)
  // from ten poses. cv::stereoCalibrate with the rendered intrinsics fixed must recover
  // |T| = 0.12 m within 0.5 % and the 1.5° rotation within 0.05° (the issue's bounds).
  const fs::path d = test::tempDir("rig", "stereo");
  const cv::Size pattern(8, 6);
  std::vector<cv::Point3f> board;
  for (int j = 0; j < pattern.height; ++j)
    for (int i = 0; i < pattern.width; ++i) board.emplace_back(0.04f * i, 0.04f * j, 0.0f);
  std::vector<std::vector<cv::Point3f>> obj;
  std::vector<std::vector<cv::Point2f>> left, right;
  cv::Mat K;
  for (int k = 0; k < 10; ++k) {
    // Around the board from 30° left to 30° right, at 1.2 to 1.8 m, above and below its centre.
    const double a = (-30.0 + 60.0 * k / 9.0) * kPi / 180.0, h = 0.15 + 0.25 * std::sin(2.0 * k), r = 1.2 + 0.2 * (k % 4);
    const Config cfg = test::configFrom(fmt::format(R"(
render: {{spp: 4, seed: {}}}
camera: {{model: pinhole, position_m: [{}, {}, {}], look_at_m: [0, 0.4, 0.15], up: [0, 0, 1], focal_length_mm: 6, f_number: 2.8}}
sensor: {{resolution_px: [640, 480], pixel_pitch_um: 3.45, cfa: mono, exposure_time_ms: 8, full_well_e: 10500,
          system_gain_DN_per_e: 0.39, black_level_DN: 64, read_noise_e: 2.3}}
materials: {{board: {{type: lambert, albedo: {{checker: {{a: 0.85, b: 0.04, square_size_m: 0.04}}}}}},
             mount: {{type: lambert, albedo: 0.85}}}}
objects:
  - {{shape: rectangle, size_m: [0.36, 0.28], material: board, transform: {{rotate_deg: [90, 0, 0], translate_m: [0, 0.4, 0.15]}}}}
  - {{shape: rectangle, size_m: [0.48, 0.40], material: mount, transform: {{rotate_deg: [90, 0, 0], translate_m: [0, 0.41, 0.15]}}}}
lights: [{{type: directional, direction: [0, 1, 0], irradiance_W_per_m2: 1.5}}, {{type: environment, radiance_W_per_sr_m2: 0.02}}]
output: {{irradiance_exr: false, preview_png: false}}
rig:
  - {{name: left, offset_m: [-0.06, 0, 0]}}
  - {{name: right, offset_m: [0.06, 0, 0], rotate_deg: [0, 1.5, 0]}}
)", k + 1, r * std::sin(a), 0.4 - r * std::cos(a), h));
    RunOptions opts;
    opts.outDir = (d / fmt::format("view{}", k)).string();
    opts.threads = 2;
    runRender(cfg, opts);
    std::vector<cv::Point2f> c[2];
    bool found = true;
    for (int s = 0; s < 2; ++s) {
      const cv::Mat raw = cv::imread((d / fmt::format("view{}", k) / (s ? "right" : "left") / "raw.png").string(), cv::IMREAD_UNCHANGED);
      cv::Mat grey;
      raw.convertTo(grey, CV_8U, 255.0 / 4031.0, -64.0 * 255.0 / 4031.0);
      found = found && cv::findChessboardCorners(grey, pattern, c[s]);
      if (found) cv::cornerSubPix(grey, c[s], {5, 5}, {-1, -1}, {cv::TermCriteria::EPS + cv::TermCriteria::COUNT, 50, 1e-3});
    }
    if (!found) continue;
    obj.push_back(board);
    left.push_back(c[0]);
    right.push_back(c[1]);
    if (K.empty()) {
      const auto m = metadataOf(d / fmt::format("view{}", k) / "left" / "metadata.json")["intrinsics"]["camera_matrix"];
      K = (cv::Mat_<double>(3, 3) << m[0][0], m[0][1], m[0][2], m[1][0], m[1][1], m[1][2], m[2][0], m[2][1], m[2][2]);
    }
  }
  ASSERT_GE(obj.size(), 5u) << "the board must be found in both views of most poses";
  cv::Mat D = cv::Mat::zeros(1, 5, CV_64F), K2 = K.clone(), D2 = D.clone(), R, T, E, F;
  const double rms = cv::stereoCalibrate(obj, left, right, K, D, K2, D2, {640, 480}, R, T, E, F, cv::CALIB_FIX_INTRINSIC);
  const double baseline = cv::norm(T);
  cv::Mat rv;
  cv::Rodrigues(R, rv);
  const double angle = cv::norm(rv) * 180.0 / kPi;
  std::printf("[ stereo  ] %zu views, RMS %.3f px: baseline %.5f m (0.12), rotation %.4f deg (1.5)\n", obj.size(), rms,
              baseline, angle);
  EXPECT_NEAR(baseline / 0.12, 1.0, 0.005);
  EXPECT_NEAR(angle, 1.5, 0.05);
  // The rotation is about the cameras' vertical axis, as configured.
  EXPECT_GT(std::abs(rv.at<double>(1)), 0.99 * cv::norm(rv));
  // And metadata's extrinsics say the same.
  const auto e = metadataOf(d / "view0" / "metadata.json")["rig"]["extrinsics"][1];
  EXPECT_NEAR(e["rotation_deg"].get<double>(), 1.5, 1e-9);
  EXPECT_NEAR(e["baseline_m"].get<double>(), 0.12, 1e-12);
}

TEST(Rig, ARigCameraTakesItsOwnOpticsAndTheOverridesOfItsPath) {
  const char* yaml = R"(
render: {spp: 1}
camera: {position_m: [0, 0, 0], look_at_m: [0, 1, 0], up: [0, 0, 1], focal_length_mm: 4}
sensor: {resolution_px: [32, 24], pixel_pitch_um: 3.45, cfa: mono}
lights: [{type: environment, radiance_W_per_sr_m2: 1}]
rig:
  - {name: wide}
  - {name: tele, offset_m: [0.1, 0, 0], camera: {focal_length_mm: 12}, sensor: {resolution_px: [64, 48]}}
)";
  const Config c = test::configFrom(yaml, {parseOverride("rig.1.camera.focal_length_mm=16"), parseOverride("camera.f_number=4")});
  ASSERT_EQ(c.rig.size(), 2u);
  EXPECT_NEAR(c.rig[0].config->camera.focalLength_m, 4e-3, 1e-15);
  EXPECT_NEAR(c.rig[1].config->camera.focalLength_m, 16e-3, 1e-15);  // --set of its path beats its key
  EXPECT_EQ(c.rig[1].config->pixels.width, 64);
  EXPECT_NEAR(c.rig[1].config->camera.fNumber, 4.0, 1e-12);  // a top-level --set reaches every camera
  EXPECT_NEAR(c.rig[0].config->camera.fNumber, 4.0, 1e-12);
  EXPECT_NEAR(c.rig[1].config->camera.position_m.x, 0.1, 1e-12);  // x right of a camera looking along +y
  const std::string err = test::configError(yaml, {parseOverride("rig.1.camera.f_number=-1")});
  EXPECT_NE(err.find("rig.1.camera.f_number"), std::string::npos) << err;
}

}  // namespace camsim

namespace camsim {

TEST(Rig, TheFrameInterfaceListsEachRigCameraAsACameraOfItsOwn) {
  const fs::path d = test::tempDir("rig", "cameras");
  {
    std::ofstream(d / "rig.yaml") << R"(
render: {spp: 1}
camera: {position_m: [0, 0, 0], look_at_m: [0, 1, 0], up: [0, 0, 1], focal_length_mm: 4}
sensor: {resolution_px: [32, 24], pixel_pitch_um: 3.45, cfa: mono}
lights: [{type: environment, radiance_W_per_sr_m2: 1}]
rig:
  - {name: mono}
  - {name: colour, offset_m: [0.05, 0, 0], sensor: {cfa: RGGB, resolution_px: [64, 48]}}
)";
  }
  cam::CameraManager cm({{"camsim:rig", (d / "rig.yaml").string()}});
  ASSERT_EQ(cm.start(), 0) << cm.lastError();
  ASSERT_EQ(cm.cameras().size(), 2u);
  EXPECT_EQ(cm.cameras()[0]->id(), "camsim:rig:mono");
  EXPECT_EQ(cm.cameras()[1]->id(), "camsim:rig:colour");
  auto cfg = cm.get("camsim:rig:colour")->generateConfiguration({cam::StreamRole::Raw});
  ASSERT_TRUE(cfg);
  EXPECT_EQ(cfg->at(0).pixelFormat, cam::formats::SRGGB12);
  EXPECT_EQ(cfg->at(0).size, (cam::Size{64, 48}));
  cm.stop();
}

}  // namespace camsim
