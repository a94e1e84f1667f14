// The thin lens: irradiance integrated over the aperture agrees with the camera equation
// (working f-number, cos⁴ falloff), the pinhole is its small-aperture limit, defocus blur
// matches the circle of confusion c = A·|v_d − v_s|/v_d, and the depth-of-field limits bound it.
#include <gtest/gtest.h>
#include <fmt/format.h>

#include <cmath>
#include <cstdio>
#include <cstdlib>

#include <nlohmann/json.hpp>

#include "optics/camera_metadata.h"
#include "scene/geometry.h"
#include "test_util.h"

namespace camsim {
namespace {

// Mean irradiance over a w×h block of pixels centred on (px, py).
double blockMean(const IrradianceImage& img, int px, int py, int r = 1) {
  double s = 0.0;
  int n = 0;
  for (int y = py - r; y <= py + r; ++y)
    for (int x = px - r; x <= px + r; ++x) {
      s += img.E[static_cast<size_t>(y) * img.width + x];
      ++n;
    }
  return s / n;
}

// The exact thin-lens irradiance per unit radiance at image point (xs, ys) (m): ∫ cos⁴θ/v² dA
// over a disk of radius R, by midpoint quadrature in polar coordinates.
double exactThinLens(double xs, double ys, double v, double R) {
  const int nr = 400, nphi = 400;
  double s = 0.0;
  for (int i = 0; i < nr; ++i) {
    const double r = R * (i + 0.5) / nr;
    for (int j = 0; j < nphi; ++j) {
      const double phi = 2 * kPi * (j + 0.5) / nphi;
      const double lx = r * std::cos(phi), ly = r * std::sin(phi);
      const double d2 = (lx + xs) * (lx + xs) + (ly + ys) * (ly + ys) + v * v;
      s += v * v / (d2 * d2) * r * (R / nr) * (2 * kPi / nphi);
    }
  }
  return s;
}

}  // namespace

TEST(ThinLens, IrradianceMatchesTheCameraEquationWithWorkingFNumber) {
  // A uniform emitter (L = 2, T = 0.9) fills the view; on axis E = π·L·T/(4N²(1+m)²) within 1%.
  const double L = 2.0, T = 0.9, f = 0.01;
  for (double N : {1.4, 2.8, 16.0})
    for (double m : {0.0, 0.5}) {
      const std::string focus = m == 0.0 ? "infinity" : fmt::format("{}", f * (1 + m) / m);
      const test::Built b = test::build(fmt::format(R"(
render: {{spp: 64}}
camera: {{model: thin_lens, position_m: [0, 0, 0], look_at_m: [0, 1, 0], focal_length_mm: 10,
          f_number: {}, focus_distance_m: {}, transmittance: {}}}
sensor: {{resolution_px: [64, 48], pixel_pitch_um: 60}}
lights: [{{type: environment, radiance_W_per_sr_m2: {}}}]
)", N, focus, T, L));
      EXPECT_NEAR(b.camera->magnification(), m, 1e-12);
      RenderStats st;
      const IrradianceImage img = test::render(b, 1, &st);
      const double onAxis = kPi * L * T / (4.0 * N * N * (1 + m) * (1 + m));
      EXPECT_NEAR(blockMean(img, 32, 24) / onAxis, 1.0, 0.01) << "N " << N << " m " << m;
      // Off axis (pixel (60, 24): θ ≈ 8–11°): the exact thin-lens integral within 1%, and the
      // camera equation's cos⁴θ within 1% once the aperture is not very fast (at f/1.4 the
      // finite stop departs from cos⁴θ by more).
      const Intrinsics& K = b.camera->intrinsics();
      const double xs = (60 - K.cx) * 60e-6, v = b.camera->imageDistance_m();
      const double exact = L * T * exactThinLens(xs, 0.0, v, 0.5 * b.camera->apertureDiameter_m());
      EXPECT_NEAR(blockMean(img, 60, 24) / exact, 1.0, 0.01) << "N " << N << " m " << m;
      // And at every f-number the closed form for a point parallel to a uniform disc (the stop,
      // radius R at distance v, seen from x off axis; the configuration factor of Howell's
      // catalogue): E/(L·T) = (π/2)·[1 − (v² + x² − R²)/√((v² + x² + R²)² − 4x²R²)].
      const double R = 0.5 * b.camera->apertureDiameter_m();
      const double disc = L * T * 0.5 * kPi *
                          (1.0 - (v * v + xs * xs - R * R) / std::sqrt(std::pow(v * v + xs * xs + R * R, 2) - 4 * xs * xs * R * R));
      EXPECT_NEAR(blockMean(img, 60, 24) / disc, 1.0, 0.01) << "N " << N << " m " << m;
      EXPECT_NEAR(exact / disc, 1.0, 1e-4) << "N " << N << " m " << m;  // the quadrature agrees with it
      if (N >= 2.8) {
        const double c = v / std::sqrt(v * v + xs * xs);
        EXPECT_NEAR(blockMean(img, 60, 24) / (onAxis * std::pow(c, 4)), 1.0, 0.01) << "N " << N << " m " << m;
      }
    }
}

TEST(ThinLens, PinholeIsTheSmallApertureLimit) {
  // A checkerboard at 1 m: a thin lens at f/64 focused on it against a pinhole at the same
  // image distance and working f-number. Per pixel within Monte Carlo error.
  const std::string scene = R"(
materials: {c: {type: lambert, albedo: {checker: {a: 0.8, b: 0.1, square_size_m: 0.02}}}}
objects: [{shape: rectangle, size_m: [2, 2], material: c, transform: {rotate_deg: [90, 0, 0], translate_m: [0, 1, 0]}}]
lights: [{type: environment, radiance_W_per_sr_m2: 1}]
sensor: {resolution_px: [48, 36], pixel_pitch_um: 20}
render: {spp: 64, max_bounces: 0}
)";
  const test::Built lens = test::build(scene + R"(
camera: {model: thin_lens, position_m: [0, 0, 0], look_at_m: [0, 1, 0], focal_length_mm: 10, f_number: 64, focus_distance_m: 1}
)");
  const double v = lens.camera->imageDistance_m(), Nw = lens.camera->workingFNumber();
  const test::Built pin = test::build(scene + fmt::format(R"(
camera: {{position_m: [0, 0, 0], look_at_m: [0, 1, 0], focal_length_mm: {}, f_number: {}}}
)", v * 1e3, Nw));
  RenderStats s1, s2;
  const IrradianceImage a = test::render(lens, 1, &s1);
  const IrradianceImage b = test::render(pin, 1, &s2);
  int bad = 0;
  for (size_t p = 0; p < a.pixels(); ++p) {
    const double tol = 4.0 * std::sqrt(a.variance[p] + b.variance[p]) + 2e-3 * b.E[p];
    if (std::abs(a.E[p] - b.E[p]) > tol) ++bad;
  }
  EXPECT_LE(bad, static_cast<int>(a.pixels() / 500)) << "pixels beyond 4σ";
}

namespace {

// Blur diameter of a small emissive sphere at distance d, from the second moment of the image:
// for a uniform disk of diameter c, ⟨r²⟩ = c²/8; the sphere's own image (radius ρ) adds ρ²/2 and
// the pixel box 2·p²/12.
// `N` is camera.f_number; with stopDiameter_mm > 0, camera.aperture_diameter_mm instead.
double measuredBlur(double N, double focus, double d, double& predicted, double stopDiameter_mm = 0.0) {
  const double f = 0.02, pitch = 5e-6, radius = 0.002;
  const std::string stop = stopDiameter_mm > 0 ? fmt::format("aperture_diameter_mm: {}", stopDiameter_mm)
                                               : fmt::format("f_number: {}", N);
  const test::Built b = test::build(fmt::format(R"(
render: {{spp: 256, max_bounces: 0}}
camera: {{model: thin_lens, position_m: [0, 0, 0], look_at_m: [0, 1, 0], focal_length_mm: 20, {},
          focus_distance_m: {}}}
sensor: {{resolution_px: [160, 160], pixel_pitch_um: 5}}
materials: {{glow: {{type: emissive, radiance_W_per_sr_m2: 100}}}}
objects: [{{shape: sphere, radius_m: {}, material: glow, transform: {{translate_m: [0, {}, 0]}}}}]
)", stop, focus, radius, d));
  RenderStats st;
  const IrradianceImage img = test::render(b, 1, &st);
  double w = 0, mx = 0, my = 0;
  for (int y = 0; y < img.height; ++y)
    for (int x = 0; x < img.width; ++x) {
      const double e = img.E[static_cast<size_t>(y) * img.width + x];
      w += e;
      mx += e * x;
      my += e * y;
    }
  mx /= w;
  my /= w;
  double m2 = 0;
  for (int y = 0; y < img.height; ++y)
    for (int x = 0; x < img.width; ++x)
      m2 += img.E[static_cast<size_t>(y) * img.width + x] * ((x - mx) * (x - mx) + (y - my) * (y - my));
  m2 = m2 / w * pitch * pitch;
  const double vs = b.camera->imageDistance_m(), vd = 1.0 / (1.0 / f - 1.0 / d);
  const double A = b.camera->apertureDiameter_m();
  predicted = A * std::abs(vd - vs) / vd;
  const double rho = vs * std::tan(std::asin(radius / d));
  return std::sqrt(std::max(0.0, 8.0 * (m2 - 0.5 * rho * rho - pitch * pitch / 6.0)));
}

}  // namespace

TEST(ThinLens, DefocusBlurMatchesTheCircleOfConfusion) {
  // c = A·|v_d − v_s|/v_d with v(x) = 1/(1/f − 1/x), within 2%, for three f-numbers and foci.
  struct Case {
    double N, focus, d;
  };
  for (const Case& k : {Case{2.0, 1.0, 0.6}, Case{4.0, 0.5, 1.2}, Case{2.8, 2.0, 0.9}}) {
    double predicted = 0.0;
    const double c = measuredBlur(k.N, k.focus, k.d, predicted);
    EXPECT_GT(predicted, 10 * 5e-6) << "the blur must span many pixels to be measured";
    EXPECT_NEAR(c / predicted, 1.0, 0.02) << "N " << k.N << " focus " << k.focus << " d " << k.d;
  }
}

TEST(ThinLens, DepthOfFieldLimitsBoundTheSharpRegion) {
  // With c₀ the acceptable blur, the near and far limits solve A·|v_d − v_s|/v_d = c₀:
  // v_d = v_s·A/(A ± c₀), A the rendered stop. Inside them the measured blur stays below c₀;
  // outside it exceeds it. Both conventions: f/2 by the sine condition (A = 2v·tan α, 1.6 %
  // wider than f/N here) and a 10 mm stop given as aperture_diameter_mm.
  const double focus = 1.0, f = 0.02, c0 = 60e-6;
  for (const auto& [N, stop_mm] : {std::pair{2.0, 0.0}, std::pair{0.0, 10.0}}) {
    const Config cfg = test::configFrom(fmt::format(
        "camera: {{model: thin_lens, focal_length_mm: 20, {}, focus_distance_m: {}}}",
        stop_mm > 0 ? fmt::format("aperture_diameter_mm: {}", stop_mm) : fmt::format("f_number: {}", N), focus));
    const Camera cam(cfg.camera, cfg.pixels, WavelengthGrid());
    const double A = cam.apertureDiameter_m(), vs = cam.imageDistance_m();
    auto distance = [&](double v) { return 1.0 / (1.0 / f - 1.0 / v); };
    const double nearLimit = distance(vs * A / (A - c0)), farLimit = distance(vs * A / (A + c0));
    ASSERT_LT(nearLimit, focus);
    ASSERT_GT(farLimit, focus);
    // What metadata reports is these limits, of the rendered stop.
    EXPECT_NEAR(cam.nearLimit_m(c0) / nearLimit, 1.0, 1e-12);
    EXPECT_NEAR(cam.farLimit_m(c0) / farLimit, 1.0, 1e-12);
    EXPECT_DOUBLE_EQ(cam.entrancePupilDiameter_m(), A);
    double p;
    EXPECT_LT(measuredBlur(N, focus, nearLimit * 1.08, p, stop_mm), c0) << N << " " << stop_mm;
    EXPECT_GT(measuredBlur(N, focus, nearLimit * 0.92, p, stop_mm), c0) << N << " " << stop_mm;
    EXPECT_LT(measuredBlur(N, focus, farLimit * 0.93, p, stop_mm), c0) << N << " " << stop_mm;
    EXPECT_GT(measuredBlur(N, focus, farLimit * 1.10, p, stop_mm), c0) << N << " " << stop_mm;
    // The hyperfocal distance H = f·A/c + f; with a fixed stop, focused there, the far limit
    // is infinity (the sine condition's stop changes with the focus).
    const double H = cam.hyperfocal_m(c0);
    EXPECT_NEAR(H, f * A / c0 + f, 1e-12 * H);
    if (stop_mm > 0) {
      const Config atH = test::configFrom(fmt::format(
          "camera: {{model: thin_lens, focal_length_mm: 20, aperture_diameter_mm: {}, focus_distance_m: {:.17g}}}", stop_mm, H));
      const Camera camH(atH.camera, atH.pixels, WavelengthGrid());
      EXPECT_GT(camH.farLimit_m(c0), 1e6 * H);
      EXPECT_NEAR(camH.nearLimit_m(c0) / (0.5 * H), 1.0, 1e-9);  // exact thin lens: s_near = f(A + c)/(2c) = H/2
    }
  }
}

TEST(ThinLens, PolygonalStopHasTheCirclesArea) {
  const std::string base = R"(
render: {spp: 64}
camera: {model: thin_lens, position_m: [0, 0, 0], look_at_m: [0, 1, 0], focal_length_mm: 10, f_number: 2}
sensor: {resolution_px: [16, 12], pixel_pitch_um: 20}
lights: [{type: environment, radiance_W_per_sr_m2: 1}]
)";
  const test::Built circle = test::build(base);
  const test::Built poly = test::build(base, {{"camera.aperture_shape", "polygon", "test"},
                                             {"camera.aperture_blades", "5", "test"}});
  ASSERT_EQ(poly.cfg.camera.aperture, CameraDesc::Aperture::Polygon);
  RenderStats s;
  const IrradianceImage a = test::render(circle, 1, &s);
  const IrradianceImage b = test::render(poly, 1, &s);
  EXPECT_NEAR(blockMean(b, 8, 6) / blockMean(a, 8, 6), 1.0, 0.01);
}

TEST(ThinLens, BadLensInputIsAnError) {
  EXPECT_NE(test::configError("camera: {model: thin_lens, focal_length_mm: 50, focus_distance_m: 0.05}")
                .find("camera.focus_distance_m: must exceed the focal length"), std::string::npos);
  EXPECT_NE(test::configError("camera: {model: thin_lens, focal_length_mm: 50, focus_distance_m: 0.01}")
                .find("camera.focus_distance_m: must exceed the focal length"), std::string::npos);
  EXPECT_NE(test::configError("camera: {model: thin_lens, f_number: 0}").find("camera.f_number: out of range"), std::string::npos);
  EXPECT_NE(test::configError("camera: {model: thin_lens, f_number: -1}").find("camera.f_number: out of range"), std::string::npos);
  EXPECT_NE(test::configError("camera: {model: thin_lens, aperture_shape: polygon, aperture_blades: 2}")
                .find("camera.aperture_blades: out of range: 2 is not in [3, 64]"), std::string::npos);
  EXPECT_NE(test::configError("camera: {model: thin_lens, aperture_blades: 1}").find("camera.aperture_blades: out of range"), std::string::npos);
  EXPECT_NE(test::configError("camera: {principal_point_px: [700, 10]}\nsensor: {resolution_px: [640, 480]}")
                .find("camera.principal_point_px: (700, 10) lies outside the 640×480 sensor"), std::string::npos);
  EXPECT_NE(test::configError("camera: {focus_distance_m: 2}").find("a pinhole has no focus"), std::string::npos);
}

TEST(ThinLens, ExtremesStayFiniteAndStable) {
  // Focus 1.0001 f (magnification 10⁴), f/0.95 and f/64.
  for (const char* cam : {"{model: thin_lens, focal_length_mm: 10, f_number: 2, focus_distance_m: 0.010001}",
                          "{model: thin_lens, focal_length_mm: 10, f_number: 0.95}",
                          "{model: thin_lens, focal_length_mm: 10, f_number: 64, focus_distance_m: 0.5}"}) {
    const test::Built b = test::build(fmt::format(R"(
render: {{spp: 64}}
camera: {}
sensor: {{resolution_px: [16, 12], pixel_pitch_um: 20}}
materials: {{m: {{type: lambert, albedo: 0.5}}}}
objects: [{{shape: sphere, radius_m: 0.3, material: m, transform: {{translate_m: [0, 0, 2]}}}}]
lights: [{{type: environment, radiance_W_per_sr_m2: 1}}]
)", cam));
    RenderStats s;
    const IrradianceImage img = test::render(b, 1, &s);
    for (float e : img.E) ASSERT_TRUE(std::isfinite(e) && e >= 0.0f) << cam;
    const double Nw = b.camera->workingFNumber();
    // Sky pixels near the axis (uniform radiance 1) sit at π/(4·Nw²), within the Monte Carlo
    // error of 64 stratified stop samples.
    EXPECT_NEAR(blockMean(img, 8, 6, 0) / (kPi / (4 * Nw * Nw)), 1.0, 0.02) << cam;
  }
}

}  // namespace camsim

namespace camsim {

TEST(ThinLens, DistortedCornerIrradianceIsThePinholesAtSmallApertures) {
  // A uniform sky (L = 1) through barrel distortion (k1 = −0.2) at f/16, 2 mm focal length,
  // 48×36 pixels of 50 µm: the corner pixel sits at r_d/f = 0.73, where its undistorted chief
  // ray is at 0.9 — cos⁴ of the two differ by 35 %. Both models take θ from the distorted
  // radius (docs/physics.md): the pinhole gives π/(4N²)·cos⁴θ_d, the thin lens the integral of
  // cos⁴θ/v² over its stop at the pixel's real position (quadrature here, exactThinLens). Each
  // pixel is rendered alone (a 1×1 region of interest) at 1024 spp.
  const std::string dist = "distortion: {model: brown_conrady, k1: -0.2}";
  auto render = [&](bool thin, int px, int py, double& v, double& R) {
    const test::Built b = test::build(fmt::format(R"(
lights: [{{type: environment, radiance_W_per_sr_m2: 1}}]
sensor: {{resolution_px: [48, 36], pixel_pitch_um: 50, roi_px: [{}, {}, 1, 1]}}
render: {{spp: 1024, max_bounces: 0}}
camera: {{model: {}, position_m: [0, 0, 0], look_at_m: [0, 1, 0], focal_length_mm: 2, f_number: 16, {}}}
)", px, py, thin ? "thin_lens" : "pinhole", dist));
    v = b.camera->imageDistance_m();
    R = 0.5 * b.camera->apertureDiameter_m();
    const IrradianceImage img = test::render(b, 1);
    return std::pair{static_cast<double>(img.E[0]), std::sqrt(static_cast<double>(img.variance[0])) / img.E[0]};
  };
  // Each pixel averages over its 50 µm footprint: the references do too (8×8 midpoints).
  auto overPixel = [](int px, int py, auto&& at) {
    double s = 0.0;
    for (int j = 0; j < 8; ++j)
      for (int i = 0; i < 8; ++i) s += at((px - 23.5 + (i + 0.5) / 8 - 0.5) * 50e-6, (py - 17.5 + (j + 0.5) / 8 - 0.5) * 50e-6);
    return s / 64.0;
  };
  for (const auto& [px, py] : {std::pair{0, 0}, std::pair{47, 35}, std::pair{0, 18}, std::pair{24, 18}}) {
    double v = 0, R = 0;
    const auto [eb, rb] = render(false, px, py, v, R);
    const auto [ea, ra] = render(true, px, py, v, R);
    const double pinhole = overPixel(px, py, [](double xs, double ys) {
      const double t2 = (xs * xs + ys * ys) / (2e-3 * 2e-3);  // tan²θ_d
      return kPi / (4.0 * 16.0 * 16.0) / ((1 + t2) * (1 + t2));
    });
    const double thin = overPixel(px, py, [&](double xs, double ys) { return exactThinLens(xs, ys, v, R); });
    // Tolerance: 10⁻³. The render's own σ (1.7·10⁻³ at the corner for the pinhole) ignores the
    // 32×32 strata of 1024 spp and is ~100× conservative for this smooth integrand; the
    // stratified error is below 10⁻⁴, and 10⁻³ is still 350× smaller than the old thin lens's
    // 35 % error at the corner.
    EXPECT_NEAR(eb / pinhole, 1.0, 1e-3) << px << "," << py;
    EXPECT_NEAR(ea / thin, 1.0, 1e-3) << px << "," << py;
    // And the two models agree to their small-aperture difference, (R/v)² ≈ 10⁻³ by the
    // references, which the renders reproduce.
    EXPECT_NEAR(thin / pinhole, 1.0, 1.5e-3) << px << "," << py;
    EXPECT_NEAR(ea / eb, thin / pinhole, 2e-3) << px << "," << py;
    const double tolA = 4.0 * ra, tolB = 4.0 * rb;
    if (std::getenv("CAMSIM_VERBOSE"))
      std::printf("(%d,%d): pinhole %.6f thin %.6f (tol %.1e %.1e), lens/pinhole %.5f\n", px, py, eb / pinhole,
                  ea / thin, tolB, tolA, ea / eb);
  }
}

}  // namespace camsim

namespace camsim {

TEST(ThinLens, BothApertureConventionsRenderTheirOwnConeAndMetadataSaysWhich) {
  // f_number N sets the image-side cone by the sine condition: on-axis E = π·L/(4N²(1+m)²).
  // aperture_diameter_mm D = f/N sets the entrance pupil, as pbrt, Blender and ISETCam do:
  // E = π·L/(1 + 4(v/D)²) (ISETCam's oiCalculateIrradiance). At f/1.4 they differ by 13 % in
  // light, at f/2.8 by 3 %. A 2×2 block of 1 µm pixels on the axis (cos⁴ = 1 − 10⁻¹²) under a
  // uniform sky, L = 1.
  for (double N : {1.4, 2.8}) {
    for (const char* focus : {"infinity", "0.5"}) {
      double e[2], na[2];
      for (int conv = 0; conv < 2; ++conv) {
        const std::string stop = conv == 0 ? fmt::format("f_number: {}", N) : fmt::format("aperture_diameter_mm: {:.17g}", 50.0 / N);
        const test::Built b = test::build(fmt::format(R"(
lights: [{{type: environment, radiance_W_per_sr_m2: 1}}]
sensor: {{resolution_px: [2, 2], pixel_pitch_um: 1}}
render: {{spp: 1024, max_bounces: 0}}
camera: {{model: thin_lens, position_m: [0, 0, 0], look_at_m: [0, 1, 0], focal_length_mm: 50, {}, focus_distance_m: {}}}
)", stop, focus));
        const IrradianceImage img = test::render(b, 1);
        double mean = 0, var = 0;
        for (size_t p = 0; p < 4; ++p) {
          mean += img.E[p] / 4.0;
          var += img.variance[p] / 16.0;
        }
        const Camera& cam = *b.camera;
        const double v = cam.imageDistance_m(), m = cam.magnification();
        const double expected = conv == 0 ? kPi / (4.0 * N * N * (1 + m) * (1 + m))
                                          : kPi / (1.0 + 4.0 * (v / (50e-3 / N)) * (v / (50e-3 / N)));
        EXPECT_NEAR(mean / expected, 1.0, 4.0 * std::sqrt(var) / mean + 1e-4) << "f/" << N << " focus " << focus << " conv " << conv;
        // Metadata: the rendered cone's NA gives the irradiance, π·NA²; the working f-number is 1/(2·NA).
        const nlohmann::json md = cameraMetadata(cam);
        na[conv] = md["image_side_numerical_aperture"];
        EXPECT_NEAR(kPi * na[conv] * na[conv] / expected, 1.0, 1e-12);
        EXPECT_NEAR(md["working_f_number"].get<double>() * 2.0 * na[conv], 1.0, 1e-12);
        if (conv == 0) {
          EXPECT_NEAR(md["working_f_number"].get<double>(), N * (1 + m), 1e-12 * N);
          EXPECT_NE(md["f_number_convention"].get<std::string>().find("radiometric"), std::string::npos);
        } else {
          EXPECT_NEAR(md["entrance_pupil_diameter_m"].get<double>(), 50e-3 / N, 1e-15);
          EXPECT_NEAR(md["working_f_number_paraxial"].get<double>(), v / (50e-3 / N), 1e-12);
          EXPECT_NE(md["f_number_convention"].get<std::string>().find("entrance pupil"), std::string::npos);
        }
        e[conv] = mean;
      }
      // The two conventions' light ratio: (1 + 4N_w²)/(4N_w²), N_w = N(1+m) — 1.128 at f/1.4, 1.032 at f/2.8.
      if (std::string(focus) == "infinity") {
        EXPECT_NEAR(e[0] / e[1], (1 + 4 * N * N) / (4 * N * N), 4e-3) << N;
      }
    }
  }
}

}  // namespace camsim
