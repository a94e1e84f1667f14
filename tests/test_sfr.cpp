// camsim sfr: the ISO 12233 slanted-edge SFR of the configured camera. Validated on the
// diffraction-limited case against the closed-form MTF of a circular pupil times the pixel
// aperture's sinc, on the pixel aperture alone, and on a given raw frame of an ideal edge.
#include <gtest/gtest.h>
#include <sys/wait.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>
#include <sstream>

#include "sim/sfr.h"
#include "test_util.h"

namespace camsim {
namespace {

namespace fs = std::filesystem;
constexpr double kPi = 3.14159265358979323846;

double sincOf(double x) { return std::abs(x) < 1e-12 ? 1.0 : std::sin(kPi * x) / (kPi * x); }

// Written here apart from sim/sfr.cpp: the OTF of an aberration-free circular pupil
// (Goodman, Introduction to Fourier Optics, eq. 6-32), ν in cycles/m.
double pupilMtf(double nu, double lambda, double N) {
  const double s = nu * lambda * N;
  return s >= 1.0 ? 0.0 : 2.0 / kPi * (std::acos(s) - s * std::sqrt(1.0 - s * s));
}

struct Csv {
  std::vector<std::map<std::string, double>> rows;
};
Csv readCsv(const fs::path& p) {
  std::ifstream f(p);
  std::string line;
  std::getline(f, line);
  std::vector<std::string> names;
  std::stringstream hs(line);
  for (std::string n; std::getline(hs, n, ',');) names.push_back(n);
  Csv c;
  while (std::getline(f, line)) {
    std::stringstream ls(line);
    std::map<std::string, double> row;
    size_t i = 0;
    for (std::string v; std::getline(ls, v, ',') && i < names.size(); ++i) row[names[i]] = std::stod(v);
    c.rows.push_back(row);
  }
  return c;
}

SfrOptions optionsFor(const std::string& yaml, const fs::path& out) {
  SfrOptions o;
  o.outDir = out.string();
  o.threads = 2;
  o.reload = [yaml](const std::vector<Override>& extra) { return test::configFrom(yaml, extra); };
  return o;
}

}  // namespace

TEST(Sfr, DiffractionLimitedEdgeMatchesTheCircularPupilTimesThePixelAperture) {
  // A pinhole at f/8 (no geometric blur), 2 µm pixels, light of one band centred on 550 nm:
  // the PSF's MTF cuts off at p/(λN) = 0.45 cy/px, so diffraction and the pixel's sinc both
  // shape the SFR below Nyquist. The issue's bound: within 0.02 of the closed form to 0.5 cy/px
  // (measured 0.0145, from the edge spread's ±64 px window cutting the Airy tail, which lifts
  // the lowest frequencies by ~1 %). MTF50 within 2.5 %: the same window puts the measured
  // MTF50 1.6 % above the closed form's, the mean over render seeds 1–4 under either sampler
  // (Sobol points: 1.0155–1.0164; strata: 1.0097–1.0221, which let seed 1 read 0.6 %).
  const std::string yaml = R"(
render: {wavelength_min_nm: 540, wavelength_max_nm: 560, bands: 1}
camera: {model: pinhole, position_m: [0, 0, 0], look_at_m: [0, 1, 0], focal_length_mm: 10, f_number: 8, diffraction: true}
sensor: {resolution_px: [256, 256], pixel_pitch_um: 2, cfa: mono, read_noise_e: 2, full_well_e: 20000}
)";
  const fs::path d = test::tempDir("sfr", "airy");
  SfrOptions o = optionsFor(yaml, d / "out");
  o.wavelength_nm = 550;
  const double mtf50 = runSfr(test::configFrom(yaml), o);
  const Csv c = readCsv(d / "out" / "sfr.csv");
  ASSERT_GT(c.rows.size(), 50u);
  // The diffraction cutoff is 2·NA/λ: a pupil of diameter f/8 seen from the focal plane
  // subtends sin α = sin(atan(1/16)), so the working f-number is 1/(2 sin α) = 8.016.
  const double N = 1.0 / (2.0 * std::sin(std::atan(1.0 / 16.0)));
  const double th = 5.0 * kPi / 180.0;
  double worstIrr = 0.0, worstRaw = 0.0, refMtf50 = 0.0, prev = 1.0, prevF = 0.0;
  for (const auto& r : c.rows) {
    const double f = r.at("frequency_cy_per_px");
    if (f > 0.5 + 1e-9) break;
    const double expected = pupilMtf(f / 2e-6, 550e-9, N) * sincOf(f * std::cos(th)) * sincOf(f * std::sin(th));
    worstIrr = std::max(worstIrr, std::abs(r.at("sfr_irradiance") - expected));
    worstRaw = std::max(worstRaw, std::abs(r.at("sfr") - expected));
    if (refMtf50 == 0.0 && expected < 0.5) refMtf50 = prevF + (prev - 0.5) / (prev - expected) * (f - prevF);
    prev = expected, prevF = f;
  }
  EXPECT_LT(worstIrr, 0.02);
  // Through the sensor, at half the full well: shot noise (1 % per pixel) adds a noise floor
  // of ~0.01 in the SFR of 64 rows' edge spread; 0.04.
  EXPECT_LT(worstRaw, 0.04);
  EXPECT_NEAR(mtf50 / refMtf50, 1.0, 0.025);
  std::ifstream jf(d / "out" / "sfr.json");
  const auto j = nlohmann::json::parse(jf);
  EXPECT_NEAR(j["irradiance"]["edge_angle_deg"].get<double>(), -5.0, 0.05);
  EXPECT_LT(j["reference"]["max_abs_difference_to_nyquist"].get<double>(), 0.02);
  EXPECT_EQ(cv::imread((d / "out" / "sfr.png").string()).cols, 900);
}

TEST(Sfr, WithoutDiffractionTheSfrIsThePixelAperturesSinc) {
  // Fill factor 0.5: the active square's side is √0.5 px, so the SFR is
  // sinc(0.707 f cos θ)·sinc(0.707 f sin θ) — 0.81 at Nyquist, where a full pixel gives 0.64.
  const std::string yaml = R"(
render: {spp: 1024}
camera: {model: pinhole, position_m: [0, 0, 0], look_at_m: [0, 1, 0], focal_length_mm: 10, f_number: 8}
sensor: {resolution_px: [160, 160], pixel_pitch_um: 4, fill_factor: 0.5, cfa: mono}
)";
  const fs::path d = test::tempDir("sfr", "box");
  runSfr(test::configFrom(yaml), optionsFor(yaml, d / "out"));
  const Csv c = readCsv(d / "out" / "sfr.csv");
  const double th = 5.0 * kPi / 180.0, a = std::sqrt(0.5);
  double worst = 0.0;
  for (const auto& r : c.rows) {
    const double f = r.at("frequency_cy_per_px");
    if (f > 0.5 + 1e-9) break;
    worst = std::max(worst, std::abs(r.at("sfr_irradiance") - sincOf(a * f * std::cos(th)) * sincOf(a * f * std::sin(th))));
  }
  // 0.025: the sample loop measures each edge pixel's bright area with a standard error that
  // falls as 1/√spp (measured: the worst frequency 0.029 off at 256 spp, 0.015–0.019 at 1024);
  // pixels away from the edge are exact.
  EXPECT_LT(worst, 0.025);
}

TEST(Sfr, AGivenRawFrameOfAnIdealEdgeGivesThePixelsSinc) {
  // A raw frame made here: a 7° edge through the centre, each pixel's value its bright area
  // fraction (64×64 sub-samples) scaled to 40–1640 DN over a 64 DN black level. Its SFR is a
  // full pixel's sinc(f cos θ)·sinc(f sin θ); 0.01 (the sub-samples quantise the area to 1/4096).
  const int W = 160, H = 160;
  const double th = 7.0 * kPi / 180.0;
  cv::Mat m(H, W, CV_16UC1);
  for (int y = 0; y < H; ++y)
    for (int x = 0; x < W; ++x) {
      int bright = 0;
      for (int j = 0; j < 64; ++j)
        for (int i = 0; i < 64; ++i) {
          const double u = x - 0.5 + (i + 0.5) / 64 - 80.0, v = y - 0.5 + (j + 0.5) / 64 - 80.0;
          bright += u * std::cos(th) - v * std::sin(th) > 0.0;
        }
      m.at<uint16_t>(y, x) = static_cast<uint16_t>(std::lround(64 + 40 + 1600.0 * bright / 4096.0));
    }
  const fs::path d = test::tempDir("sfr", "raw");
  ASSERT_TRUE(cv::imwrite((d / "edge.png").string(), m));
  const std::string yaml = "sensor: {resolution_px: [160, 160], cfa: mono, black_level_DN: 64, adc_bits: 12}\n";
  SfrOptions o = optionsFor(yaml, d / "out");
  o.rawPath = (d / "edge.png").string();
  runSfr(test::configFrom(yaml), o);
  const Csv c = readCsv(d / "out" / "sfr.csv");
  double worst = 0.0;
  for (const auto& r : c.rows) {
    const double f = r.at("frequency_cy_per_px");
    if (f > 0.5 + 1e-9) break;
    worst = std::max(worst, std::abs(r.at("sfr") - sincOf(f * std::cos(th)) * sincOf(f * std::sin(th))));
  }
  EXPECT_LT(worst, 0.01);
  std::ifstream jf(d / "out" / "sfr.json");
  EXPECT_NEAR(std::abs(nlohmann::json::parse(jf)["raw"]["edge_angle_deg"].get<double>()), 7.0, 0.05);
}

TEST(Sfr, BadRawFramesAreRefusedNamingTheFileAndWriteNothing) {
  const fs::path d = test::tempDir("sfr", "bad");
  cv::imwrite((d / "small.png").string(), cv::Mat(40, 30, CV_16UC1, cv::Scalar(100)));
  cv::imwrite((d / "flat.png").string(), cv::Mat(48, 64, CV_16UC1, cv::Scalar(100)));
  std::ofstream(d / "cfg.yaml") << "sensor: {resolution_px: [64, 48], cfa: mono}\n";
  const auto run = [&](const std::string& raw, const std::string& out) {
    const std::string cmd = std::string(CAMSIM_EXE) + " sfr " + (d / "cfg.yaml").string() + " --raw " + (d / raw).string() +
                            " --out " + (d / out).string() + " >/dev/null 2>" + (d / "err").string();
    const int status = std::system(cmd.c_str());
    std::ifstream e(d / "err");
    return std::pair{WEXITSTATUS(status), std::string((std::istreambuf_iterator<char>(e)), std::istreambuf_iterator<char>())};
  };
  const auto [code1, err1] = run("small.png", "o1");
  EXPECT_EQ(code1, 2);
  EXPECT_NE(err1.find("small.png: the frame is 30×40 px but the config's sensor gives 64×48"), std::string::npos) << err1;
  EXPECT_FALSE(fs::exists(d / "o1"));
  const auto [code2, err2] = run("flat.png", "o2");
  EXPECT_EQ(code2, 2);
  EXPECT_NE(err2.find("flat.png: "), std::string::npos) << err2;
  EXPECT_FALSE(fs::exists(d / "o2"));
  const auto [code3, err3] = run("missing.png", "o3");
  EXPECT_EQ(code3, 2);
  EXPECT_NE(err3.find("missing.png"), std::string::npos) << err3;
  EXPECT_FALSE(fs::exists(d / "o3"));
}

}  // namespace camsim
