#include "sim/plot.h"
#include "sim/errors.h"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <stdexcept>

namespace camsim {

namespace {

constexpr int kWidth = 900, kHeight = 600;
constexpr int kLeft = 95, kRight = 30, kTop = 50, kBottom = 70;

cv::Scalar bgr(unsigned rgb) { return cv::Scalar(rgb & 0xff, (rgb >> 8) & 0xff, (rgb >> 16) & 0xff); }

struct Axis {
  double lo = 0, hi = 1;
  bool log = false;
  double map(double v) const { return ((log ? std::log10(v) : v) - lo) / (hi - lo); }
};

// Ticks at 1, 2 or 5 times a power of ten, about `target` of them; decades on a log axis.
std::vector<double> ticks(const Axis& a, int target) {
  std::vector<double> t;
  if (a.log) {
    const int step = std::max(1, static_cast<int>(std::ceil((a.hi - a.lo) / target)));
    const bool few = a.hi - a.lo < 3;  // a short log axis also gets ticks at 2 and 5 per decade
    for (int e = static_cast<int>(std::floor(a.lo)); e <= std::ceil(a.hi); e += step)
      for (int k = 0; k < (few ? 3 : 1); ++k) {
        const double v = (k == 0 ? 1.0 : k == 1 ? 2.0 : 5.0) * std::pow(10.0, e), lv = std::log10(v);
        if (lv >= a.lo && lv <= a.hi) t.push_back(v);
      }
    return t;
  }
  const double raw = (a.hi - a.lo) / target, mag = std::pow(10.0, std::floor(std::log10(raw)));
  const double unit = raw / mag < 1.5 ? mag : raw / mag < 3.5 ? 2 * mag : raw / mag < 7.5 ? 5 * mag : 10 * mag;
  for (double v = std::ceil(a.lo / unit) * unit; v <= a.hi + 1e-9 * unit; v += unit) t.push_back(std::abs(v) < 1e-12 * unit ? 0 : v);
  return t;
}

std::string tickLabel(double v, bool log) {
  if (log) {
    const int e = static_cast<int>(std::floor(std::log10(v) + 1e-9));
    const long m = std::lround(v / std::pow(10.0, e));
    if (e >= -2 && e <= 4) return fmt::format("{:g}", m * std::pow(10.0, e));
    return m == 1 ? fmt::format("1e{}", e) : fmt::format("{}e{}", m, e);
  }
  const double a = std::abs(v);
  if (a != 0 && (a >= 1e5 || a < 1e-2)) return fmt::format("{:.0e}", v);
  return fmt::format("{:g}", v);
}

Axis fitAxis(const std::vector<PlotSeries>& s, bool useX, bool log, bool bars) {
  double lo = std::numeric_limits<double>::infinity(), hi = -lo;
  for (const auto& ser : s)
    for (double v : useX ? ser.x : ser.y) {
      if (!std::isfinite(v) || (log && v <= 0)) continue;
      const double u = log ? std::log10(v) : v;
      lo = std::min(lo, u);
      hi = std::max(hi, u);
    }
  if (!std::isfinite(lo)) lo = 0, hi = 1;
  if (bars && !log && !useX) lo = std::min(lo, 0.0);
  if (hi - lo < 1e-12 * std::max(1.0, std::abs(hi))) lo -= 0.5, hi += 0.5;
  const double pad = 0.04 * (hi - lo);
  Axis a;
  a.log = log;
  a.lo = (bars && !useX && !log && lo == 0) ? 0 : lo - pad;
  a.hi = hi + pad;
  return a;
}

}  // namespace

void writePlotPng(const std::string& path, const PlotSpec& spec) {
  cv::Mat img(kHeight, kWidth, CV_8UC3, cv::Scalar(255, 255, 255));
  bool bars = false;
  for (const auto& s : spec.series) bars = bars || s.style == PlotSeries::Style::Bars;
  const Axis ax = fitAxis(spec.series, true, spec.logX, bars), ay = fitAxis(spec.series, false, spec.logY, bars);
  const int pw = kWidth - kLeft - kRight, ph = kHeight - kTop - kBottom;
  auto px = [&](double x) { return kLeft + static_cast<int>(std::lround(ax.map(x) * pw)); };
  auto py = [&](double y) { return kTop + ph - static_cast<int>(std::lround(ay.map(y) * ph)); };
  const auto font = cv::FONT_HERSHEY_SIMPLEX;
  const cv::Scalar grid(225, 225, 225), ink(40, 40, 40);
  for (double t : ticks(ax, 8)) {
    const int x = px(t);
    cv::line(img, {x, kTop}, {x, kTop + ph}, grid, 1);
    const std::string l = tickLabel(t, ax.log);
    int base = 0;
    const cv::Size sz = cv::getTextSize(l, font, 0.45, 1, &base);
    cv::putText(img, l, {x - sz.width / 2, kTop + ph + 20}, font, 0.45, ink, 1, cv::LINE_AA);
  }
  for (double t : ticks(ay, 7)) {
    const int y = py(t);
    cv::line(img, {kLeft, y}, {kLeft + pw, y}, grid, 1);
    const std::string l = tickLabel(t, ay.log);
    int base = 0;
    const cv::Size sz = cv::getTextSize(l, font, 0.45, 1, &base);
    cv::putText(img, l, {kLeft - 8 - sz.width, y + 5}, font, 0.45, ink, 1, cv::LINE_AA);
  }
  cv::rectangle(img, {kLeft, kTop}, {kLeft + pw, kTop + ph}, ink, 1);
  const cv::Rect clip(kLeft, kTop, pw + 1, ph + 1);
  cv::Mat area = img(clip);
  const cv::Point off(-kLeft, -kTop);
  for (const auto& s : spec.series) {
    const cv::Scalar c = bgr(s.rgb);
    std::vector<cv::Point> pts;
    for (size_t i = 0; i < s.x.size() && i < s.y.size(); ++i) {
      const double x = s.x[i], y = s.y[i];
      if (!std::isfinite(x) || !std::isfinite(y) || (ax.log && x <= 0) || (ay.log && y <= 0)) continue;
      pts.push_back(cv::Point(px(x), py(y)) + off);
    }
    if (s.style == PlotSeries::Style::Line && pts.size() > 1) {
      cv::polylines(area, pts, false, c, 2, cv::LINE_AA);
    } else if (s.style == PlotSeries::Style::Markers) {
      for (const auto& p : pts) cv::circle(area, p, 3, c, cv::FILLED, cv::LINE_AA);
    } else if (s.style == PlotSeries::Style::Bars && !pts.empty()) {
      const double w = pts.size() > 1 ? std::max(1.0, 0.9 * (pts.back().x - pts.front().x) / (pts.size() - 1)) : 4.0;
      const int baseY = ay.log ? ph : py(std::max(ay.lo, 0.0)) - kTop;
      for (const auto& p : pts)
        cv::rectangle(area, cv::Point(static_cast<int>(p.x - w / 2), p.y), cv::Point(static_cast<int>(p.x + w / 2), baseY), c,
                      cv::FILLED);
    }
  }
  cv::putText(img, spec.title, {kLeft, 32}, font, 0.7, ink, 2, cv::LINE_AA);
  {
    int base = 0;
    const cv::Size sz = cv::getTextSize(spec.xLabel, font, 0.55, 1, &base);
    cv::putText(img, spec.xLabel, {kLeft + pw / 2 - sz.width / 2, kHeight - 22}, font, 0.55, ink, 1, cv::LINE_AA);
  }
  {
    // The y label, written sideways.
    int base = 0;
    const cv::Size sz = cv::getTextSize(spec.yLabel, font, 0.55, 1, &base);
    cv::Mat lab(sz.height + base + 6, sz.width + 6, CV_8UC3, cv::Scalar(255, 255, 255));
    cv::putText(lab, spec.yLabel, {3, sz.height + 2}, font, 0.55, ink, 1, cv::LINE_AA);
    cv::Mat rot;
    cv::rotate(lab, rot, cv::ROTATE_90_COUNTERCLOCKWISE);
    const int y0 = std::max(0, kTop + ph / 2 - rot.rows / 2);
    if (y0 + rot.rows <= kHeight && rot.cols + 8 <= kLeft) rot.copyTo(img(cv::Rect(8, y0, rot.cols, rot.rows)));
  }
  int ly = kTop + 20;
  for (const auto& s : spec.series) {
    if (s.label.empty()) continue;
    const cv::Scalar c = bgr(s.rgb);
    if (s.style == PlotSeries::Style::Line) cv::line(img, {kLeft + 12, ly - 5}, {kLeft + 36, ly - 5}, c, 2, cv::LINE_AA);
    else cv::circle(img, {kLeft + 24, ly - 5}, 4, c, cv::FILLED, cv::LINE_AA);
    cv::putText(img, s.label, {kLeft + 44, ly}, font, 0.5, ink, 1, cv::LINE_AA);
    ly += 22;
  }
  if (!cv::imwrite(path, img)) throw RunError("cannot write " + path);
}

}  // namespace camsim
