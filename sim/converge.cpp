#include "sim/converge.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <fmt/format.h>
#include <fstream>
#include <nlohmann/json.hpp>
#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "generated/version.h"
#include "core/photometry.h"
#include "sim/exr_io.h"
#include "sim/frame.h"
#include "sim/finite_json.h"
#include "sim/output_dir.h"
#include "sim/errors.h"

namespace camsim {

using nlohmann::json;

int defaultReferenceSpp(int maxSpp) { return std::max(256, 4 * maxSpp); }

namespace {

// Least-squares line through (x, y): returns slope and intercept.
std::pair<double, double> fitLine(const std::vector<double>& x, const std::vector<double>& y) {
  const double n = static_cast<double>(x.size());
  double sx = 0, sy = 0, sxx = 0, sxy = 0;
  for (size_t i = 0; i < x.size(); ++i) {
    sx += x[i];
    sy += y[i];
    sxx += x[i] * x[i];
    sxy += x[i] * y[i];
  }
  const double d = n * sxx - sx * sx;
  if (!(std::abs(d) > 0.0)) return {0.0, sy / std::max(1.0, n)};
  const double a = (n * sxy - sx * sy) / d;
  return {a, (sy - a * sx) / n};
}

// A log-log plot of relative RMSE against wall time, with the ideal −½ slope through the first
// point, drawn with OpenCV: labelled axes, decades gridded.
void plotConvergence(const std::string& path, const std::vector<ConvergeRow>& rows) {
  const int W = 800, H = 560, left = 90, right = 30, top = 40, bottom = 70;
  cv::Mat img(H, W, CV_8UC3, cv::Scalar(255, 255, 255));
  std::vector<double> lx, ly;
  for (const auto& r : rows)
    if (r.seconds > 0 && r.relativeRmse > 0) {
      lx.push_back(std::log10(r.seconds));
      ly.push_back(std::log10(r.relativeRmse));
    }
  if (lx.empty()) {
    cv::imwrite(path, img);
    return;
  }
  const double x0 = std::floor(*std::min_element(lx.begin(), lx.end())), x1 = std::ceil(*std::max_element(lx.begin(), lx.end()) + 1e-9);
  const double y0 = std::floor(*std::min_element(ly.begin(), ly.end())), y1 = std::ceil(*std::max_element(ly.begin(), ly.end()) + 1e-9);
  auto px = [&](double x, double y) {
    return cv::Point(static_cast<int>(left + (x - x0) / std::max(1.0, x1 - x0) * (W - left - right)),
                     static_cast<int>(H - bottom - (y - y0) / std::max(1.0, y1 - y0) * (H - top - bottom)));
  };
  const cv::Scalar grid(220, 220, 220), ink(40, 40, 40);
  for (double x = x0; x <= x1 + 1e-9; x += 1) {
    cv::line(img, px(x, y0), px(x, std::max(y1, y0 + 1)), grid, 1);
    cv::putText(img, fmt::format("1e{:.0f}", x), px(x, y0) + cv::Point(-18, 22), cv::FONT_HERSHEY_SIMPLEX, 0.5, ink, 1, cv::LINE_AA);
  }
  for (double y = y0; y <= std::max(y1, y0 + 1) + 1e-9; y += 1) {
    cv::line(img, px(x0, y), px(std::max(x1, x0 + 1), y), grid, 1);
    cv::putText(img, fmt::format("1e{:.0f}", y), px(x0, y) + cv::Point(-60, 5), cv::FONT_HERSHEY_SIMPLEX, 0.5, ink, 1, cv::LINE_AA);
  }
  cv::rectangle(img, px(x0, y0), px(std::max(x1, x0 + 1), std::max(y1, y0 + 1)), ink, 1);
  // Ideal Monte Carlo convergence: error ∝ time^(−1/2), through the first point.
  cv::line(img, px(lx.front(), ly.front()), px(x1, ly.front() - 0.5 * (x1 - lx.front())), cv::Scalar(60, 160, 60), 1, cv::LINE_AA);
  for (size_t i = 0; i + 1 < lx.size(); ++i)
    cv::line(img, px(lx[i], ly[i]), px(lx[i + 1], ly[i + 1]), cv::Scalar(200, 90, 30), 2, cv::LINE_AA);
  for (size_t i = 0; i < lx.size(); ++i) cv::circle(img, px(lx[i], ly[i]), 4, cv::Scalar(200, 90, 30), cv::FILLED, cv::LINE_AA);
  cv::putText(img, "wall time (s)", cv::Point(W / 2 - 50, H - 20), cv::FONT_HERSHEY_SIMPLEX, 0.6, ink, 1, cv::LINE_AA);
  cv::Mat label(30, 260, CV_8UC3, cv::Scalar(255, 255, 255));
  cv::putText(label, "relative RMSE", cv::Point(60, 20), cv::FONT_HERSHEY_SIMPLEX, 0.6, ink, 1, cv::LINE_AA);
  cv::Mat rotated;
  cv::rotate(label, rotated, cv::ROTATE_90_COUNTERCLOCKWISE);
  rotated.copyTo(img(cv::Rect(5, std::max(0, H / 2 - 130), rotated.cols, rotated.rows)));
  cv::putText(img, "camsim converge: error against time (green: slope -1/2, independent samples)", cv::Point(left, 25),
              cv::FONT_HERSHEY_SIMPLEX, 0.55, ink, 1, cv::LINE_AA);
  if (!cv::imwrite(path, img)) throw RunError("cannot write '" + path + "'");
}

}  // namespace

ConvergeResult runConverge(const Config& cfg, const ConvergeOptions& opts) {
  const auto t0 = std::chrono::steady_clock::now();
  // The sample loop's own error is measured: at fixed spp, without a noise budget (which would
  // pick the spp itself) and without the focal-plane optics.
  FrameJob job = makeFrameJob(cfg);
  job.noiseBudget = NoiseBudget{};
  job.diffraction = false;
  const int W = job.camera->intrinsics().width, H = job.camera->intrinsics().height, bands = job.grid().bands();
  // The reference: a given irradiance.exr of the same size and bands, or a long render.
  ConvergeResult result;
  // Compared per pixel on the total irradiance (the sum over bands), the quantity whose
  // standard error the renderer estimates (var.E).
  std::vector<double> ref, refVar;
  std::unique_ptr<OutputDir> out;
  out = openOutputFolder(opts.outDir);
  if (opts.referencePath) {
    ExrChannels exr;
    try {
      exr = readExr(*opts.referencePath, cfg.render.memoryLimit_MiB);
    } catch (const std::exception& e) {
      throw ConfigError(fmt::format("{}: cannot read the reference: {}", *opts.referencePath, e.what()));
    }
    if (exr.width != W || exr.height != H)
      throw ConfigError(fmt::format("{}: the reference is {}x{} px, the render {}x{}", *opts.referencePath, exr.width,
                                    exr.height, W, H));
    ref.assign(static_cast<size_t>(W) * H, 0.0);
    refVar.assign(ref.size(), 0.0);
    for (int b = 0; b < bands; ++b) {
      const auto it = exr.channels.find(fmt::format("E.b{:02d}", b));
      if (it == exr.channels.end() || exr.channels.count(fmt::format("E.b{:02d}", bands)))
        throw ConfigError(fmt::format("{}: the reference must hold exactly the render's {} bands E.b00…", *opts.referencePath, bands));
      for (size_t p = 0; p < it->second.size(); ++p) ref[p] += it->second[p];
    }
    if (const auto v = exr.channels.find("var.E"); v != exr.channels.end())
      for (size_t p = 0; p < ref.size(); ++p) refVar[p] = v->second[p];
  } else {
    FrameJob reference = job;
    result.referenceSpp = defaultReferenceSpp(opts.maxSpp);
    reference.sampling.spp = result.referenceSpp;
    reference.sampling.seed = job.sampling.seed + 1000003;
    const IrradianceImage img = renderFrame(reference, opts.threads).image;
    ref.resize(img.pixels());
    refVar.resize(img.pixels());
    for (size_t p = 0; p < img.pixels(); ++p) {
      ref[p] = img.totalIrradiance(p);
      refVar[p] = img.variance[p];
    }
    writeIrradianceExr(out->stage("reference.exr"), img, job.grid(), photopicWeights(job.grid()), opts.threads);
  }
  double refMean = 0.0, refNoise = 0.0;
  for (size_t p = 0; p < ref.size(); ++p) {
    refMean += ref[p];
    refNoise += refVar[p];
  }
  refMean /= std::max<size_t>(1, ref.size());
  refNoise /= std::max<size_t>(1, ref.size());  // the reference's own mean squared error, removed below

  for (int spp = 1; spp <= opts.maxSpp; spp *= 2) {
    FrameJob at = job;
    at.sampling.spp = spp;
    const RenderedFrame frame = renderFrame(at, opts.threads);
    const IrradianceImage& img = frame.image;
    const RenderStats& st = frame.stats;
    double se = 0.0, sumErr = 0.0;
    for (size_t p = 0; p < ref.size(); ++p) {
      const double d = img.totalIrradiance(p) - ref[p];
      se += d * d;
      sumErr += img.variance[p];
    }
    ConvergeRow row;
    row.spp = spp;
    row.seconds = st.seconds;
    row.rays = st.rays.total() + st.aovRays;
    // E[(x − r)²] = σx² + σr²: the reference's own noise is subtracted (it is known from its
    // variance), so the RMSE is that of the render alone.
    row.rmse = std::sqrt(std::max(0.0, se / ref.size() - refNoise));
    row.relativeRmse = refMean > 0 ? row.rmse / refMean : 0.0;
    // The estimated standard error as the RMSE would see it: √(mean of the pixels' variances).
    row.meanStdError = spp > 1 ? std::sqrt(sumErr / ref.size()) : 0.0;
    result.rows.push_back(row);
    if (st.seconds * 2.0 > opts.maxSeconds) break;  // the next doubling would pass the time cap
  }
  std::vector<double> lt, le, ls, lr;
  for (const auto& r : result.rows)
    if (r.spp >= 4 && r.seconds > 0 && r.relativeRmse > 0) {
      lt.push_back(std::log(r.seconds));
      le.push_back(std::log(r.relativeRmse));
      ls.push_back(std::log(static_cast<double>(r.spp)));
      lr.push_back(std::log(r.rmse));
    }
  if (lt.size() >= 2) {
    const auto [a, b] = fitLine(lt, le);
    result.slopeTime = a;
    result.secondsTo1Percent = a < 0 ? std::exp((std::log(0.01) - b) / a) : 0.0;
    result.slopeSpp = fitLine(ls, lr).first;
  }

  {
    std::ofstream csv(out->stage("convergence.csv"));
    // Per pixel, on the total irradiance over the bands; the reference's own noise removed.
    csv << "spp,wall_seconds,rays,rmse_W_per_m2,relative_rmse,estimated_std_error_W_per_m2\n";
    for (const auto& r : result.rows)
      csv << fmt::format("{},{:.6g},{},{:.6g},{:.6g},{:.6g}\n", r.spp, r.seconds, r.rays, r.rmse, r.relativeRmse, r.meanStdError);
    if (!csv) throw RunError("cannot write convergence.csv");
  }
  plotConvergence(out->stage("convergence.png"), result.rows);
  json meta;
  meta["camsim_version"] = CAMSIM_VERSION;
  meta["config_source"] = cfg.source;
  meta["resolved_config"] = *cfg.resolved;
  meta["reference"] = opts.referencePath
                          ? json{{"file", *opts.referencePath}}
                          : json{{"file", "reference.exr"}, {"spp", result.referenceSpp}, {"seed", job.sampling.seed + 1000003},
                                 {"rule", "4x the largest spp, at least 256, seed + 1000003"}};
  meta["fit"] = {{"rows", "spp >= 4"},
                 {"slope_relative_rmse_vs_seconds", result.slopeTime},
                 {"slope_rmse_vs_spp", result.slopeSpp},
                 {"seconds_to_1_percent", result.secondsTo1Percent}};
  meta["outputs"] = opts.referencePath ? json{"convergence.csv", "convergence.png", "metadata.json"}
                                       : json{"convergence.csv", "convergence.png", "reference.exr", "metadata.json"};
  meta["wall_seconds"] = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count() + opts.configSeconds;
  {
    std::ofstream f(out->stage("metadata.json"));
    requireFiniteJson(meta, "metadata.json");
    f << meta.dump(2, ' ', false, json::error_handler_t::replace) << "\n";
  }
  try {
    commitOutputFolder(*out, opts.outDir);
  } catch (const std::runtime_error& e) {
    throw ConfigError(fmt::format("--out {}: {}", opts.outDir, e.what()));
  }
  result.outDir = out->dir();
  return result;
}

}  // namespace camsim
