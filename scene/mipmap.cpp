#include "scene/mipmap.h"

#include <algorithm>
#include <cmath>
#include <glm/common.hpp>
#include <glm/geometric.hpp>
#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>
#include <stdexcept>

#include "core/input_file.h"

namespace camsim {

namespace {

float srgbToLinear(float c) { return c <= 0.04045f ? c / 12.92f : std::pow((c + 0.055f) / 1.055f, 2.4f); }

// Area-weighted resampling of n samples (stride `stride` apart, `channels` each) to m ≤ n: output
// i averages input [i·n/m, (i+1)·n/m), each input weighted by its overlap.
void shrink(const float* in, int n, int m, int channels, float* out) {
  const double r = static_cast<double>(n) / m;
  for (int i = 0; i < m; ++i) {
    const double x0 = i * r, x1 = (i + 1) * r;
    double acc[3] = {0, 0, 0};
    for (int j = static_cast<int>(std::floor(x0)); j < n && j < x1; ++j) {
      const double w = std::min<double>(j + 1, x1) - std::max<double>(j, x0);
      if (w <= 0.0) continue;
      for (int c = 0; c < channels; ++c) acc[c] += w * in[static_cast<size_t>(j) * channels + c];
    }
    for (int c = 0; c < channels; ++c) out[static_cast<size_t>(i) * channels + c] = static_cast<float>(acc[c] / r);
  }
}

inline int wrap(int i, int n) {
  const int m = i % n;
  return m < 0 ? m + n : m;
}

}  // namespace

FootprintProbes::FootprintProbes(const Footprint& f, glm::dvec2 scale) {
  glm::dvec2 major = f.a, minor = f.b;
  const double la = glm::length(major * scale), lb = glm::length(minor * scale);
  if (lb > la) std::swap(major, minor);
  const double lMajor = std::max(la, lb), lMinor = std::min(la, lb);
  // As many probes as the footprint is longer than wide, so that each is about square.
  const double ratio = lMinor > 0.0 ? lMajor / lMinor : (lMajor > 0.0 ? kMaxProbes : 1.0);
  count = std::clamp(static_cast<int>(std::ceil(ratio - 1e-9)), 1, kMaxProbes);
  step = major / static_cast<double>(count);
  this->minor = minor;
  halfBox = 0.5 * (glm::abs(step) + glm::abs(minor));
}

MipMap::MipMap(int width, int height, std::vector<float> rgb) {
  if (width < 1 || height < 1 || rgb.size() != static_cast<size_t>(width) * height * 3)
    throw std::invalid_argument("MipMap: the texels do not fill the size given");
  for (float v : rgb) max_ = std::max(max_, v);
  levels_.push_back({width, height, std::move(rgb)});
  while (levels_.back().w > 1 || levels_.back().h > 1) {
    const Level& f = levels_.back();
    Level c;
    c.w = (f.w + 1) / 2;
    c.h = (f.h + 1) / 2;
    // Rows first, then columns.
    std::vector<float> rows(static_cast<size_t>(c.w) * f.h * 3);
    for (int y = 0; y < f.h; ++y) shrink(&f.rgb[static_cast<size_t>(y) * f.w * 3], f.w, c.w, 3, &rows[static_cast<size_t>(y) * c.w * 3]);
    c.rgb.resize(static_cast<size_t>(c.w) * c.h * 3);
    std::vector<float> col(static_cast<size_t>(f.h) * 3), outCol(static_cast<size_t>(c.h) * 3);
    for (int x = 0; x < c.w; ++x) {
      for (int y = 0; y < f.h; ++y)
        for (int k = 0; k < 3; ++k) col[static_cast<size_t>(y) * 3 + k] = rows[(static_cast<size_t>(y) * c.w + x) * 3 + k];
      shrink(col.data(), f.h, c.h, 3, outCol.data());
      for (int y = 0; y < c.h; ++y)
        for (int k = 0; k < 3; ++k) c.rgb[(static_cast<size_t>(y) * c.w + x) * 3 + k] = outCol[static_cast<size_t>(y) * 3 + k];
    }
    levels_.push_back(std::move(c));
  }
}

namespace {
MipMap fromMat(const cv::Mat& img, bool srgb, const std::string& what, const std::string& path);
}

MipMap MipMap::load(const std::string& path, bool srgb, const std::string& what) {
  checkInputFile(path, kMaxImageFileBytes, what);
  cv::Mat img = cv::imread(path, cv::IMREAD_COLOR | cv::IMREAD_ANYDEPTH);
  if (img.empty()) throw std::runtime_error("cannot read " + what + " '" + path + "'");
  return fromMat(img, srgb, what, path);
}

MipMap MipMap::decode(const std::string& bytes, bool srgb, const std::string& what) {
  const cv::Mat raw(1, static_cast<int>(bytes.size()), CV_8U, const_cast<char*>(bytes.data()));
  cv::Mat img = bytes.empty() ? cv::Mat() : cv::imdecode(raw, cv::IMREAD_COLOR | cv::IMREAD_ANYDEPTH);
  if (img.empty()) throw std::runtime_error("cannot decode " + what + " (" + std::to_string(bytes.size()) + " bytes)");
  return fromMat(img, srgb, what, what);
}

namespace {
MipMap fromMat(const cv::Mat& img, bool srgb, const std::string& what, const std::string& path) {
  const double scale = img.depth() == CV_16U ? 1.0 / 65535.0 : img.depth() == CV_8U ? 1.0 / 255.0 : 1.0;
  cv::Mat f;
  img.convertTo(f, CV_32FC3, scale);
  cv::Point bad;
  if (!cv::checkRange(f, true, &bad))
    throw std::runtime_error(what + " '" + path + "' has a NaN or infinite texel (first at x " + std::to_string(bad.x) +
                             ", y " + std::to_string(bad.y) + ")");
  std::vector<float> rgb(static_cast<size_t>(f.cols) * f.rows * 3);
  for (int y = 0; y < f.rows; ++y)
    for (int x = 0; x < f.cols; ++x) {
      const cv::Vec3f bgr = f.at<cv::Vec3f>(y, x);
      float* o = &rgb[(static_cast<size_t>(y) * f.cols + x) * 3];
      for (int c = 0; c < 3; ++c) {
        const float v = std::clamp(bgr[2 - c], 0.0f, 1.0f);
        o[c] = srgb ? srgbToLinear(v) : v;
      }
    }
  return MipMap(f.cols, f.rows, std::move(rgb));
}
}  // namespace

glm::vec3 MipMap::texel(int level, int x, int y) const {
  const Level& l = levels_[level];
  const float* c = &l.rgb[(static_cast<size_t>(y) * l.w + x) * 3];
  return {c[0], c[1], c[2]};
}

glm::vec3 MipMap::bilinear(int level, glm::dvec2 uv) const {
  const Level& l = levels_[level];
  // Continuous texel coordinates from the top-left corner, texel centres at i + ½.
  const double x = uv.x * l.w - 0.5, y = (1.0 - uv.y) * l.h - 0.5;
  const double fx = std::floor(x), fy = std::floor(y);
  const float tx = static_cast<float>(x - fx), ty = static_cast<float>(y - fy);
  // The floor of a coordinate far outside [0,1] stays exact in double; wrap it in 64-bit first.
  const int x0 = wrap(static_cast<int>(std::fmod(fx, static_cast<double>(l.w))), l.w);
  const int y0 = wrap(static_cast<int>(std::fmod(fy, static_cast<double>(l.h))), l.h);
  const int x1 = x0 + 1 == l.w ? 0 : x0 + 1, y1 = y0 + 1 == l.h ? 0 : y0 + 1;
  const glm::vec3 a = texel(level, x0, y0), b = texel(level, x1, y0), c = texel(level, x0, y1), d = texel(level, x1, y1);
  return (a * (1.0f - tx) + b * tx) * (1.0f - ty) + (c * (1.0f - tx) + d * tx) * ty;
}

glm::vec3 MipMap::trilinear(glm::dvec2 uv, double widthTexels) const {
  // The level whose texels are as wide as the probe (level L's texels span about 2^L of level 0's).
  const double lambda = widthTexels > 1.0 ? std::log2(widthTexels) : 0.0;
  const int top = levels() - 1;
  if (lambda >= top) return bilinear(top, uv);
  const int l0 = static_cast<int>(lambda);
  const float t = static_cast<float>(lambda - l0);
  if (t == 0.0f) return bilinear(l0, uv);
  return bilinear(l0, uv) * (1.0f - t) + bilinear(l0 + 1, uv) * t;
}

glm::vec3 MipMap::lookup(glm::dvec2 uv, const Footprint& f) const {
  if (f.empty()) return bilinear(0, uv);
  const glm::dvec2 texels(width(), height());
  const FootprintProbes p(f, texels);
  const double width = std::max(glm::length(p.step * texels), glm::length(p.minor * texels));
  glm::vec3 sum(0.0f);
  for (int i = 0; i < p.count; ++i) sum += trilinear(uv + p.step * (i - 0.5 * (p.count - 1)), width);
  return sum / static_cast<float>(p.count);
}

}  // namespace camsim
