// The raw frame as other tools read it: raw.dng through Debian's dcraw and LibRaw (the exact
// mosaic, the CFA phase, black and white levels, white balance, EXIF exposure and ISO speed, a
// colour-correct development), raw.png's sBIT and tEXt chunks, and the OpenCV Bayer code that
// demosaics each pattern.
#include <gtest/gtest.h>
#include <fmt/format.h>
#include <zlib.h>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <functional>
#include <map>
#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <regex>
#include <string>

#include "sim/pipeline.h"
#include "sim/png16.h"
#include "sim/raw_preview.h"
#include "test_util.h"

namespace camsim {
namespace {

namespace fs = std::filesystem;

// Runs a shell command; returns its exit status and what it wrote to stdout (stderr with 2>&1).
std::pair<int, std::string> run(const std::string& cmd) {
  std::string out;
  FILE* p = ::popen(cmd.c_str(), "r");
  if (!p) return {-1, ""};
  char buf[4096];
  size_t n;
  while ((n = std::fread(buf, 1, sizeof buf, p)) > 0) out.append(buf, n);
  return {::pclose(p), out};
}

// The ColorChecker filling the view (as in Targets.ARenderedColourChartThroughTheSensorAndPreview
// KeepsItsColours), through a Bayer sensor with a black level, written as raw.png and raw.dng.
const std::string kChart = std::string(test::kColourChartScene) + "output: {dng: true, irradiance_exr: false}\n";

// Renders kChart (with overrides) once per set of overrides into a temporary folder.
fs::path renderChart(const std::string& name, const std::vector<Override>& overrides = {}) {
  const fs::path d = test::tempDir("raw", name);
  RunOptions opts;
  opts.outDir = (d / "out").string();
  opts.threads = 2;
  runRender(test::configFrom(kChart, overrides), opts);
  return d / "out";
}

cv::Mat readRawPng(const fs::path& dir) { return cv::imread((dir / "raw.png").string(), cv::IMREAD_UNCHANGED); }

// dcraw -D -4: the mosaic as stored, no black subtraction, no scaling (a 16-bit PGM).
cv::Mat dcrawMosaic(const fs::path& dng, const fs::path& pgm) {
  const auto [status, out] = run("dcraw -D -4 -c '" + dng.string() + "' > '" + pgm.string() + "' 2>&1");
  EXPECT_EQ(status, 0) << out;
  return cv::imread(pgm.string(), cv::IMREAD_UNCHANGED);
}

double maxAbsDiff(const cv::Mat& a, const cv::Mat& b) {
  cv::Mat d;
  cv::absdiff(a, b, d);
  double mx = 0.0;
  cv::minMaxLoc(d, nullptr, &mx);
  return mx;
}

// Chunks of a PNG file, in order: type and data, CRCs checked with zlib.
std::vector<std::pair<std::string, std::string>> pngChunks(const fs::path& p) {
  const std::string s = test::slurp(p);
  std::vector<std::pair<std::string, std::string>> chunks;
  EXPECT_EQ(s.substr(0, 8), std::string("\x89PNG\r\n\x1a\n", 8));
  for (size_t at = 8; at + 12 <= s.size();) {
    uint32_t len = 0;
    for (int i = 0; i < 4; ++i) len = (len << 8) | static_cast<uint8_t>(s[at + i]);
    const std::string body = s.substr(at + 4, 4 + len);
    uint32_t crc = 0;
    for (int i = 0; i < 4; ++i) crc = (crc << 8) | static_cast<uint8_t>(s[at + 8 + len + i]);
    EXPECT_EQ(crc, crc32(0L, reinterpret_cast<const Bytef*>(body.data()), static_cast<uInt>(body.size()))) << body.substr(0, 4);
    chunks.emplace_back(body.substr(0, 4), body.substr(4));
    at += 12 + len;
  }
  return chunks;
}

}  // namespace

TEST(RawFiles, DcrawAndLibRawReadTheDngsExactMosaicAndItsTags) {
  // A region of interest at an odd column: the full array is RGGB, the frame starts on a green
  // pixel, so the DNG's pattern (as seen from its first pixel) is GRBG. dcraw -D -4 and LibRaw's
  // unprocessed_raw must return the raw frame's DN exactly, and both must read the pattern,
  // the black and white levels, the white balance, the exposure time and the ISO speed.
  const fs::path o = renderChart("roi", {parseOverride("sensor.roi_px=[1, 0, 240, 160]"),
                                          parseOverride("sensor.resolution_px=[242, 160]"),
                                          parseOverride("sensor.analogue_gain=2")});
  const cv::Mat raw = readRawPng(o);
  ASSERT_EQ(raw.type(), CV_16UC1);
  const nlohmann::json meta = nlohmann::json::parse(test::slurp(o / "metadata.json"));
  EXPECT_EQ(meta["libcamera_properties"]["ColorFilterArrangement_name"], "GRBG");

  const cv::Mat mosaic = dcrawMosaic(o / "raw.dng", o.parent_path() / "mosaic.pgm");
  ASSERT_EQ(mosaic.size(), raw.size());
  ASSERT_EQ(mosaic.type(), CV_16UC1);
  EXPECT_EQ(maxAbsDiff(mosaic, raw), 0.0);

  fs::copy_file(o / "raw.dng", o.parent_path() / "libraw.dng");
  const auto [st, so] = run("cd '" + o.parent_path().string() + "' && unprocessed_raw -q libraw.dng 2>&1");
  ASSERT_EQ(st, 0) << so;
  const cv::Mat lr = cv::imread((o.parent_path() / "libraw.dng.pgm").string(), cv::IMREAD_UNCHANGED);
  ASSERT_EQ(lr.size(), raw.size());
  EXPECT_EQ(maxAbsDiff(lr, raw), 0.0);

  const auto [s1, id] = run("raw-identify -v '" + (o / "raw.dng").string() + "' 2>&1");
  ASSERT_EQ(s1, 0) << id;
  EXPECT_NE(id.find("Filter pattern: GRBGGRBGGRBGGRBG"), std::string::npos) << id;
  EXPECT_NE(id.find("DNG Version: 1.4.0.0"), std::string::npos) << id;
  EXPECT_NE(id.find("Shutter: 1/100.0"), std::string::npos) << id;  // 10 ms
  EXPECT_NE(id.find("black: 64"), std::string::npos) << id;
  EXPECT_NE(id.find("DNG Illuminant 1: D65"), std::string::npos) << id;
  EXPECT_NE(id.find("Camera: camsim generic"), std::string::npos) << id;
  const long iso = std::lround(meta["dng"]["iso_saturation_speed"].get<double>());
  EXPECT_NE(id.find(fmt::format("ISO speed: {}\n", iso)), std::string::npos) << id;

  // dcraw's verbose development states the levels and the multipliers it takes from AsShotNeutral.
  const auto [s2, dv] = run("dcraw -v -w -c '" + (o / "raw.dng").string() + "' 2>&1 >/dev/null");
  ASSERT_EQ(s2, 0) << dv;
  std::smatch m;
  ASSERT_TRUE(std::regex_search(dv, m, std::regex(R"(darkness (\d+), saturation (\d+), and\s+multipliers ([\d.]+) ([\d.]+) ([\d.]+))"))) << dv;
  EXPECT_EQ(m[1], "64");
  EXPECT_EQ(m[2], "4095");
  const auto& wb = meta["sensor"]["white_balance_gains"];
  for (int c = 0; c < 3; ++c) EXPECT_NEAR(std::stod(m[3 + c]), wb[c].get<double>(), 1e-5) << c;  // dcraw prints 6 digits
}

TEST(RawFiles, AMonochromeDngReadsBackExactly) {
  const fs::path o = renderChart("mono", {parseOverride("sensor.cfa=mono")});
  const cv::Mat mosaic = dcrawMosaic(o / "raw.dng", o.parent_path() / "mono.pgm");
  ASSERT_EQ(mosaic.size(), cv::Size(240, 160));
  EXPECT_EQ(maxAbsDiff(mosaic, readRawPng(o)), 0.0);
  const auto [s, id] = run("dcraw -i -v '" + (o / "raw.dng").string() + "' 2>&1");
  ASSERT_EQ(s, 0) << id;
  EXPECT_NE(id.find("Raw colors: 1"), std::string::npos) << id;
}

TEST(RawFiles, DcrawDevelopsTheDngsColourChartInColour) {
  // dcraw's own pipeline on raw.dng: black and white levels, AsShotNeutral (-w), AHD
  // demosaicing, ColorMatrix1 to linear sRGB (-o 1), no gamma, no auto-brightening (-4), a
  // 16-bit TIFF. The patches' centres against Ohta's reflectances under D65 (as the preview's
  // test does): dcraw derives its camera → sRGB matrix from ColorMatrix1 with rows normalised
  // so that white stays white (measured: mean 3.38, against the fit's analytic 3.39 and the
  // preview's 3.60); bound: mean < 4.0 as for preview.png, each patch < 12, and the greys within
  // 4 of their own colour (white 9.5 lands at 3.3 with C*ab 4.2; the preview's matrix, which
  // maps camera white to (1.017, 0.988, 1.018), leaves it below C*ab 3).
  const fs::path o = renderChart("develop");
  const fs::path tif = o.parent_path() / "developed.tiff";
  const auto [s, out] = run("dcraw -w -o 1 -4 -T -c '" + (o / "raw.dng").string() + "' > '" + tif.string() + "'");
  ASSERT_EQ(s, 0) << out;
  const cv::Mat img = cv::imread(tif.string(), cv::IMREAD_UNCHANGED);
  ASSERT_EQ(img.type(), CV_16UC3);
  ASSERT_EQ(img.size(), cv::Size(240, 160));
  const test::ChartScore sc = test::scoreColourChart([&](int x, int y) {
    const cv::Vec3w v = img.at<cv::Vec3w>(y, x);
    return std::array<double, 3>{v[2] / 65535.0, v[1] / 65535.0, v[0] / 65535.0};
  });
  for (int p = 0; p < 24; ++p) {
    EXPECT_LT(sc.deltaE[p], 12.0) << chart::kColorCheckerOhta[p].name;
    if (p >= 18) {
      EXPECT_LT(sc.deltaE[p], 4.0) << chart::kColorCheckerOhta[p].name;
    }
  }
  std::printf("[ colour  ] dcraw-developed chart: mean ΔE*ab %.2f (exposure factor %.3f)\n", sc.mean, sc.exposure);
  EXPECT_LT(sc.mean, 4.0);
  EXPECT_NEAR(sc.exposure, 1.0, 0.3);  // dcraw keeps the exposure: white lands near its level
}

TEST(RawFiles, TheDngsIsoSpeedIsTheSaturationSpeedOfIso12232) {
  // ISO 12232:2006 saturation-based speed S = 78/H_sat, H_sat the focal-plane exposure (lx·s)
  // that fills the pixel: here a mono sensor with a QE of 0.5 over 380–730 nm (no IR-cut), 3.45 µm pixels,
  // fill factor 1, a full well of 8000 e⁻ below the ADC's top code. Independently: photons per
  // lx·s of D65 = ∫D65·λ/(hc)dλ / (683·∫D65·ȳ dλ) per m², 1 nm steps over the grid's 380–730 nm.
  const fs::path o = renderChart("iso", {parseOverride("sensor.cfa=mono"), parseOverride("sensor.qe={tabulated: [[380, 0.5], [730, 0.5]]}"),
                                          parseOverride("sensor.ir_cut=1"), parseOverride("sensor.full_well_e=8000"),
                                          parseOverride("sensor.system_gain_DN_per_e=0.4")});
  const nlohmann::json meta = nlohmann::json::parse(test::slurp(o / "metadata.json"));
  const double h = 6.62607015e-34, c = 299792458.0;
  double photons = 0.0, lumens = 0.0;
  for (double nm = 380.5; nm < 730; nm += 1.0) {
    photons += cieD65(nm) * nm * 1e-9 / (h * c);
    lumens += 683.0 * cieD65(nm) * cieY(nm);
  }
  const double perLuxSecond = photons / lumens * 0.5 * 3.45e-6 * 3.45e-6;
  const double expected = 78.0 * perLuxSecond / 8000.0;
  const double written = meta["dng"]["iso_saturation_speed"].get<double>();
  std::printf("[ iso     ] saturation speed %.2f (expected %.2f)\n", written, expected);
  // D65 and λ taken as band means over 21.9 nm bands against the 1 nm sums: 6.8e-4 measured.
  EXPECT_NEAR(written / expected, 1.0, 1e-3);
  const auto [s, id] = run("dcraw -i -v '" + (o / "raw.dng").string() + "' 2>&1");
  EXPECT_NE(id.find(fmt::format("ISO speed: {}\n", std::lround(written))), std::string::npos) << id;
}

TEST(RawFiles, RawPngNamesItsBitsPatternLevelsAndTheOpenCvCodeThatDemosaicsIt) {
  const fs::path o = renderChart("png");
  std::map<std::string, std::string> text;
  std::string sbit;
  bool sawIdat = false, sbitBeforeIdat = false;
  for (const auto& [type, data] : pngChunks(o / "raw.png")) {
    if (type == "IDAT") sawIdat = true;
    if (type == "sBIT") sbit = data, sbitBeforeIdat = !sawIdat;
    if (type == "tEXt") text[data.substr(0, data.find('\0'))] = data.substr(data.find('\0') + 1);
  }
  ASSERT_EQ(sbit.size(), 1u);  // greyscale: one byte (PNG §11.3.4.2)
  EXPECT_EQ(static_cast<int>(sbit[0]), 12);
  EXPECT_TRUE(sbitBeforeIdat);
  EXPECT_EQ(text["CFA"], "RGGB");
  EXPECT_EQ(text["BlackLevel"], "64");
  EXPECT_EQ(text["WhiteLevel"], "4095");
  EXPECT_EQ(text["OpenCVBayerCode"], "COLOR_BayerBG2BGR");

  // The code named demosaics correctly: on the red patch (index 14) red exceeds blue, on the
  // blue patch (12) blue exceeds red; the "obvious" COLOR_BayerRG2BGR swaps them.
  const cv::Mat raw = readRawPng(o);
  auto patchMean = [&](int code, int p) {
    cv::Mat bgr;
    cv::cvtColor(raw, bgr, code);
    const int r = p / 6, c = p % 6;
    return cv::mean(bgr(cv::Rect((4 * c + 1) * 10, (4 * r + 1) * 10, 20, 20)));
  };
  const int good = openCvBayerToBgr(Cfa::RGGB);
  ASSERT_EQ(good, cv::COLOR_BayerBG2BGR);
  const cv::Scalar red = patchMean(good, 14), blue = patchMean(good, 12);
  EXPECT_GT(red[2], 2.0 * red[0]) << chart::kColorCheckerOhta[14].name;
  EXPECT_GT(blue[0], 2.0 * blue[2]) << chart::kColorCheckerOhta[12].name;
  const cv::Scalar swapped = patchMean(cv::COLOR_BayerRG2BGR, 14);
  EXPECT_LT(swapped[2], swapped[0]);
  // Each of the four patterns seen from a shifted first pixel names its own code.
  for (auto [cfa, name] : {std::pair{Cfa::BGGR, "COLOR_BayerRG2BGR"}, {Cfa::GRBG, "COLOR_BayerGB2BGR"}, {Cfa::GBRG, "COLOR_BayerGR2BGR"}}) {
    const char* n = "";
    openCvBayerToBgr(cfa, &n);
    EXPECT_STREQ(n, name);
  }
}

}  // namespace camsim

namespace camsim {

// raw.png's encoder (sim/png16.h) against two decoders it shares no code with: OpenCV's
// (libpng) gives back every value, and Python's zlib (via the PNG's own chunks, checked by
// their CRC) gives back the filtered rows, for frames of shot noise over one to several deflate
// blocks, a saturated half (runs), odd sizes, the whole 16-bit range, and frames of repeats
// that go to zlib instead.
TEST(RawFiles, RawPngsLiteralEncoderGivesBackEveryValueAndLeavesRepeatsToZlib) {
  const fs::path d = test::tempDir("png16", "literal");
  struct Case {
    const char* name;
    int w, h;
    std::function<uint16_t(int, int, uint64_t)> value;  // x, y, a hash of the pixel
    bool literal;                                       // encoded here, not by zlib
  };
  auto hash = [](uint64_t k) {
    k = (k ^ (k >> 30)) * 0xbf58476d1ce4e5b9ull;
    k = (k ^ (k >> 27)) * 0x94d049bb133111ebull;
    return k ^ (k >> 31);
  };
  const std::vector<Case> cases = {
      {"shot noise, 12 bits", 320, 240, [](int x, int, uint64_t r) { return static_cast<uint16_t>(std::min<uint64_t>(4095, 800 + 3 * x + r % 200)); }, true},
      {"half saturated (runs)", 320, 240, [](int x, int, uint64_t r) { return static_cast<uint16_t>(x < 160 ? 900 + r % 300 : 4095); }, true},
      {"three blocks, odd width", 701, 299, [](int, int y, uint64_t r) { return static_cast<uint16_t>(y * 100 + r % 997); }, true},
      {"the whole 16-bit range", 256, 256, [](int, int, uint64_t r) { return static_cast<uint16_t>(r); }, true},
      {"one pixel", 1, 1, [](int, int, uint64_t r) { return static_cast<uint16_t>(r); }, true},
      {"a flat frame", 64, 48, [](int, int, uint64_t) { return uint16_t{1234}; }, false},
      {"a ramp (sub-filtered, one byte value)", 256, 256, [](int x, int y, uint64_t) { return static_cast<uint16_t>(y * 256 + x); }, false},
  };
  for (const Case& c : cases) {
    SCOPED_TRACE(c.name);
    std::vector<uint16_t> px(static_cast<size_t>(c.w) * c.h);
    for (int y = 0; y < c.h; ++y)
      for (int x = 0; x < c.w; ++x) px[static_cast<size_t>(y) * c.w + x] = c.value(x, y, hash(static_cast<uint64_t>(y) * c.w + x));
    const std::string chunks = pngChunk("tEXt", std::string("Software\0test", 13));
    const std::string png = png16Literal(px.data(), c.w, c.h, chunks);
    ASSERT_EQ(!png.empty(), c.literal);
    if (png.empty()) continue;
    // Within 10 % of zlib's size (OpenCV's encoder) on the same pixels.
    std::vector<uint8_t> z;
    ASSERT_TRUE(cv::imencode(".png", cv::Mat(c.h, c.w, CV_16UC1, px.data()), z));
    EXPECT_LT(static_cast<double>(png.size()), 1.1 * static_cast<double>(z.size() + chunks.size()) + 64) << z.size();
    const fs::path file = d / "f.png";
    {
      std::ofstream(file, std::ios::binary) << png;
    }
    const cv::Mat back = cv::imread(file.string(), cv::IMREAD_UNCHANGED);
    ASSERT_EQ(back.type(), CV_16UC1);
    ASSERT_EQ(back.cols, c.w);
    ASSERT_EQ(back.rows, c.h);
    size_t wrong = 0;
    for (int y = 0; y < c.h; ++y)
      for (int x = 0; x < c.w; ++x) wrong += back.at<uint16_t>(y, x) != px[static_cast<size_t>(y) * c.w + x];
    EXPECT_EQ(wrong, 0u);
    // Python's zlib, on the IDAT data: the rows come back whole, each led by a filter type ≤ 2.
    const auto [rc, out] = run(fmt::format(
        "python3 -c \"import zlib,struct,sys\nd=open('{}','rb').read(); p=8; z=b''; t=[]\n"
        "while p<len(d):\n n,=struct.unpack('>I',d[p:p+4]); k=d[p+4:p+8]; assert zlib.crc32(d[p+4:p+8+n])==struct.unpack('>I',d[p+8+n:p+12+n])[0]; t.append(k.decode())\n"
        " z+=d[p+8:p+8+n] if k==b'IDAT' else b''; p+=12+n\n"
        "r=zlib.decompress(z); w={}; print(len(r)==(2*w+1)*{}, all(r[i*(2*w+1)]<=2 for i in range({})), ','.join(dict.fromkeys(t)))\"",
        file.string(), c.w, c.h, c.h));
    EXPECT_EQ(rc, 0) << out;
    EXPECT_EQ(out, "True True IHDR,tEXt,IDAT,IEND\n");
  }
}

}  // namespace camsim
