// The sensor stage through the config and the CLI: bad sensor input, presets, the expose seam
// (re-exposing a saved irradiance.exr reproduces the render's raw frame bit for bit), and the
// colour preview's demosaic orientation.
#include <gtest/gtest.h>
#include <fmt/format.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>
#include <set>
#include <sstream>
#include <tuple>

#include "sim/exr_io.h"
#include "sim/pipeline.h"
#include "sim/raw_preview.h"
#include "test_util.h"

namespace camsim {
namespace {

namespace fs = std::filesystem;

fs::path tempDir(const std::string& name) { return test::tempDir("sp", name); }

int runCli(const std::string& args, std::string* err = nullptr, std::string* out = nullptr) {
  const fs::path e = fs::temp_directory_path() / ("camsim_sp_err_" + std::to_string(::getpid()));
  const fs::path o = fs::temp_directory_path() / ("camsim_sp_out_" + std::to_string(::getpid()));
  const int status =
      std::system((std::string(CAMSIM_EXE) + " " + args + " >" + (out ? o.string() : "/dev/null") + " 2>" + e.string()).c_str());
  auto read = [](const fs::path& p) {
    std::ifstream f(p);
    std::stringstream ss;
    ss << f.rdbuf();
    return ss.str();
  };
  if (err) *err = read(e);
  if (out) *out = read(o);
  fs::remove(e);
  fs::remove(o);
  return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
}

using test::slurp;

}  // namespace

TEST(SensorConfig, BadSensorInputNamesTheKey) {
  EXPECT_NE(test::configError("sensor: {adc_bits: 17}").find("sensor.adc_bits: out of range: 17 is not in [1, 16]"), std::string::npos);
  EXPECT_NE(test::configError("sensor: {adc_bits: 0}").find("sensor.adc_bits: out of range"), std::string::npos);
  EXPECT_NE(test::configError("sensor: {read_noise_e: -1}").find("sensor.read_noise_e: out of range"), std::string::npos);
  EXPECT_NE(test::configError("sensor: {dsnu_e: -0.5}").find("sensor.dsnu_e: out of range"), std::string::npos);
  EXPECT_NE(test::configError("sensor: {qe: 1.2}").find("sensor.qe: out of range: 1.2 is not in [0, 1]"), std::string::npos);
  EXPECT_NE(test::configError("sensor: {cfa: RGGB, qe: {r: 0.5, g: 1.5, b: 0.4}}").find("sensor.qe.g: out of range"), std::string::npos);
  EXPECT_NE(test::configError("sensor: {cfa: RGGB, resolution_px: [641, 480]}").find("sensor.cfa: a 2×2 RGGB pattern does not tile"), std::string::npos);
  EXPECT_NE(test::configError("sensor: {exposure_time_ms: 0}").find("sensor.exposure_time_ms: out of range: 0 is not in (0, "), std::string::npos);
  EXPECT_NE(test::configError("sensor: {adc_bits: 8, black_level_DN: 300}").find("sensor.black_level_DN: above the largest code"), std::string::npos);
  EXPECT_NE(test::configError("sensor: {noise: {shott: false}}").find("sensor.noise.shott: unknown key"), std::string::npos);
}

TEST(SensorConfig, PresetsProvideDefaultsThatTheConfigOverrides) {
  const fs::path d = tempDir("preset");
  {
    std::ofstream f(d / "cam.yaml");
    f << "sensor:\n  pixel_pitch_um: 5.86\n  full_well_e: 32000\n  read_noise_e: 6.5\n  adc_bits: 12\n";
  }
  {
    std::ofstream f(d / "scene.yaml");
    f << "sensor: {preset: cam.yaml, read_noise_e: 3.0}\n";
  }
  const Config c = loadConfigFile((d / "scene.yaml").string(), {});
  EXPECT_DOUBLE_EQ(c.pixels.pitchX_m, 5.86e-6);
  EXPECT_DOUBLE_EQ(c.sensor.fullWell_e, 32000.0);
  EXPECT_DOUBLE_EQ(c.sensor.readNoise_e, 3.0);
  // An error inside the preset names the preset file and its line.
  {
    std::ofstream f(d / "bad.yaml");
    f << "sensor:\n  full_well_e: -5\n";
  }
  {
    std::ofstream f(d / "scene2.yaml");
    f << "sensor: {preset: bad.yaml}\n";
  }
  try {
    loadConfigFile((d / "scene2.yaml").string(), {});
    ADD_FAILURE() << "no error";
  } catch (const ConfigError& e) {
    EXPECT_EQ(std::string(e.what()).rfind((d / "bad.yaml").string() + ":2:16: sensor.full_well_e: out of range", 0), 0u) << e.what();
  }
  // A preset chosen with --set replaces the keys the config's sensor section shares with it
  // (the config's other sensor keys stay), and a --set key still beats the preset.
  const Config s = loadConfigFile((d / "scene.yaml").string(),
                                  {parseOverride("sensor.preset=" + (d / "cam.yaml").string()),
                                   parseOverride("sensor.full_well_e=20000")});
  EXPECT_DOUBLE_EQ(s.sensor.readNoise_e, 6.5);      // the preset's, not the file's 3.0
  EXPECT_DOUBLE_EQ(s.sensor.fullWell_e, 20000.0);   // --set beats the preset
  EXPECT_DOUBLE_EQ(s.pixels.pitchX_m, 5.86e-6);
}

// The default scene's own sensor section does not mask a preset given on the command line:
// `camsim render --set sensor.preset=…` renders with that sensor.
TEST(SensorConfig, APresetOnTheCommandLineGivesThatSensorInTheDefaultScene) {
  const fs::path d = tempDir("preset_cli");
  ASSERT_EQ(runCli("render --out " + (d / "o").string() +
                   " --set sensor.preset=sensors/imx174_rggb.yaml --set sensor.resolution_px=[64,40] --set render.spp=1"), 0);
  std::ifstream f(d / "o" / "metadata.json");
  const auto s = nlohmann::json::parse(f)["resolved_config"]["sensor"];
  EXPECT_EQ(s["pixel_pitch_um"], 5.86);
  EXPECT_EQ(s["full_well_e"], 32691);
  EXPECT_EQ(s["read_noise_e"], 6.83);
  EXPECT_EQ(s["system_gain_DN_per_e"], 0.1225);
  EXPECT_EQ(s["dsnu_e"], 0);                              // the preset's explicit 0 beats the scene's 1
  EXPECT_EQ(s["resolution_px"], nlohmann::json({64, 40}));  // --set beats the preset
  EXPECT_EQ(s["exposure_time_ms"], 8);                     // the scene's, the preset has none
}

// The shipped datasheet presets: the values load as the cited EMVA 1288 results give them, and
// the closed forms SNRmax = √μe.sat and DR = μe.sat/σd reproduce the datasheet's own derived
// figures (IMX174: 45.12 dB and 73 dB; ICX625: 37.71 dB and 9.41 bits, which Point Grey
// computes from the absolute sensitivity threshold, hence the 0.1-bit tolerance).
TEST(SensorPresets, ShippedDatasheetPresetsLoadAsCited) {
  struct Case {
    const char* file;
    double pitch_um, qe525, sigma_d, sat_e, K;
    int w, h;
    double snrMax_dB, snrTol_dB, drBits, drTolBits;
  };
  const Case cases[] = {
      {"sensors/imx174_mono.yaml", 5.86, 0.77, 6.83, 32691, 1.0 / (0.51 * 16), 1920, 1200, 45.12, 0.05,
       73.0 / (20 * std::log10(2.0)), 0.1},
      {"sensors/icx625_mono.yaml", 3.45, 0.57, 8.28, 5903, 0.68, 2448, 2048, 37.71, 0.05, 9.41, 0.1},
  };
  for (const Case& c : cases) {
    SCOPED_TRACE(c.file);
    const Config cfg = parseConfig(std::string("sensor: {preset: ") + c.file + "}\n", "test.yaml",
                                   CAMSIM_SOURCE_DIR "/configs", {});
    const SensorDesc& s = cfg.sensor;
    EXPECT_NEAR(cfg.pixels.pitchX_m, c.pitch_um * 1e-6, 1e-12);
    EXPECT_EQ(cfg.pixels.width, c.w);
    EXPECT_EQ(cfg.pixels.height, c.h);
    ASSERT_EQ(s.qe.size(), 1u);
    EXPECT_NEAR(s.qe[0].eval(525.0), c.qe525, 1e-9);
    EXPECT_LE(s.qe[0].maxOver(380, 730), c.qe525 + 0.02);  // 525 nm is at or near the peak
    EXPECT_DOUBLE_EQ(s.readNoise_e, c.sigma_d);
    EXPECT_DOUBLE_EQ(s.fullWell_e, c.sat_e);
    EXPECT_NEAR(s.K(), c.K, 5e-4);
    EXPECT_EQ(s.adcBits, 12);
    EXPECT_GT(s.darkCurrent_e_per_s, 0.0);
    // Saturation comes from the full well, below the ADC's top code, as on the real camera.
    EXPECT_LT(s.K() * s.fullWell_e, 4095.0);
    EXPECT_GT(s.K() * s.fullWell_e, 0.95 * 4095.0);
    EXPECT_NEAR(10 * std::log10(s.fullWell_e), c.snrMax_dB, c.snrTol_dB);
    EXPECT_NEAR(std::log2(s.fullWell_e / s.readNoise_e), c.drBits, c.drTolBits);
  }
}

// The Bayer preset: the monochrome IMX174's EMVA values, and colour QE built by Basler's method
// for colour sensors (cited in the file): green at 525 nm is the monochrome QE (0.77), and
// behind the IR-cut filter it is 0.77 × 0.93 = 71.6 %. Each channel peaks where its filter does.
TEST(SensorPresets, BayerPresetIsTheMonoDieBehindAColourFilterArray) {
  const Config mono = parseConfig("sensor: {preset: sensors/imx174_mono.yaml}\n", "test.yaml", CAMSIM_SOURCE_DIR "/configs", {});
  const Config col = parseConfig("sensor: {preset: sensors/imx174_rggb.yaml}\n", "test.yaml", CAMSIM_SOURCE_DIR "/configs", {});
  const SensorDesc& m = mono.sensor;
  const SensorDesc& c = col.sensor;
  EXPECT_EQ(c.cfa, Cfa::RGGB);
  ASSERT_EQ(c.qe.size(), 3u);
  EXPECT_DOUBLE_EQ(c.readNoise_e, m.readNoise_e);
  EXPECT_DOUBLE_EQ(c.fullWell_e, m.fullWell_e);
  EXPECT_DOUBLE_EQ(c.K(), m.K());
  EXPECT_EQ(c.adcBits, m.adcBits);
  EXPECT_EQ(col.pixels.width, mono.pixels.width);
  EXPECT_DOUBLE_EQ(col.pixels.pitchX_m, mono.pixels.pitchX_m);
  EXPECT_NEAR(c.qe[1].eval(525.0), m.qe[0].eval(525.0), 1e-9);
  EXPECT_NEAR(c.qe[1].eval(525.0) * c.irCut.eval(525.0), 0.716, 0.001);
  // No channel's QE exceeds the bare silicon's, at any wavelength.
  for (double nm = 380; nm <= 730; nm += 5)
    for (int ch = 0; ch < 3; ++ch) EXPECT_LE(c.qe[ch].eval(nm), m.qe[0].eval(nm) + 1e-3) << ch << " at " << nm << " nm";
  auto peak = [&](int ch) {
    double best = 0, at = 0;
    for (double nm = 400; nm <= 700; nm += 1)
      if (c.qe[ch].eval(nm) * c.irCut.eval(nm) > best) best = c.qe[ch].eval(nm) * c.irCut.eval(nm), at = nm;
    return at;
  };
  EXPECT_GE(peak(0), 600.0);
  EXPECT_NEAR(peak(1), 530.0, 15.0);
  EXPECT_NEAR(peak(2), 460.0, 15.0);
  // The IR-cut filter removes the colour filters' near-infrared leak.
  EXPECT_EQ(c.irCut.eval(700.0), 0.0);
}

// The preview's colour matrix, derived from each Bayer sensor's QE curves, reproduces the 24
// ColorChecker patches (Ohta's reflectances) under CIE D65: CIELAB ΔE*ab between what the
// camera's white-balanced, matrixed RGB says and the patch's true colour. The matrix is fitted
// to smooth training spectra, not to the chart, so this is a test of it. Measured (16 bands):
// built-in curves mean 3.39, worst 9.67; the IMX174 Bayer preset mean 2.63, worst 7.49. The
// limits (mean 4, each patch 12) are those of a usable 3×3 camera matrix; without the matrix
// (white balance only) the mean is 18.4 and 16.5.
TEST(RawPreview, ColourMatrixFromTheQeCurvesReproducesTheColourChecker) {
  auto lab = [](const std::array<double, 3>& xyz) {
    const double n[3] = {0.95047, 1.0, 1.08883};
    double f[3];
    for (int i = 0; i < 3; ++i) {
      const double t = xyz[i] / n[i];
      f[i] = t > 216.0 / 24389 ? std::cbrt(t) : (24389.0 / 27 * t + 16) / 116;
    }
    return std::array<double, 3>{116 * f[1] - 16, 500 * (f[0] - f[1]), 200 * (f[1] - f[2])};
  };
  auto srgbToXyz = [](const double rgb[3]) {
    return std::array<double, 3>{0.4124 * rgb[0] + 0.3576 * rgb[1] + 0.1805 * rgb[2],
                                 0.2126 * rgb[0] + 0.7152 * rgb[1] + 0.0722 * rgb[2],
                                 0.0193 * rgb[0] + 0.1192 * rgb[1] + 0.9505 * rgb[2]};
  };
  struct Case {
    const char* name;
    Config cfg;
  };
  std::vector<Case> cases;
  cases.push_back({"built-in curves (configs/default.yaml)", loadConfigFile(CAMSIM_SOURCE_DIR "/configs/default.yaml", {})});
  cases.push_back({"sensors/imx174_rggb.yaml",
                   parseConfig("sensor: {preset: sensors/imx174_rggb.yaml, resolution_px: [64, 40]}\n", "test.yaml",
                               CAMSIM_SOURCE_DIR "/configs", {})});
  const WavelengthGrid g(380.0, 730.0, 16);
  for (const Case& k : cases) {
    SCOPED_TRACE(k.name);
    const Sensor s(k.cfg.sensor, test::pixelArray(64, 40, 25e-12), g);
    const ColourRendering cr = colourRendering(s, g);
    auto camera = [&](const Spectrum& refl) {
      std::array<double, 3> cam{0, 0, 0};
      for (int b = 0; b < g.bands(); ++b) {
        double p = 0.0;  // D65 × reflectance over the band
        for (int i = 0; i < 20; ++i) {
          const double nm = g.lower_nm(b) + (i + 0.5) * (g.upper_nm(b) - g.lower_nm(b)) / 20;
          p += cieD65(nm) * refl.eval(nm) * (g.upper_nm(b) - g.lower_nm(b)) / 20;
        }
        for (int c = 0; c < 3; ++c) cam[c] += p * s.electronsPerIrradiance()[c][b];
      }
      return cam;
    };
    const std::array<double, 3> white = camera(Spectrum::constant(1.0));
    double sum = 0.0, worst = 0.0, identitySum = 0.0;
    for (int p = 0; p < chart::kPatches; ++p) {
      const Spectrum refl = test::chartPatch(p);
      const std::array<double, 3> truth = test::xyzUnderD65(refl);
      const std::array<double, 3> cam = camera(refl);
      double wb[3], rgb[3];
      for (int c = 0; c < 3; ++c) wb[c] = cam[c] * cr.whiteBalance[c] / white[1];
      for (int r = 0; r < 3; ++r) rgb[r] = cr.cameraToSrgb[r][0] * wb[0] + cr.cameraToSrgb[r][1] * wb[1] + cr.cameraToSrgb[r][2] * wb[2];
      const auto L1 = lab(srgbToXyz(rgb)), L0 = lab(truth), Li = lab(srgbToXyz(wb));
      const double dE = std::hypot(L1[0] - L0[0], L1[1] - L0[1], L1[2] - L0[2]);
      sum += dE;
      worst = std::max(worst, dE);
      identitySum += std::hypot(Li[0] - L0[0], Li[1] - L0[1], Li[2] - L0[2]);
      EXPECT_LT(dE, 12.0) << chart::kColorCheckerOhta[p].name;
    }
    std::printf("[ colour  ] %s: mean ΔE*ab %.2f, worst %.2f; without the matrix %.2f\n", k.name,
                sum / chart::kPatches, worst, identitySum / chart::kPatches);
    EXPECT_LT(sum / chart::kPatches, 4.0);
    EXPECT_GT(identitySum / chart::kPatches, 8.0);  // without the matrix the colours are off
  }
}

TEST(ExposeSeam, ReExposingTheSavedIrradianceReproducesTheRawFrame) {
  const fs::path d = tempDir("seam");
  const std::string small = " --set sensor.resolution_px=[64,48] --set render.spp=2 --seed 3";
  ASSERT_EQ(runCli("render --out " + (d / "r").string() + small), 0);
  ASSERT_EQ(runCli("expose " + (d / "r" / "irradiance.exr").string() + " --out " + (d / "e").string() +
                   " --set sensor.resolution_px=[64,48] --seed 3"), 0);
  EXPECT_TRUE(slurp(d / "r" / "raw.png") == slurp(d / "e" / "raw.png"));
  // A different exposure from the same irradiance: brighter, with no render.
  ASSERT_EQ(runCli("expose " + (d / "r" / "irradiance.exr").string() + " --out " + (d / "e2").string() +
                   " --set sensor.resolution_px=[64,48] --set sensor.exposure_time_ms=16"), 0);
  std::ifstream m1(d / "e" / "metadata.json"), m2(d / "e2" / "metadata.json");
  const auto j1 = nlohmann::json::parse(m1), j2 = nlohmann::json::parse(m2);
  EXPECT_GT(j2["sensor"]["mean_DN"].get<double>(), 1.5 * j1["sensor"]["mean_DN"].get<double>());
  for (const auto& s : j2["stages"]) EXPECT_NE(s["stage"], "render");
  EXPECT_EQ(j2["libcamera_controls"]["ExposureTime"], 16000);
  // The wrong size is refused, with nothing written.
  std::string err;
  EXPECT_EQ(runCli("expose " + (d / "r" / "irradiance.exr").string() + " --out " + (d / "bad").string(), &err), 2);
  EXPECT_NE(err.find("the image is 64x48 px but sensor.resolution_px is [640, 480]"), std::string::npos) << err;
  EXPECT_FALSE(fs::exists(d / "bad"));
  // Something that is not a camsim irradiance EXR is refused too.
  {
    cv::Mat img(48, 64, CV_32FC3, cv::Scalar(1, 1, 1));
    cv::imwrite((d / "other.exr").string(), img);
  }
  if (fs::exists(d / "other.exr")) {
    EXPECT_EQ(runCli("expose " + (d / "other.exr").string() + " --out " + (d / "bad2").string() +
                     " --set sensor.resolution_px=[64,48]", &err), 2);
    EXPECT_NE(err.find("not a camsim irradiance EXR"), std::string::npos) << err;
  }
}

TEST(RawPreview, BayerDemosaicKeepsColoursWhereTheyAre) {
  // A red wall under a flat emitter, seen by each Bayer pattern: the preview must be red.
  for (const char* cfa : {"RGGB", "BGGR", "GRBG", "GBRG"}) {
    const fs::path d = tempDir(std::string("cfa_") + cfa);
    const Config cfg = test::configFrom(fmt::format(R"(
render: {{spp: 1}}
camera: {{position_m: [0, 0, 1], look_at_m: [0, 0, 0], up: [0, 1, 0]}}
sensor: {{resolution_px: [32, 24], cfa: {}, exposure_time_ms: 10, read_noise_e: 0, system_gain_DN_per_e: 0.3,
          ir_cut: {{tabulated: [[380, 0.9], [640, 0.9], [690, 0.0]]}}}}
materials: {{red: {{type: lambert, albedo: {{tabulated: [[380, 0.03], [580, 0.04], [610, 0.8], [730, 0.8]]}}}}}}
objects: [{{shape: rectangle, size_m: [5, 5], material: red}}]
lights: [{{type: environment, radiance_W_per_sr_m2: 0.3, spectrum: {{cie: D65}}}}]
)", cfa));
    RunOptions opts;
    opts.outDir = (d / "out").string();
    runRender(cfg, opts);
    const cv::Mat p = cv::imread((d / "out" / "preview.png").string());
    ASSERT_FALSE(p.empty());
    const cv::Vec3b c = p.at<cv::Vec3b>(12, 16);  // BGR
    EXPECT_GT(c[2], 2 * c[1]) << cfa;
    EXPECT_GT(c[2], 2 * c[0]) << cfa;
    const cv::Mat raw = cv::imread((d / "out" / "raw.png").string(), cv::IMREAD_UNCHANGED);
    ASSERT_EQ(raw.type(), CV_16UC1);
  }
}

}  // namespace camsim

namespace camsim {

TEST(Roi, ARegionOfInterestIsTheCropOfTheFullFrameBitForBit) {
  // The default scene (Bayer sensor with FPN and every noise term) at 96×72, and its region
  // [34, 18, 40, 30]: irradiance and raw DN of the ROI run equal the crop of the full run.
  const fs::path d = tempDir("roi");
  const std::string common = " --set sensor.resolution_px=[96,72] --set sensor.pixel_pitch_um=23 --set render.spp=2 --seed 5";
  ASSERT_EQ(runCli("render --out " + (d / "full").string() + common), 0);
  ASSERT_EQ(runCli("render --out " + (d / "roi").string() + common + " --set sensor.roi_px=[34,18,40,30]"), 0);
  const ExrChannels full = readExr((d / "full" / "irradiance.exr").string());
  const ExrChannels roi = readExr((d / "roi" / "irradiance.exr").string());
  ASSERT_EQ(roi.width, 40);
  ASSERT_EQ(roi.height, 30);
  for (const char* ch : {"E.b00", "E.b07", "E.b15", "depth.Z"})
    for (int y = 0; y < 30; ++y)
      for (int x = 0; x < 40; ++x)
        ASSERT_EQ(roi.channels.at(ch)[y * 40 + x], full.channels.at(ch)[(y + 18) * 96 + (x + 34)]) << ch;
  const cv::Mat rf = cv::imread((d / "full" / "raw.png").string(), cv::IMREAD_UNCHANGED);
  const cv::Mat rr = cv::imread((d / "roi" / "raw.png").string(), cv::IMREAD_UNCHANGED);
  ASSERT_EQ(rr.cols, 40);
  EXPECT_EQ(cv::norm(rr, rf(cv::Rect(34, 18, 40, 30)), cv::NORM_INF), 0.0);
  // The intrinsics follow the crop: cx' = cx − x0.
  std::ifstream mf(d / "roi" / "metadata.json"), ff(d / "full" / "metadata.json");
  const auto jr = nlohmann::json::parse(mf), jf = nlohmann::json::parse(ff);
  EXPECT_DOUBLE_EQ(jr["intrinsics"]["cx"].get<double>(), jf["intrinsics"]["cx"].get<double>() - 34.0);
  EXPECT_DOUBLE_EQ(jr["intrinsics"]["cy"].get<double>(), jf["intrinsics"]["cy"].get<double>() - 18.0);
  // A ROI off the sensor, or odd-sized on a Bayer sensor, is an error.
  std::string err;
  EXPECT_EQ(runCli("render --out " + (d / "bad").string() + common + " --set sensor.roi_px=[80,0,40,30]", &err), 2);
  EXPECT_NE(err.find("sensor.roi_px: [80, 0, 40, 30] does not fit the 96×72 sensor"), std::string::npos) << err;
  EXPECT_EQ(runCli("render --out " + (d / "bad").string() + common + " --set sensor.roi_px=[0,0,41,30]", &err), 2);
  EXPECT_FALSE(fs::exists(d / "bad"));
}


TEST(Roi, AnOddOriginReadsThePatternFromTheRegionsFirstPixel) {
  // The default scene's RGGB sensor seen from an odd column reads GRBG, from an odd row GBRG,
  // from both BGGR. Metadata, libcamera's ColorFilterArrangement (in metadata.json and from the
  // frame interface) and the preview's demosaic follow; away from its 1-px border (where the
  // bilinear demosaic lacks neighbours) the ROI's preview equals the crop of the full frame's.
  const fs::path d = tempDir("roi_cfa");
  const std::string common = " --set sensor.resolution_px=[96,72] --set sensor.pixel_pitch_um=23 --set render.spp=2 --seed 5";
  ASSERT_EQ(runCli("render --out " + (d / "full").string() + common), 0);
  const cv::Mat pf = cv::imread((d / "full" / "preview.png").string());
  ASSERT_FALSE(pf.empty());
  const std::tuple<int, int, const char*, int> cases[] = {
      {34, 18, "RGGB", 0}, {33, 18, "GRBG", 1}, {34, 17, "GBRG", 2}, {33, 17, "BGGR", 3}};
  for (const auto& [x0, y0, name, libcameraValue] : cases) {
    const std::string roi = fmt::format("[{},{},40,30]", x0, y0);
    const fs::path out = d / fmt::format("roi_{}_{}", x0, y0);
    ASSERT_EQ(runCli("render --out " + out.string() + common + " --set sensor.roi_px=" + roi), 0);
    std::ifstream mf(out / "metadata.json");
    const auto j = nlohmann::json::parse(mf);
    EXPECT_EQ(j["sensor"]["cfa"], name) << roi;
    EXPECT_EQ(j["sensor"]["cfa_of_full_sensor"], "RGGB") << roi;
    EXPECT_EQ(j["libcamera_properties"]["ColorFilterArrangement"], libcameraValue) << roi;
    const cv::Mat pr = cv::imread((out / "preview.png").string());
    ASSERT_EQ(pr.cols, 40);
    const cv::Rect inner(1, 1, 38, 28);
    EXPECT_EQ(cv::norm(pr(inner), pf(cv::Rect(x0 + 1, y0 + 1, 38, 28)), cv::NORM_INF), 0.0) << roi;
    // The frame interface's camera reports the same pattern.
    const fs::path cfgFile = d / fmt::format("cam_{}_{}.yaml", x0, y0);
    std::ofstream(cfgFile) << "sensor: {cfa: RGGB, resolution_px: [96, 72], roi_px: " << roi << "}\n";
    std::string listing;
    ASSERT_EQ(runCli("cameras " + cfgFile.string(), nullptr, &listing), 0);
    EXPECT_NE(listing.find(std::string("  ") + name + "  raw S" + name), std::string::npos) << listing;
  }
}


TEST(Roi, WithDiffractionTheRegionIsStillTheCropOfTheFullFrame) {
  // Diffraction spreads light across the region's border: camsim renders a margin as wide as
  // the PSF around the region and crops it off. At f/2.8, 5 µm pixels, the kernel reaches 90 px
  // at 730 nm; the region [100, 80, 40, 30] of a 256×192 sensor gets 90 px left, right and
  // below and 80 above (the sensor's edge). Equal to the full frame's crop to FFT round-off
  // (float DFTs of other sizes: 10⁻⁵ of the band's peak); zero-padding at the region's border,
  // as before, was off by up to half the value there.
  const fs::path d = tempDir("roi_diffraction");
  const std::string common = " --set sensor.resolution_px=[256,192] --set sensor.pixel_pitch_um=5 --set render.spp=1"
                             " --set camera.diffraction=true --set sensor.enabled=false --seed 3";
  ASSERT_EQ(runCli("render --out " + (d / "full").string() + common), 0);
  ASSERT_EQ(runCli("render --out " + (d / "roi").string() + common + " --set sensor.roi_px=[100,80,40,30]"), 0);
  const ExrChannels full = readExr((d / "full" / "irradiance.exr").string());
  const ExrChannels roi = readExr((d / "roi" / "irradiance.exr").string());
  ASSERT_EQ(roi.width, 40);
  for (const auto& [name, plane] : roi.channels) {
    if (name.rfind("E.b", 0) != 0) continue;
    const std::vector<float>& f = full.channels.at(name);
    const float peak = *std::max_element(f.begin(), f.end());
    double worst = 0;
    for (int y = 0; y < 30; ++y)
      for (int x = 0; x < 40; ++x)
        worst = std::max(worst, static_cast<double>(std::abs(plane[y * 40 + x] - f[(y + 80) * 256 + (x + 100)])));
    EXPECT_LT(worst, 1e-5 * peak) << name;
  }
  std::ifstream mf(d / "roi" / "metadata.json");
  const auto j = nlohmann::json::parse(mf);
  EXPECT_EQ(j["diffraction"]["roi_margin_px"], nlohmann::json({90, 80}));
  EXPECT_EQ(j["diffraction"]["kernel_radius_px"], 90);
}


TEST(SensorPipeline, DefectMapInMetadataIsWhereTheRawFrameShowsThem) {
  // Stuck pixels at code 4000 on a dim frame: metadata's sensor.defects.stuck lists exactly the
  // pixels of raw.png that read 4000 (no other pixel comes near it).
  const fs::path d = tempDir("defects");
  ASSERT_EQ(runCli("render --out " + (d / "out").string() +
                   " --set sensor.resolution_px=[64,48] --set render.spp=1 --set sensor.exposure_time_ms=0.1"
                   " --set 'sensor.defects={stuck_fraction: 0.01, stuck_DN: 4000, hot_fraction: 0.01}'"),
            0);
  std::ifstream mf(d / "out" / "metadata.json");
  const auto j = nlohmann::json::parse(mf)["sensor"]["defects"];
  const cv::Mat raw = cv::imread((d / "out" / "raw.png").string(), cv::IMREAD_UNCHANGED);
  std::set<std::pair<int, int>> listed, seen;
  for (const auto& xy : j["stuck"]) listed.insert({xy[0].get<int>(), xy[1].get<int>()});
  for (int y = 0; y < raw.rows; ++y)
    for (int x = 0; x < raw.cols; ++x)
      if (raw.at<uint16_t>(y, x) == 4000) seen.insert({x, y});
  EXPECT_EQ(listed, seen);
  EXPECT_EQ(j["stuck_count"].get<size_t>(), listed.size());
  EXPECT_GT(listed.size(), 5u);
  EXPECT_EQ(j["hot"].size(), j["hot_count"].get<size_t>());
  bool stage = false;
  std::ifstream mf2(d / "out" / "metadata.json");
  const nlohmann::json all = nlohmann::json::parse(mf2);
  for (const auto& s : all["sensor"]["stages"]) stage |= s == "pixel_defects";
  EXPECT_TRUE(stage);
}

}  // namespace camsim
