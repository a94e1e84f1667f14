// The pinhole camera: the camera equation E = π·L·T·cos⁴θ/(4N²) per pixel, and intrinsics in
// the OpenCV convention (a world point lands on the pixel K·[R|t] predicts).
#include <gtest/gtest.h>
#include <fmt/format.h>

#include <cmath>
#include <glm/geometric.hpp>

#include "scene/geometry.h"
#include "test_util.h"

namespace camsim {

TEST(CameraEquation, UniformEmitterFillingTheViewMatchesClosedForm) {
  // A uniform environment fills the view. 64×48 px at 20 µm, 0.5 mm focal length: the corners
  // are 57.5° off axis (a 115° diagonal field), where cos⁴θ ≈ 0.083.
  const double L = 5.0, T = 0.9, N = 2.0;
  const test::Built b = test::build(fmt::format(R"(
render: {{spp: 64}}
camera: {{position_m: [0, 0, 0], look_at_m: [0, 1, 0], focal_length_mm: 0.5, f_number: {}, transmittance: {}}}
sensor: {{resolution_px: [64, 48], pixel_pitch_um: 20}}
lights: [{{type: environment, radiance_W_per_sr_m2: {}}}]
)", N, T, L));
  RenderStats stats;
  const IrradianceImage img = test::render(b, 1, &stats);
  const Intrinsics& K = b.camera->intrinsics();
  double worst = 0.0;
  for (int y = 0; y < img.height; ++y)
    for (int x = 0; x < img.width; ++x) {
      // The pixel integrates E over its area: average cos⁴θ over a fine grid of the pixel.
      double mean = 0.0;
      for (int j = 0; j < 32; ++j)
        for (int i = 0; i < 32; ++i) {
          const double a = (x - 0.5 + (i + 0.5) / 32 - K.cx) / K.fx, c = (y - 0.5 + (j + 0.5) / 32 - K.cy) / K.fy;
          mean += std::pow(1.0 / std::sqrt(1.0 + a * a + c * c), 4) / (32 * 32);
        }
      const double expected = kPi * L * T * mean / (4.0 * N * N);
      const double got = img.E[static_cast<size_t>(y) * img.width + x];
      worst = std::max(worst, std::abs(got / expected - 1.0));
    }
  // The issue's bound is 0.5%. What remains is the jitter noise of 8×8 stratified samples over a
  // pixel across which cos⁴θ changes by up to ~10%: ~0.05% typical, under 0.2% in the worst pixel.
  EXPECT_LT(worst, 0.005);
  EXPECT_LT(worst, 0.002);
  // And the falloff really is exercised.
  const double a = (0 - K.cx) / K.fx, c = (0 - K.cy) / K.fy;
  EXPECT_LT(std::pow(1.0 / std::sqrt(1.0 + a * a + c * c), 4), 0.09);
}

TEST(CameraEquation, SpectralBandsSumToTheGreyResult) {
  // The same emitter with a D65 shape over 16 bands: the band irradiances add up to the grey total.
  const std::string base = R"(
render: {spp: 4}
camera: {position_m: [0, 0, 0], look_at_m: [0, 1, 0], focal_length_mm: 4.0, f_number: 4}
sensor: {resolution_px: [16, 12], pixel_pitch_um: 20}
)";
  const test::Built grey = test::build(base + "lights: [{type: environment, radiance_W_per_sr_m2: 3}]");
  const test::Built d65 = test::build(base + "lights: [{type: environment, spectrum: {cie: D65}, radiance_W_per_sr_m2: 3}]");
  // The radiance is a total over the reference range, 380–730 nm. D65 goes on to 780 nm, where
  // the generic mono sensor still responds, so the automatic grid adds three bands of the same
  // 21.875 nm width (to 795.625 nm) that carry D65's power beyond 730 nm on top.
  ASSERT_EQ(grey.grid.bands(), 1);
  ASSERT_EQ(d65.grid.bands(), 19);
  EXPECT_DOUBLE_EQ(d65.grid.upper_nm(15), 730.0);
  EXPECT_DOUBLE_EQ(d65.grid.max_nm(), 730.0 + 3 * 21.875);
  // D65's relative power beyond 730 nm, from the CIE's 5 nm table by the trapezoid rule.
  const double kD65[] = {/* 730..780 nm, CIE 15:2004 */ 69.8856, 72.4863, 75.0870, 69.3398, 63.5927, 55.0054, 46.4182, 56.6118, 66.8054, 65.0941, 63.3828};
  double beyond = 0.0, inside = 0.0;
  for (int i = 0; i < 10; ++i) beyond += 2.5 * (kD65[i] + kD65[i + 1]);
  for (double nm = 380; nm < 730; nm += 0.25) inside += 0.125 * (cieD65(nm) + cieD65(nm + 0.25));
  RenderStats s;
  const IrradianceImage a = test::render(grey, 1, &s);
  const IrradianceImage c = test::render(d65, 1, &s);
  for (size_t p = 0; p < a.pixels(); ++p) {
    double visible = 0.0, infrared = 0.0;
    for (int b = 0; b < 16; ++b) visible += c.E[p * c.bands + b];
    for (int b = 16; b < 19; ++b) infrared += c.E[p * c.bands + b];
    EXPECT_NEAR(visible, a.E[p], 1e-5 * a.E[p]);
    EXPECT_NEAR(infrared, a.E[p] * beyond / inside, 1e-4 * a.E[p] * beyond / inside);
  }
}

TEST(Intrinsics, FollowTheOpenCvConvention) {
  // fx = f/pitch, cx = (W−1)/2; a small sphere at a known point shows up in the object-id AOV
  // at the pixel K·X_cam predicts, with depth along the optical axis = z_cam − r.
  const test::Built b = test::build(R"(
render: {spp: 1}
camera: {position_m: [0.1, -2.0, 0.3], look_at_m: [0.1, 0.0, 0.3], up: [0, 0, 1], focal_length_mm: 8}
sensor: {resolution_px: [320, 240], pixel_pitch_um: 5}
materials: {m: {type: lambert, albedo: 0.5}}
objects: [{shape: sphere, radius_m: 0.01, material: m, transform: {translate_m: [0.25, 0.0, 0.2]}}]
lights: [{type: environment, radiance_W_per_sr_m2: 1}]
)");
  const Intrinsics& K = b.camera->intrinsics();
  EXPECT_DOUBLE_EQ(K.fx, 8e-3 / 5e-6);
  EXPECT_DOUBLE_EQ(K.cx, 159.5);
  EXPECT_DOUBLE_EQ(K.cy, 119.5);
  // Camera frame: x right = world +x, y down = world −z, z forward = world +y.
  const glm::dvec3 Xc(0.25 - 0.1, -(0.2 - 0.3), 0.0 + 2.0);
  const double u = K.fx * Xc.x / Xc.z + K.cx, v = K.fy * Xc.y / Xc.z + K.cy;
  RenderStats s;
  const IrradianceImage img = test::render(b, 1, &s);
  const int px = static_cast<int>(std::lround(u)), py = static_cast<int>(std::lround(v));
  const size_t p = static_cast<size_t>(py) * img.width + px;
  EXPECT_EQ(img.objectId[p], 1u) << "sphere expected at (" << u << ", " << v << ")";
  EXPECT_NEAR(img.depth_m[p], Xc.z - 0.01, 2e-4);
  // Its neighbours a radius and a half away are background.
  const double rpx = K.fx * 0.01 / Xc.z;
  const int off = static_cast<int>(std::ceil(1.5 * rpx)) + 1;
  EXPECT_EQ(img.objectId[p + off], 0u);
  EXPECT_EQ(img.objectId[p - off], 0u);
}

}  // namespace camsim

namespace camsim {

TEST(CameraRays, TheChiefRayIsTheRenderersRayThroughTheStopCentre) {
  // One ray function serves the renderer (single precision, sampled stop) and the projection the
  // OpenCV tests check (double, the stop's centre): for the pinhole the renderer's ray through a
  // pixel point is the chief ray to float precision; for the thin lens the aperture sample at
  // the stop's centre (u = v = 1/2 on the concentric map) is. Both with distortion on.
  for (const char* model : {"pinhole", "thin_lens"}) {
    const test::Built b = test::build(fmt::format(R"(
camera: {{model: {}, position_m: [0.2, -2, 0.7], look_at_m: [0, 0, 0.2], focal_length_mm: 4,
         distortion: {{model: brown_conrady, k1: -0.2, k2: 0.05}}}}
sensor: {{resolution_px: [64, 48], pixel_pitch_um: 30}}
)", model));
    const Camera& cam = *b.camera;
    constexpr int N = 16;
    double x[N], y[N], lu[N], lv[N];
    for (int i = 0; i < N; ++i) x[i] = -0.5 + 4.2 * i, y[i] = 47.5 - 3.1 * i, lu[i] = lv[i] = 0.5;
    float ox[N], oy[N], oz[N], dx[N], dy[N], dz[N], w[N];
    cam.generate<N>(x, y, lu, lv, ox, oy, oz, dx, dy, dz, w);
    for (int i = 0; i < N; ++i) {
      const CameraRay r = cam.chiefRay(x[i], y[i]);
      EXPECT_LT(glm::length(glm::dvec3(dx[i], dy[i], dz[i]) - r.direction), 2e-7) << model << " lane " << i;
      EXPECT_LT(glm::length(glm::dvec3(ox[i], oy[i], oz[i]) - r.origin), 1e-6) << model << " lane " << i;
      EXPECT_NEAR(w[i] / r.weight, 1.0, 1e-6) << model << " lane " << i;
    }
  }
}

}  // namespace camsim
