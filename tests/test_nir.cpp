// The near infrared: a mono sensor without an IR-cut filter under tungsten light collects the
// signal silicon gives it beyond 730 nm, the automatic wavelength grid reaches as far as that
// signal does, and metadata says how much a grid that stops short leaves out.
#include <gtest/gtest.h>
#include <fmt/format.h>

#include <cmath>
#include <fstream>
#include <nlohmann/json.hpp>

#include "core/units.h"
#include "sim/pipeline.h"
#include "test_util.h"

namespace camsim {

namespace {

// Planck's law, relative (the constants cancel in the ratios below), written here apart from
// core/spectrum's: h = 6.62607015e-34 J s, c = 299792458 m/s, k = 1.380649e-23 J/K (SI 2019).
double planck(double nm, double T) {
  const double l = nm * 1e-9, h = 6.62607015e-34, c = 299792458.0, k = 1.380649e-23;
  return 1.0 / (std::pow(l, 5) * std::expm1(h * c / (l * k * T)));
}

// A uniform environment of radiance L (a total over 380–730 nm) with a 2856 K tungsten shape,
// seen through a pinhole at f/4 by the generic mono sensor with a clear window.
std::string scene(const std::string& render) {
  return fmt::format(R"(
render: {{spp: 4{}}}
camera: {{position_m: [0, 0, 0], look_at_m: [0, 1, 0], focal_length_mm: 4.0, f_number: 4, transmittance: 1}}
sensor: {{resolution_px: [16, 12], pixel_pitch_um: 20, exposure_time_ms: 10, read_noise_e: 0, dark_current_e_per_s: 0}}
lights: [{{type: environment, radiance_W_per_sr_m2: 2, spectrum: {{blackbody_K: 2856}}}}]
)", render);
}

}  // namespace

TEST(NearInfrared, TungstenOnAMonoSensorWithoutIrCutKeepsItsInfraredSignal) {
  const test::Built b = test::build(scene(""));
  // The automatic grid keeps the 16 visible bands and adds bands of the same width.
  ASSERT_GT(b.grid.bands(), 16);
  EXPECT_DOUBLE_EQ(b.grid.upper_nm(15), 730.0);
  EXPECT_GE(b.grid.max_nm(), 1000.0);
  EXPECT_LE(b.grid.max_nm(), 1150.0);  // silicon's band gap: nothing to gain beyond
  RenderStats stats;
  const IrradianceImage img = test::render(b, 1, &stats);
  const Sensor sensor(b.cfg.sensor, b.cfg.pixels, b.grid);
  const Spectrum qe = genericMonoQe();

  // Expected photo-electrons per pixel, integrated here over 1 nm: A·t·(π·cos⁴θ/(4N²))·
  // ∫ L(λ)·QE(λ)·λ/(hc) dλ with L(λ) = L·B(λ)/∫₃₈₀⁷³⁰B (the radiance is a total over 380–730 nm).
  const double L = 2.0, N = 4.0, A = 20e-6 * 20e-6, t = 10e-3, hc = 6.62607015e-34 * 299792458.0;
  double refPower = 0.0, visible = 0.0, all = 0.0;
  for (double nm = 380.5; nm < 730; nm += 1) refPower += planck(nm, 2856);
  for (double nm = 380.5; nm < 1200; nm += 1) {
    const double e = L * planck(nm, 2856) / refPower * qe.eval(nm) * nm * 1e-9 / hc;
    all += e;
    if (nm < 730) visible += e;
  }
  const Intrinsics& K = b.camera->intrinsics();
  for (const auto& [x, y] : {std::pair{8, 6}, std::pair{0, 0}, std::pair{15, 11}}) {
    double cos4 = 0.0;
    for (int j = 0; j < 32; ++j)
      for (int i = 0; i < 32; ++i) {
        const double a = (x - 0.5 + (i + 0.5) / 32 - K.cx) / K.fx, c = (y - 0.5 + (j + 0.5) / 32 - K.cy) / K.fy;
        cos4 += std::pow(1.0 + a * a + c * c, -2.0) / (32 * 32);
      }
    const double expected = A * t * units::kPi * cos4 / (4 * N * N) * all;
    const size_t p = static_cast<size_t>(y) * img.width + x;
    const double got = sensor.meanPhotoElectrons(&img.E[p * img.bands], 0);
    // 0.3 %: the renderer takes the irradiance as flat within each 21.875 nm band, weighted by
    // the band's mean QE·λ; the product of band means differs from the 1 nm integral by the
    // covariance of B and QE·λ within the bands (rising B, falling QE beyond 730 nm), ~0.1 %.
    EXPECT_NEAR(got / expected, 1.0, 3e-3) << x << "," << y;
  }
  // Beyond 730 nm the sensor collects a large share: a grid stopping there would lose it.
  EXPECT_GT(all / visible, 1.5);
}

TEST(NearInfrared, MetadataSaysHowMuchSignalAGridLeavesOut) {
  namespace fs = std::filesystem;
  const auto run = [](const std::string& render, const std::string& name) {
    const fs::path d = test::tempDir("nir", name);
    RunOptions opts;
    opts.outDir = (d / "out").string();
    opts.threads = 2;
    runRender(test::configFrom(scene(render)), opts);
    std::ifstream f(d / "out" / "metadata.json");
    return nlohmann::json::parse(f)["wavelength_grid"];
  };
  const nlohmann::json autoGrid = run("", "auto"), cut = run(", wavelength_max_nm: 730", "cut");

  // The share beyond 730 nm of the signal, from Planck and the QE table here, over 1 nm.
  const Spectrum qe = genericMonoQe();
  double all = 0.0, beyond = 0.0;
  for (double nm = 380.5; nm < 1200; nm += 1) {
    const double e = planck(nm, 2856) * qe.eval(nm) * nm;
    all += e;
    if (nm > 730) beyond += e;
  }
  const double share = cut["signal_outside_grid"]["mono"].get<double>();
  EXPECT_NEAR(share, beyond / all, 2e-3 * beyond / all);  // both are 1 nm midpoint sums
  EXPECT_GT(share, 0.3);
  EXPECT_EQ(cut["signal_outside_grid_from"]["mono"], "lights.0");
  EXPECT_EQ(cut["max_source"], "render.wavelength_max_nm");
  // The automatic grid leaves at most 0.1 % out, and radiometric inputs keep their reference range.
  EXPECT_LE(autoGrid["signal_outside_grid"]["mono"].get<double>(), 1e-3);
  EXPECT_EQ(autoGrid["radiometric_reference_nm"], nlohmann::json::parse("[380.0, 730.0]"));
  EXPECT_EQ(cut["radiometric_reference_nm"], nlohmann::json::parse("[380.0, 730.0]"));
}

TEST(NearInfrared, AnIrCutFilterOrAConstantLightKeepsTheGridVisible) {
  // With the default scene's IR-cut, or a light whose spectrum is constant (equal energy over
  // the reference range only), nothing is seen beyond 730 nm: the grid stays 380–730 nm.
  const Config withCut = test::configFrom(scene(""), {{"sensor.ir_cut", "{tabulated: [[380, 0.9], [650, 0.9], [700, 0]]}", "--set sensor.ir_cut"}});
  EXPECT_DOUBLE_EQ(withCut.render.wavelengthMax_nm, 730.0);
  const Config flat = test::configFrom(scene(""), {{"lights.0.spectrum", "1", "--set lights.0.spectrum=1"}});
  EXPECT_DOUBLE_EQ(flat.render.wavelengthMax_nm, 730.0);
  EXPECT_EQ(bandsOf(flat), 1);
}

TEST(NearInfrared, EachConfigGetsTheGridOfItsOwnSpectraWithinOneProcess) {
  // The automatic grid's search is remembered by its inputs (a sweep's points share their
  // spectra): configs that differ only in their IR-cut, parsed in turn in one process, each get
  // their own edge — no cut reaches furthest, a cut at 900 nm less far, one at 700 nm none.
  auto edge = [](const std::string& cut) {
    std::vector<Override> ov;
    if (!cut.empty()) ov.push_back({"sensor.ir_cut", cut, "--set sensor.ir_cut"});
    return test::configFrom(scene(""), ov).render.wavelengthMax_nm;
  };
  const std::string cut700 = "{tabulated: [[380, 0.9], [650, 0.9], [700, 0]]}";
  const std::string cut900 = "{tabulated: [[380, 0.9], [850, 0.9], [900, 0]]}";
  const double none = edge(""), at700 = edge(cut700), at900 = edge(cut900);
  EXPECT_DOUBLE_EQ(at700, 730.0);
  EXPECT_GT(at900, 730.0);
  EXPECT_GT(none, at900);
  EXPECT_DOUBLE_EQ(edge(""), none);
  EXPECT_DOUBLE_EQ(edge(cut900), at900);
  EXPECT_DOUBLE_EQ(edge(cut700), 730.0);
}

TEST(NearInfrared, AReflectanceTableMustCoverTheGrid) {
  const std::string msg = test::configError(scene("") + "materials: {m: {type: lambert, albedo: {tabulated: [[380, 0.2], [730, 0.8]]}}}\n"
                                                        "objects: [{shape: sphere, radius_m: 0.1, material: m, transform: {translate_m: [0, 1, 0]}}]\n");
  EXPECT_NE(msg.find("test.yaml:6:"), std::string::npos) << msg;
  EXPECT_NE(msg.find("materials.m.albedo.tabulated: the table covers 380–730 nm but the render's wavelength grid is 380–"), std::string::npos) << msg;
  // Given explicitly, the grid the table covers is accepted.
  EXPECT_EQ(test::configError(scene(", wavelength_max_nm: 730") + "materials: {m: {type: lambert, albedo: {tabulated: [[380, 0.2], [730, 0.8]]}}}\n"
                                                                  "objects: [{shape: sphere, radius_m: 0.1, material: m}]\n"),
            "(no error)");
}

}  // namespace camsim
