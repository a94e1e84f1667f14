#include "sim/sfr.h"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <complex>
#include <fstream>
#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>

#include "core/input_file.h"
#include "core/units.h"
#include <glm/geometric.hpp>

#include "optics/camera.h"
#include "render/frame_job.h"
#include "sensor/sensor.h"
#include "sim/finite_json.h"
#include "sim/frame.h"
#include "sim/output_dir.h"
#include "sim/plot.h"

namespace camsim {

namespace {

using nlohmann::json;
constexpr double kPi = units::kPi;
constexpr int kOversampling = 4;  // ISO 12233's ¼-pixel bins

double hamming(double n, double centre, double halfLength) {
  const double x = (n - centre) / halfLength;  // −1 … 1 over the window
  return std::abs(x) >= 1.0 ? 0.08 : 0.54 + 0.46 * std::cos(kPi * x);
}

double sinc(double x) { return std::abs(x) < 1e-12 ? 1.0 : std::sin(kPi * x) / (kPi * x); }

struct Sample {
  double x, v;
};

// One row's usable samples, in x order.
std::vector<Sample> rowSamples(const EdgeImage& img, int y, bool transposed) {
  std::vector<Sample> s;
  const int W = transposed ? img.height : img.width;
  for (int x = img.border; x < W - img.border; ++x) {
    const int px = transposed ? y : x, py = transposed ? x : y;
    const size_t p = static_cast<size_t>(py) * img.width + px;
    if (!img.use.empty() && !img.use[p]) continue;
    s.push_back({static_cast<double>(x), img.value[p]});
  }
  return s;
}

// The centroid of d/dx along a row (signed by the edge's polarity, so noise averages out rather
// than pulling the centroid to the window's middle), Hamming-windowed about `centre` over
// ±halfWidth (the first pass: the whole row).
double rowCentroid(const std::vector<Sample>& s, double centre, double halfWidth, double polarity) {
  double sw = 0.0, sx = 0.0;
  for (size_t i = 0; i + 1 < s.size(); ++i) {
    const double xm = 0.5 * (s[i].x + s[i + 1].x);
    const double d = polarity * (s[i + 1].v - s[i].v) / (s[i + 1].x - s[i].x);
    const double w = d * hamming(xm, centre, halfWidth);
    sw += w, sx += w * xm;
  }
  return sw > 0.0 ? sx / sw : centre;
}

}  // namespace

double circularPupilMtf(double nu_per_m, double wavelength_m, double workingFNumber) {
  const double s = std::abs(nu_per_m) * wavelength_m * workingFNumber;
  if (s >= 1.0) return 0.0;
  return 2.0 / kPi * (std::acos(s) - s * std::sqrt(1.0 - s * s));
}

SfrResult slantedEdgeSfr(const EdgeImage& img, double halfWidth_px, const std::string& what) {
  SfrResult r;
  // Orientation: the edge runs along the axis across which the image changes less.
  double gx = 0.0, gy = 0.0;
  for (int y = img.border; y + 1 < img.height - img.border; ++y)
    for (int x = img.border; x + 1 < img.width - img.border; ++x) {
      const size_t p = static_cast<size_t>(y) * img.width + x;
      gx += std::abs(img.value[p + 1] - img.value[p]);
      gy += std::abs(img.value[p + img.width] - img.value[p]);
    }
  r.transposed = gy > gx;
  const int rows = r.transposed ? img.width : img.height, cols = r.transposed ? img.height : img.width;
  if (rows - 2 * img.border < 8 || cols - 2 * img.border < 8)
    throw ConfigError(fmt::format("{}: {}×{} px leave too few rows and columns for a slanted edge", what, img.width, img.height));

  // Edge location per row, then a line x = a + b·y through them, refined once with each row's
  // window centred on the line.
  std::vector<std::vector<Sample>> samples(rows);
  std::vector<double> centre(rows, 0.5 * cols);
  double rise = 0.0;  // the edge's polarity: right side minus left side, over all rows
  for (int y = img.border; y < rows - img.border; ++y) {
    samples[y] = rowSamples(img, y, r.transposed);
    if (samples[y].size() >= 2) rise += samples[y].back().v - samples[y].front().v;
  }
  const double polarity = rise >= 0.0 ? 1.0 : -1.0;
  for (int y = img.border; y < rows - img.border; ++y) centre[y] = rowCentroid(samples[y], 0.5 * cols, 0.5 * cols, polarity);
  double a = 0.0, b = 0.0;
  for (int pass = 0; pass < 2; ++pass) {
    double n = 0, sy = 0, sx = 0, syy = 0, sxy = 0;
    for (int y = img.border; y < rows - img.border; ++y) {
      if (samples[y].size() < 4) continue;
      n += 1, sy += y, sx += centre[y], syy += double(y) * y, sxy += y * centre[y];
    }
    if (n < 8) throw ConfigError(fmt::format("{}: no edge found in enough rows", what));
    b = (n * sxy - sy * sx) / (n * syy - sy * sy);
    a = (sx - b * sy) / n;
    for (int y = img.border; y < rows - img.border; ++y)
      centre[y] = rowCentroid(samples[y], a + b * y, halfWidth_px, polarity);
    r.rowsUsed = static_cast<int>(n);
  }
  r.edgeAngle_deg = std::atan(b) * 180.0 / kPi;
  // The ESF needs the edge to cross whole pixels over the rows, so the ¼-px bins all fill.
  if (std::abs(b) * r.rowsUsed < 4.0)
    throw ConfigError(fmt::format("{}: the edge is tilted {:.2f}° from the {}: over {} rows it crosses {:.1f} px, "
                                  "and an oversampled edge spread needs at least 4 (tilt it 2–10°)",
                                  what, r.edgeAngle_deg, r.transposed ? "rows" : "columns", r.rowsUsed,
                                  std::abs(b) * r.rowsUsed));
  // As ISO 12233 does, keep a whole number of the edge's one-pixel phase cycles, so that every
  // quarter-pixel bin gathers samples from an equal share of phases (a fractional cycle leaves
  // some bins' samples off their centres, which ripples the SFR by ±0.01).
  int y0 = img.border, y1 = rows - img.border;
  {
    const double cycles = std::floor(std::abs(b) * (y1 - y0));
    const int keep = std::clamp(static_cast<int>(std::lround(cycles / std::abs(b))), 8, y1 - y0);
    y0 += (y1 - y0 - keep) / 2;
    y1 = y0 + keep;
    r.rowsUsed = keep;
  }
  const double edgeMid = a + b * 0.5 * rows;
  if (edgeMid - halfWidth_px < img.border || edgeMid + halfWidth_px > cols - img.border)
    halfWidth_px = std::max(4.0, std::min(edgeMid - img.border, cols - img.border - edgeMid) - std::abs(b) * 0.5 * rows);

  // ESF in ¼-px bins of horizontal distance to the line.
  const int bins = static_cast<int>(2 * halfWidth_px * kOversampling);
  std::vector<double> sum(bins, 0.0), count(bins, 0.0);
  for (int y = y0; y < y1; ++y)
    for (const Sample& s : samples[y]) {
      const double d = s.x - (a + b * y) + halfWidth_px;
      const int k = static_cast<int>(std::floor(d * kOversampling));
      if (k < 0 || k >= bins) continue;
      sum[k] += s.v, count[k] += 1;
    }
  std::vector<double> esf(bins, 0.0);
  for (int k = 0; k < bins; ++k) {
    if (count[k] > 0) {
      esf[k] = sum[k] / count[k];
      continue;
    }
    // An empty bin (a few rows, a sparse CFA colour): the mean of its nearest filled neighbours.
    int lo = k - 1, hi = k + 1;
    while (lo >= 0 && count[lo] == 0) --lo;
    while (hi < bins && count[hi] == 0) ++hi;
    if (lo < 0 && hi >= bins) throw ConfigError(fmt::format("{}: no pixels near the edge", what));
    esf[k] = lo < 0 ? sum[hi] / count[hi] : hi >= bins ? sum[lo] / count[lo] : 0.5 * (sum[lo] / count[lo] + sum[hi] / count[hi]);
  }
  r.lowSide = std::min(esf.front(), esf.back());
  r.highSide = std::max(esf.front(), esf.back());
  if (!(r.highSide - r.lowSide > 1e-9 * std::max(1.0, std::abs(r.highSide))))
    throw ConfigError(fmt::format("{}: the two sides of the edge have the same level", what));

  // LSF: the central difference, Hamming-windowed about its centroid.
  std::vector<double> lsf(bins, 0.0);
  for (int k = 1; k + 1 < bins; ++k) lsf[k] = 0.5 * (esf[k + 1] - esf[k - 1]);
  double sw = 0.0, sk = 0.0;
  for (int k = 0; k < bins; ++k) sw += lsf[k], sk += lsf[k] * k;
  const double c = sk / sw;
  for (int k = 0; k < bins; ++k) lsf[k] *= hamming(k, c, 0.5 * bins);

  // DFT modulus over DC, to 1 cy/px along the row; corrections; frequency along the normal.
  const double delta = 1.0 / kOversampling, cosT = std::cos(std::atan(b));
  std::complex<double> dc = 0.0;
  for (int k = 0; k < bins; ++k) dc += lsf[k];
  for (int j = 0;; ++j) {
    const double f = static_cast<double>(j) / (bins * delta);  // cy per pixel along the row
    if (f * cosT > 1.0 + 1e-12 && j > 0) break;
    if (f / cosT > 1.0 + 1e-12) break;
    std::complex<double> acc = 0.0;
    for (int k = 0; k < bins; ++k) acc += lsf[k] * std::polar(1.0, -2.0 * kPi * j * k / bins);
    const double derivative = j == 0 ? 1.0 : std::sin(2.0 * kPi * f * delta) / (2.0 * kPi * f * delta);
    r.frequency_cy_per_px.push_back(f / cosT);
    r.sfr.push_back(std::abs(acc) / std::abs(dc) / (derivative * sinc(f * delta)));
  }
  for (size_t j = 1; j < r.sfr.size(); ++j)
    if (r.sfr[j] < 0.5) {
      const double f0 = r.frequency_cy_per_px[j - 1], f1 = r.frequency_cy_per_px[j];
      r.mtf50_cy_per_px = f0 + (r.sfr[j - 1] - 0.5) / (r.sfr[j - 1] - r.sfr[j]) * (f1 - f0);
      break;
    }
  return r;
}

namespace {

// The value of a result at frequency f (linear between its samples; 0 beyond).
double at(const SfrResult& r, double f) {
  const auto& x = r.frequency_cy_per_px;
  if (x.empty() || f > x.back()) return 0.0;
  const size_t i = static_cast<size_t>(std::upper_bound(x.begin(), x.end(), f) - x.begin());
  if (i == 0) return r.sfr.front();
  if (i >= x.size()) return r.sfr.back();
  const double t = (f - x[i - 1]) / (x[i] - x[i - 1]);
  return r.sfr[i - 1] * (1 - t) + r.sfr[i] * t;
}

// The raw frame as an edge image: DN minus the black level; on a Bayer sensor its green sites.
EdgeImage rawEdgeImage(const std::vector<uint16_t>& dn, int W, int H, const Sensor& sensor, int border) {
  EdgeImage e;
  e.width = W, e.height = H, e.border = border;
  e.value.resize(dn.size());
  for (size_t p = 0; p < dn.size(); ++p) e.value[p] = dn[p] - sensor.desc().blackLevel_DN;
  if (sensor.desc().cfa != Cfa::Mono) {
    e.use.assign(dn.size(), 0);
    for (int y = 0; y < H; ++y)
      for (int x = 0; x < W; ++x) e.use[static_cast<size_t>(y) * W + x] = sensor.channelAt(x, y) == 1;
  }
  return e;
}

std::vector<Override> targetOverrides(const Config& cfg, const SfrOptions& o) {
  // The configured camera and sensor; the scene replaced by a slanted-edge chart filling the
  // view at the focus distance (1 m for a pinhole), lit by a uniform environment.
  const glm::dvec3 pos = cfg.camera.position_m, at = cfg.camera.lookAt_m;
  const glm::dvec3 axis = glm::normalize(at - pos);
  const double D = cfg.camera.model == CameraDesc::Model::ThinLens && std::isfinite(cfg.camera.focusDistance_m)
                       ? cfg.camera.focusDistance_m : 1.0;
  const glm::dvec3 centre = pos + axis * D;
  // The chart's normal (+z) faces the camera: rotate x by α, then z by γ.
  const glm::dvec3 v = -axis;
  const double alpha = std::acos(std::clamp(v.z, -1.0, 1.0)), gamma = std::atan2(v.x, -v.y);
  const double sensorSize = std::max(cfg.pixels.width * cfg.pixels.pitchX_m, cfg.pixels.height * cfg.pixels.pitchY_m);
  const double size = std::min(1e6, 4.0 * D * sensorSize / cfg.camera.focalLength_m + 1e-3);
  const double hi = 0.8, lo = hi / o.contrast;
  const json materials = {{"sfr_chart", {{"type", "lambert"},
                                         {"albedo", {{"slanted_edge", {{"a", lo}, {"b", hi}, {"angle_deg", o.angle_deg}}}}}}}};
  const json objects = json::array({{{"name", "sfr_chart"}, {"shape", "rectangle"}, {"size_m", {size, size}},
                                     {"material", "sfr_chart"},
                                     {"transform", {{"rotate_deg", {alpha * 180.0 / kPi, 0.0, gamma * 180.0 / kPi}},
                                                    {"translate_m", {centre.x, centre.y, centre.z}}}}}});
  json light = {{"type", "environment"}, {"radiance_W_per_sr_m2", 1.0}};
  if (o.wavelength_nm > 0) light["spectrum"] = {{"monochromatic_nm", o.wavelength_nm}};
  else light["spectrum"] = {{"cie", "D65"}};
  std::vector<Override> v2 = {
      {"materials", materials.dump(), "sfr: the chart's material"},
      {"objects", objects.dump(), "sfr: the chart"},
      {"lights", json::array({light}).dump(), "sfr: the chart's light"},
      {"render.spp", std::to_string(std::max(256, cfg.render.spp)), "sfr: at least 256 spp"},
      {"render.max_bounces", "0", "sfr: direct light"},
      {"render.target_relative_error", "0", "sfr: fixed spp"},
      {"render.noise_budget", "0", "sfr: fixed spp"}};
  if (o.wavelength_nm >= 730.0 && cfg.render.wavelengthMaxAuto)
    v2.push_back({"render.wavelength_max_nm", fmt::format("{}", o.wavelength_nm + 10.0), "sfr: the line's grid"});
  return v2;
}

}  // namespace

double runSfr(const Config& cfg, const SfrOptions& o) {
  json meta = {{"standard", "ISO 12233:2017 e-SFR (slanted edge), 4x oversampled edge spread, Hamming-windowed "
                             "line spread; corrected for the central difference and the quarter-pixel bins"}};
  const double pitch_mm = cfg.pixels.pitchX_m * 1e3;
  SfrResult raw, irr;
  bool haveIrr = false;
  std::vector<double> reference;  // at the output frequencies
  std::string referenceMeans;
  std::vector<double> freq;
  for (int i = 0; i <= 100; ++i) freq.push_back(0.01 * i);

  if (!o.rawPath.empty()) {
    try {
      checkInputFile(o.rawPath, 1ull << 32, "raw frame");
    } catch (const InputFileError& e) {
      throw ConfigError(fmt::format("--raw {}: {}", o.rawPath, e.what()));
    }
    const cv::Mat m = cv::imread(o.rawPath, cv::IMREAD_UNCHANGED);
    if (m.empty() || m.channels() != 1 || (m.depth() != CV_16U && m.depth() != CV_8U))
      throw ConfigError(fmt::format("{}: not a one-channel 8- or 16-bit PNG raw frame", o.rawPath));
    const PixelArray& px = cfg.pixels;
    if (m.cols != px.imageWidth() || m.rows != px.imageHeight())
      throw ConfigError(fmt::format("{}: the frame is {}×{} px but the config's sensor gives {}×{} (sensor.resolution_px, "
                                    "sensor.roi_px)", o.rawPath, m.cols, m.rows, px.imageWidth(), px.imageHeight()));
    cv::Mat m16;
    m.convertTo(m16, CV_16U);
    std::vector<uint16_t> dn(m16.begin<uint16_t>(), m16.end<uint16_t>());
    const Sensor sensor(cfg.sensor, cfg.pixels, wavelengthGridOf(cfg));
    raw = slantedEdgeSfr(rawEdgeImage(dn, m.cols, m.rows, sensor, 2), o.halfWidth_px, o.rawPath);
    meta["source"] = o.rawPath;
  } else {
    if (!o.reload) throw std::logic_error("runSfr: no way to reload the config");
    const Config target = o.reload(targetOverrides(cfg, o));
    const FrameJob job = makeFrameJob(target);
    const RenderedFrame frame = renderFrame(job, o.threads);
    const IrradianceImage& img = frame.image;
    const WavelengthGrid grid = job.grid();
    // The diffraction FFT pads the frame with darkness: its rim loses the PSF's far tail (a few
    // per cent within a few core radii). Rows and columns there are left out, up to 1/8 of the frame.
    const int border = 2 + std::min(frame.diffractionRadius_px, std::min(img.width, img.height) / 8);
    // The optics alone (lens, diffraction, pixel aperture): the total irradiance, noise-free.
    EdgeImage e;
    e.width = img.width, e.height = img.height, e.border = border;
    e.value.resize(img.pixels());
    for (size_t p = 0; p < img.pixels(); ++p) e.value[p] = img.totalIrradiance(p);
    irr = slantedEdgeSfr(e, o.halfWidth_px, "the rendered edge");
    haveIrr = true;
    // Through the sensor: the exposure set so the chart's light side collects half the full well.
    SensorDesc sd = target.sensor;
    const Sensor probe(sd, target.pixels, grid);
    std::vector<double> mu(img.pixels());
    for (size_t p = 0; p < img.pixels(); ++p)
      mu[p] = probe.meanPhotoElectrons(&img.E[p * img.bands], probe.channelAt(static_cast<int>(p % img.width), static_cast<int>(p / img.width)));
    std::vector<double> sorted = mu;
    std::nth_element(sorted.begin(), sorted.begin() + sorted.size() * 95 / 100, sorted.end());
    const double bright = sorted[sorted.size() * 95 / 100];
    if (!(bright > 0.0)) throw ConfigError(fmt::format("{}: the sensor sees no light from the chart", cfg.source));
    sd.exposureTime_s *= 0.5 * sd.fullWell_e / bright;
    const Sensor sensor(sd, target.pixels, grid);
    const RawFrame f = sensor.expose(img.E.data(), target.sensor.seed, o.threads, nullptr);
    raw = slantedEdgeSfr(rawEdgeImage(f.dn, f.width, f.height, sensor, border), o.halfWidth_px, "the exposed edge");
    meta["source"] = "rendered";
    meta["target"] = {{"angle_deg", o.angle_deg}, {"contrast", o.contrast},
                      {"light", o.wavelength_nm > 0 ? fmt::format("{} nm line", o.wavelength_nm) : std::string("CIE D65")},
                      {"spp", job.sampling.spp}, {"exposure_time_ms", sd.exposureTime_s * 1e3},
                      {"exposure_means", "set so that the chart's light side collects half the full well"}};
    // The closed form for an aberration-free camera focused on the chart: the pixel's active
    // square (side √fill_factor px) along the edge normal, times, with diffraction, the
    // circular pupil's MTF at each band's centre weighted by the band's share of the light side.
    if (cfg.camera.distortion.model == DistortionDesc::Model::None) {
      const double th = irr.edgeAngle_deg * kPi / 180.0, side = std::sqrt(cfg.pixels.fillFactor);
      std::vector<double> w(img.bands, 0.0);
      double wsum = 0.0;
      for (size_t p = 0; p < img.pixels(); ++p)
        if (img.totalIrradiance(p) > 0.5 * (irr.lowSide + irr.highSide))
          for (int b = 0; b < img.bands; ++b) w[b] += img.E[p * img.bands + b], wsum += img.E[p * img.bands + b];
      const double N = job.camera->workingFNumber();
      for (double f : freq) {
        double v = sinc(f * side * std::cos(th)) * sinc(f * side * std::sin(th));
        if (cfg.camera.diffraction) {
          double d = 0.0;
          for (int b = 0; b < img.bands; ++b)
            d += w[b] / wsum * circularPupilMtf(f / cfg.pixels.pitchX_m, grid.centre_nm(b) * 1e-9, N);
          v *= d;
        }
        reference.push_back(v);
      }
      referenceMeans = cfg.camera.diffraction
                           ? "the circular pupil's diffraction MTF at the working f-number (per band, weighted by its light) "
                             "times the pixel aperture's sinc along the edge normal"
                           : "the pixel aperture's sinc along the edge normal (no diffraction)";
    }
  }

  OutputDir out(o.outDir);
  {
    std::ofstream csv(out.stage("sfr.csv"));
    csv << "frequency_cy_per_px,frequency_lp_per_mm,sfr" << (haveIrr ? ",sfr_irradiance" : "")
        << (reference.empty() ? "" : ",reference") << "\n";
    for (size_t i = 0; i < freq.size(); ++i) {
      csv << fmt::format("{:.4f},{:.4f},{:.6f}", freq[i], freq[i] / pitch_mm, at(raw, freq[i]));
      if (haveIrr) csv << fmt::format(",{:.6f}", at(irr, freq[i]));
      if (!reference.empty()) csv << fmt::format(",{:.6f}", reference[i]);
      csv << "\n";
    }
    if (!csv) throw OutputWriteError("cannot write sfr.csv");
  }
  PlotSpec plot{"Spatial frequency response (ISO 12233 e-SFR)", "cycles per pixel", "SFR", false, false, {}};
  plot.series.push_back({freq, {}, PlotSeries::Style::Line, 0x1f77b4, "raw frame"});
  for (double f : freq) plot.series.back().y.push_back(at(raw, f));
  if (haveIrr) {
    plot.series.push_back({freq, {}, PlotSeries::Style::Line, 0xff7f0e, "irradiance (optics and pixel)"});
    for (double f : freq) plot.series.back().y.push_back(at(irr, f));
  }
  if (!reference.empty()) plot.series.push_back({freq, reference, PlotSeries::Style::Markers, 0x2ca02c, "closed form"});
  writePlotPng(out.stage("sfr.png"), plot);

  const auto describe = [&](const SfrResult& r) {
    return json{{"mtf50_cy_per_px", r.mtf50_cy_per_px}, {"mtf50_lp_per_mm", r.mtf50_cy_per_px / pitch_mm},
                {"edge_angle_deg", r.edgeAngle_deg}, {"edge_along", r.transposed ? "rows" : "columns"},
                {"rows_used", r.rowsUsed}, {"sfr_at_nyquist", at(r, 0.5)}};
  };
  meta["raw"] = describe(raw);
  if (haveIrr) meta["irradiance"] = describe(irr);
  if (!reference.empty()) {
    double worst = 0.0;
    for (size_t i = 0; i < freq.size(); ++i)
      if (freq[i] <= 0.5 + 1e-9) worst = std::max(worst, std::abs(at(irr, freq[i]) - reference[i]));
    double refMtf50 = 0.0;
    for (size_t i = 1; i < freq.size(); ++i)
      if (reference[i] < 0.5) {
        refMtf50 = freq[i - 1] + (reference[i - 1] - 0.5) / (reference[i - 1] - reference[i]) * (freq[i] - freq[i - 1]);
        break;
      }
    meta["reference"] = {{"means", referenceMeans}, {"max_abs_difference_to_nyquist", worst},
                         {"mtf50_cy_per_px", refMtf50}, {"mtf50_lp_per_mm", refMtf50 / pitch_mm},
                         {"difference_means", "the largest |SFR of the irradiance - closed form| up to 0.5 cy/px"}};
  }
  meta["pixel_pitch_um"] = pitch_mm * 1e3;
  meta["outputs"] = {"sfr.csv", "sfr.png", "sfr.json"};
  requireFiniteJson(meta, "sfr.json");
  {
    std::ofstream f(out.stage("sfr.json"));
    f << meta.dump(2) << "\n";
    if (!f) throw OutputWriteError("cannot write sfr.json");
  }
  out.commit();
  return raw.mtf50_cy_per_px;
}

}  // namespace camsim
