#include "sim/raw_preview.h"
#include "sim/png16.h"
#include "sim/errors.h"
#include "generated/version.h"

#include <algorithm>
#include <fmt/format.h>
#include <fstream>
#include <cmath>
#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <stdexcept>
#include <vector>

namespace camsim {

int openCvBayerToBgr(Cfa c, const char** name) {
  const char* n = "";
  int code = -1;
  switch (c) {
    case Cfa::RGGB: code = cv::COLOR_BayerBG2BGR, n = "COLOR_BayerBG2BGR"; break;
    case Cfa::BGGR: code = cv::COLOR_BayerRG2BGR, n = "COLOR_BayerRG2BGR"; break;
    case Cfa::GRBG: code = cv::COLOR_BayerGB2BGR, n = "COLOR_BayerGB2BGR"; break;
    case Cfa::GBRG: code = cv::COLOR_BayerGR2BGR, n = "COLOR_BayerGR2BGR"; break;
    case Cfa::Mono: break;
  }
  if (name) *name = n;
  return code;
}

void writeRawPng(const std::string& path, const RawFrame& raw, const Sensor& sensor) {
  const Cfa cfa = sensor.frameCfa();
  const char* bayerName = "";
  openCvBayerToBgr(cfa, &bayerName);
  std::string extra = pngChunk("sBIT", std::string(1, static_cast<char>(raw.bits)));
  auto text = [&](const std::string& key, const std::string& value) { extra += pngChunk("tEXt", key + '\0' + value); };
  text("CFA", cfaName(cfa));
  text("BlackLevel", fmt::format("{:g}", sensor.desc().blackLevel_DN));
  text("WhiteLevel", fmt::format("{}", (1u << raw.bits) - 1u));
  if (cfa != Cfa::Mono) text("OpenCVBayerCode", bayerName);
  text("Software", "camsim " CAMSIM_VERSION);
  // A frame with noise: blocks of literals (sim/png16.h). One whose bytes repeat: zlib.
  std::string file = png16Literal(raw.dn.data(), raw.width, raw.height, extra);
  if (file.empty()) {
    const cv::Mat m(raw.height, raw.width, CV_16UC1, const_cast<uint16_t*>(raw.dn.data()));
    std::vector<uint8_t> png;
    if (!cv::imencode(".png", m, png)) throw RunError("cannot encode '" + path + "'");
    // The signature (8 bytes) and IHDR (25 bytes) come first; sBIT must precede IDAT.
    constexpr size_t kAfterIhdr = 8 + 25;
    if (png.size() < kAfterIhdr || std::string(png.begin() + 12, png.begin() + 16) != "IHDR")
      throw RunError("cannot write '" + path + "': unexpected PNG from the encoder");
    file.assign(png.begin(), png.begin() + kAfterIhdr);
    file += extra;
    file.append(png.begin() + kAfterIhdr, png.end());
  }
  std::ofstream f(path, std::ios::binary);
  f.write(file.data(), static_cast<std::streamsize>(file.size()));
  if (!f) throw RunError("cannot write '" + path + "'");
}

namespace {

double bandAvg(double (*f)(double), double a, double b) {
  double s = 0.0;
  for (int i = 0; i < 32; ++i) s += f(a + (i + 0.5) * (b - a) / 32);
  return s / 32;
}

// Electrons per channel for radiance with spectral shape S·D65 reaching the sensor (relative).
std::array<double, 3> response(const Sensor& s, const WavelengthGrid& g, const std::vector<double>& spectralPower) {
  std::array<double, 3> r{0, 0, 0};
  const int channels = static_cast<int>(s.electronsPerIrradiance().size());
  for (int c = 0; c < channels; ++c)
    for (int b = 0; b < g.bands(); ++b) r[c] += spectralPower[b] * s.electronsPerIrradiance()[c][b];
  return r;
}

}  // namespace

ColourRendering colourRendering(const Sensor& sensor, const WavelengthGrid& g) {
  ColourRendering cr;
  if (sensor.desc().cfa == Cfa::Mono) return cr;
  const int nb = g.bands();
  std::vector<double> d65(nb), xb(nb), yb(nb), zb(nb);
  for (int b = 0; b < nb; ++b) {
    d65[b] = bandAvg(cieD65, g.lower_nm(b), g.upper_nm(b)) * (g.upper_nm(b) - g.lower_nm(b));
    xb[b] = bandAvg(cieX, g.lower_nm(b), g.upper_nm(b));
    yb[b] = bandAvg(cieY, g.lower_nm(b), g.upper_nm(b));
    zb[b] = bandAvg(cieZ, g.lower_nm(b), g.upper_nm(b));
  }
  const std::array<double, 3> white = response(sensor, g, d65);
  for (int c = 0; c < 3; ++c) cr.whiteBalance[c] = white[c] > 0 ? white[1] / white[c] : 1.0;
  // Training reflectances: flat greys and Gaussian bumps across the visible range.
  std::vector<std::vector<double>> refl;
  for (double grey : {0.2, 0.5, 0.9}) refl.emplace_back(nb, grey);
  for (double centre = 400; centre <= 700; centre += 20)
    for (double width : {30.0, 70.0}) {
      std::vector<double> r(nb);
      for (int b = 0; b < nb; ++b) r[b] = 0.05 + 0.85 * std::exp(-0.5 * std::pow((g.centre_nm(b) - centre) / width, 2));
      refl.push_back(r);
    }
  double yWhite = 0.0;
  for (int b = 0; b < nb; ++b) yWhite += d65[b] * yb[b];
  cv::Mat A(static_cast<int>(refl.size()), 3, CV_64F), B(static_cast<int>(refl.size()), 3, CV_64F);
  const double camWhite = white[1];
  for (size_t i = 0; i < refl.size(); ++i) {
    std::vector<double> power(nb);
    for (int b = 0; b < nb; ++b) power[b] = d65[b] * refl[i][b];
    const std::array<double, 3> cam = response(sensor, g, power);
    double X = 0, Y = 0, Z = 0;
    for (int b = 0; b < nb; ++b) {
      X += power[b] * xb[b];
      Y += power[b] * yb[b];
      Z += power[b] * zb[b];
    }
    for (int c = 0; c < 3; ++c) A.at<double>(static_cast<int>(i), c) = cam[c] * cr.whiteBalance[c] / camWhite;
    // IEC 61966-2-1 XYZ → linear sRGB, with the D65 white at Y = 1.
    const double x = X / yWhite, y = Y / yWhite, z = Z / yWhite;
    B.at<double>(static_cast<int>(i), 0) = 3.2406 * x - 1.5372 * y - 0.4986 * z;
    B.at<double>(static_cast<int>(i), 1) = -0.9689 * x + 1.8758 * y + 0.0415 * z;
    B.at<double>(static_cast<int>(i), 2) = 0.0557 * x - 0.2040 * y + 1.0570 * z;
  }
  cv::Mat M;
  cv::solve(A, B, M, cv::DECOMP_SVD);  // A·M ≈ B, M is 3×3 (camera → sRGB, transposed)
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 3; ++c) cr.cameraToSrgb[r][c] = M.at<double>(c, r);
  return cr;
}

namespace {
uint8_t srgb8(double v) {
  v = std::clamp(v, 0.0, 1.0);
  const double e = v <= 0.0031308 ? 12.92 * v : 1.055 * std::pow(v, 1.0 / 2.4) - 0.055;
  return static_cast<uint8_t>(std::lround(e * 255.0));
}
// OpenCV names Bayer patterns by the second row's second and third pixels, so a sensor whose
// top-left 2×2 is R G / G B is OpenCV's "BG".
int demosaicCode(Cfa c) {
  switch (c) {
    case Cfa::RGGB: return cv::COLOR_BayerBG2RGB;
    case Cfa::BGGR: return cv::COLOR_BayerRG2RGB;
    case Cfa::GRBG: return cv::COLOR_BayerGB2RGB;
    case Cfa::GBRG: return cv::COLOR_BayerGR2RGB;
    case Cfa::Mono: break;
  }
  return -1;
}
}  // namespace

std::vector<uint8_t> rawPreviewBgr(const RawFrame& raw, const Sensor& sensor, const ColourRendering& cr) {
  const double black = sensor.desc().blackLevel_DN;
  const double range = std::max(1.0, std::ldexp(1.0, raw.bits) - 1.0 - black);
  cv::Mat lin(raw.height, raw.width, CV_32FC1);
  for (int y = 0; y < raw.height; ++y)
    for (int x = 0; x < raw.width; ++x)
      lin.at<float>(y, x) = static_cast<float>((raw.dn[static_cast<size_t>(y) * raw.width + x] - black) / range);
  cv::Mat out(raw.height, raw.width, CV_8UC3);
  if (sensor.desc().cfa == Cfa::Mono) {
    for (int y = 0; y < raw.height; ++y)
      for (int x = 0; x < raw.width; ++x) {
        const uint8_t v = srgb8(lin.at<float>(y, x));
        out.at<cv::Vec3b>(y, x) = {v, v, v};
      }
  } else {
    // OpenCV demosaics 8- and 16-bit mosaics: use 16 bits of the linear signal.
    cv::Mat m16;
    lin.convertTo(m16, CV_16UC1, 65535.0);
    cv::Mat rgb16;
    cv::cvtColor(m16, rgb16, demosaicCode(sensor.frameCfa()));  // an odd ROI origin shifts it
    for (int y = 0; y < raw.height; ++y)
      for (int x = 0; x < raw.width; ++x) {
        const cv::Vec3w v = rgb16.at<cv::Vec3w>(y, x);
        double cam[3];
        for (int c = 0; c < 3; ++c) cam[c] = v[c] / 65535.0 * cr.whiteBalance[c];
        cv::Vec3b& o = out.at<cv::Vec3b>(y, x);
        for (int k = 0; k < 3; ++k) {
          const double s = cr.cameraToSrgb[k][0] * cam[0] + cr.cameraToSrgb[k][1] * cam[1] + cr.cameraToSrgb[k][2] * cam[2];
          o[2 - k] = srgb8(s);
        }
      }
  }
  return std::vector<uint8_t>(out.datastart, out.dataend);
}

void writeRawPreview(const std::string& path, const RawFrame& raw, const Sensor& sensor, const ColourRendering& cr) {
  std::vector<uint8_t> bgr = rawPreviewBgr(raw, sensor, cr);
  const cv::Mat m(raw.height, raw.width, CV_8UC3, bgr.data());
  if (!cv::imwrite(path, m)) throw RunError("cannot write '" + path + "'");
}

}  // namespace camsim
