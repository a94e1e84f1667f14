#include "sim/preview.h"
#include "sim/errors.h"

#include <algorithm>
#include <cmath>
#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>
#include <stdexcept>

namespace camsim {

namespace {

double bandAverage(double (*f)(double), double a, double b) {
  const int n = 64;
  double s = 0.0;
  for (int i = 0; i < n; ++i) s += f(a + (i + 0.5) * (b - a) / n);
  return s / n;
}

uint8_t encodeSrgb(double v) {
  v = std::clamp(v, 0.0, 1.0);
  const double e = v <= 0.0031308 ? 12.92 * v : 1.055 * std::pow(v, 1.0 / 2.4) - 0.055;
  return static_cast<uint8_t>(std::lround(e * 255.0));
}

}  // namespace

std::vector<uint8_t> previewBgr(const IrradianceImage& img, const WavelengthGrid& grid) {
  const int nb = img.bands;
  const size_t n = img.pixels();
  std::vector<double> xb(nb), yb(nb), zb(nb);
  for (int b = 0; b < nb; ++b) {
    xb[b] = bandAverage(cieX, grid.lower_nm(b), grid.upper_nm(b));
    yb[b] = bandAverage(cieY, grid.lower_nm(b), grid.upper_nm(b));
    zb[b] = bandAverage(cieZ, grid.lower_nm(b), grid.upper_nm(b));
  }
  std::vector<double> rgb(n * 3), lum(n);
  for (size_t p = 0; p < n; ++p) {
    double X = 0, Y = 0, Z = 0;
    for (int b = 0; b < nb; ++b) {
      const double e = img.E[p * nb + b];
      X += xb[b] * e;
      Y += yb[b] * e;
      Z += zb[b] * e;
    }
    double* c = &rgb[p * 3];
    if (nb == 1) {
      c[0] = c[1] = c[2] = Y;
    } else {
      // IEC 61966-2-1 XYZ → linear sRGB (D65).
      c[0] = 3.2406 * X - 1.5372 * Y - 0.4986 * Z;
      c[1] = -0.9689 * X + 1.8758 * Y + 0.0415 * Z;
      c[2] = 0.0557 * X - 0.2040 * Y + 1.0570 * Z;
      for (int k = 0; k < 3; ++k) c[k] = std::max(0.0, c[k]);
    }
    lum[p] = Y;
  }
  double logSum = 0.0;
  size_t lit = 0;
  double maxLum = 0.0;
  for (double y : lum)
    if (y > 0.0) {
      logSum += std::log(y);
      ++lit;
      maxLum = std::max(maxLum, y);
    }
  const double key = lit ? 0.18 / std::exp(logSum / lit) : 1.0;
  std::vector<double> scaled(lum);
  for (double& y : scaled) y *= key;
  std::sort(scaled.begin(), scaled.end());
  const double white = std::max(1.0, scaled.empty() ? 1.0 : scaled[static_cast<size_t>(0.995 * (scaled.size() - 1))]);
  cv::Mat out(img.height, img.width, CV_8UC3);
  for (int y = 0; y < img.height; ++y)
    for (int x = 0; x < img.width; ++x) {
      const size_t p = static_cast<size_t>(y) * img.width + x;
      const double l = lum[p] * key;
      // Extended Reinhard on luminance, colour ratios kept.
      const double mapped = l > 0.0 ? l * (1.0 + l / (white * white)) / (1.0 + l) : 0.0;
      const double s = l > 0.0 ? mapped / lum[p] : 0.0;
      cv::Vec3b& o = out.at<cv::Vec3b>(y, x);
      for (int k = 0; k < 3; ++k) o[2 - k] = encodeSrgb(rgb[p * 3 + k] * s);
    }
  return std::vector<uint8_t>(out.datastart, out.dataend);
}

void writePreviewPng(const std::string& path, const IrradianceImage& img, const WavelengthGrid& grid) {
  std::vector<uint8_t> bgr = previewBgr(img, grid);
  const cv::Mat m(img.height, img.width, CV_8UC3, bgr.data());
  if (!cv::imwrite(path, m)) throw RunError("cannot write '" + path + "'");
}

}  // namespace camsim
