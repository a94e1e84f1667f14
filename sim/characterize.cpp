#include "sim/characterize.h"

#include <fmt/format.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <fstream>
#include <functional>
#include <map>
#include <nlohmann/json.hpp>
#include <sstream>
#include <stdexcept>

#include "generated/version.h"
#include "core/spectrum.h"
#include "sensor/sensor.h"
#include "sim/finite_json.h"
#include "sim/output_dir.h"
#include "sim/plot.h"
#include "sim/errors.h"

namespace camsim {

using json = nlohmann::json;

namespace {

constexpr const char* kRelease = "EMVA Standard 1288 Release 3.1 (30 December 2016)";

uint64_t mix(uint64_t x) {
  x += 0x9e3779b97f4a7c15ull;
  x = (x ^ (x >> 30)) * 0xbf58476d1ce4e5b9ull;
  x = (x ^ (x >> 27)) * 0x94d049bb133111ebull;
  return x ^ (x >> 31);
}

struct Line {
  double slope = 0, intercept = 0;
};

// Least squares y = a + b·x with weights w (all 1 when empty).
Line fitLine(const std::vector<double>& x, const std::vector<double>& y, const std::vector<double>& w = {}) {
  double sw = 0, sx = 0, sy = 0, sxx = 0, sxy = 0;
  for (size_t i = 0; i < x.size(); ++i) {
    const double wi = w.empty() ? 1.0 : w[i];
    sw += wi, sx += wi * x[i], sy += wi * y[i], sxx += wi * x[i] * x[i], sxy += wi * x[i] * y[i];
  }
  const double d = sw * sxx - sx * sx;
  if (x.size() < 2 || d == 0) throw std::runtime_error("too few points for a fit");
  Line l;
  l.slope = (sw * sxy - sx * sy) / d;
  l.intercept = (sy - l.slope * sx) / sw;
  return l;
}

// The measurement rig: a centred region of the sensor, the analysed channel's pixels, and
// flat light and dark fields.
class Rig {
 public:
  Rig(const Config& cfg, const CharacterizeOptions& o) : cfg_(cfg), o_(o), grid_(o.wavelength_nm - 0.5, o.wavelength_nm + 0.5, 1) {
    const PixelArray& fp = cfg.pixels;
    w_ = o.size_px > 0 ? std::min(o.size_px, fp.width) : fp.width;
    h_ = o.size_px > 0 ? std::min(o.size_px, fp.height) : fp.height;
    x0_ = ((fp.width - w_) / 2) & ~1;
    y0_ = ((fp.height - h_) / 2) & ~1;
    area_ = fp.pixelArea_m2();
    // The analysed region, read out as a region of interest of the full array.
    region_ = fp;
    region_.roiX0 = x0_, region_.roiY0 = y0_, region_.roiWidth = w_, region_.roiHeight = h_;
    for (IrradianceImage* field : {&light_, &dark_}) {
      field->width = w_, field->height = h_, field->bands = 1;
      field->E.assign(static_cast<size_t>(w_) * h_, 0.0f);
    }
    const Sensor probe = sensorAt(1.0);
    const auto& wts = probe.electronsPerIrradiance();
    for (int c = 1; c < static_cast<int>(wts.size()); ++c)
      if (wts[c][0] > wts[channel_][0]) channel_ = c;
    for (int y = 0; y < h_; ++y)
      for (int x = 0; x < w_; ++x)
        if (probe.channelAt(x, y) == channel_) mask_.push_back(static_cast<size_t>(y) * w_ + x);
  }

  Sensor sensorAt(double t) const {
    SensorDesc d = cfg_.sensor;
    d.exposureTime_s = t;
    return Sensor(d, region_, grid_);
  }
  void setIrradiance(double E) {
    E_ = E;
    std::fill(light_.E.begin(), light_.E.end(), static_cast<float>(E));
  }
  RawFrame shoot(const Sensor& s, bool lit) {
    return exposeFrame(s, lit ? light_ : dark_, mix(o_.seed * 0x100000001b3ull + frame_++), o_.threads).raw;
  }
  double mean(const RawFrame& f) const {
    double s = 0;
    for (size_t p : mask_) s += f.dn[p];
    return s / mask_.size();
  }
  /// EMVA 1288 §6.3: the mean of two frames and the temporal variance from their difference.
  std::pair<double, double> pair(const RawFrame& a, const RawFrame& b) const {
    double sa = 0, sb = 0, sd2 = 0;
    for (size_t p : mask_) {
      const double ya = a.dn[p], yb = b.dn[p];
      sa += ya, sb += yb, sd2 += (ya - yb) * (ya - yb);
    }
    const double n = static_cast<double>(mask_.size()), ma = sa / n, mb = sb / n;
    return {0.5 * (ma + mb), 0.5 * (sd2 / n - (ma - mb) * (ma - mb))};
  }
  double saturatedFraction(const RawFrame& f) const { return static_cast<double>(f.saturated) / (static_cast<double>(w_) * h_); }
  double maskShare() const { return static_cast<double>(mask_.size()) / (static_cast<double>(w_) * h_); }
  double photons(double t) const { return photonCount(E_, o_.wavelength_nm, area_, t); }
  double eta() const {
    const double nm = o_.wavelength_nm;
    return cfg_.sensor.qe[channel_].eval(nm) * cfg_.sensor.irCut.eval(nm);
  }

  int w_ = 0, h_ = 0, x0_ = 0, y0_ = 0, channel_ = 0;
  double area_ = 0, E_ = 0;
  std::vector<size_t> mask_;

 private:
  const Config& cfg_;
  const CharacterizeOptions& o_;
  WavelengthGrid grid_;
  PixelArray region_;
  IrradianceImage light_, dark_;
  uint64_t frame_ = 0;
};

// Finds the irradiance and the exposure time at which half of the analysed pixels saturate.
double findSaturation(Rig& rig, double E0) {
  constexpr double kMinT = 1e-6, kMaxT = 1e3;
  const double half = 0.5 * rig.maskShare();
  auto satAt = [&](double t) {
    const Sensor s = rig.sensorAt(t);
    return rig.saturatedFraction(rig.shoot(s, true));
  };
  double E = E0;
  for (int attempt = 0; attempt < 8; ++attempt) {
    rig.setIrradiance(E);
    if (satAt(kMinT) >= half) {
      E *= 1e-3;
      continue;
    }
    double lo = kMinT, hi = kMinT;
    while (hi < kMaxT && satAt(hi) < half) lo = hi, hi *= 2;
    if (hi >= kMaxT) {
      E *= 1e3;
      continue;
    }
    for (int i = 0; i < 24; ++i) {
      const double mid = std::sqrt(lo * hi);
      (satAt(mid) >= half ? hi : lo) = mid;
    }
    return hi;
  }
  throw ConfigError("characterize: no irradiance between 1e-18 and 1e18 W/m² saturates the sensor within 1 µs to 1000 s");
}

std::string base64(const std::string& in) {
  static const char* k = "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
  std::string out;
  out.reserve((in.size() + 2) / 3 * 4);
  for (size_t i = 0; i < in.size(); i += 3) {
    const uint32_t b0 = static_cast<unsigned char>(in[i]);
    const uint32_t b1 = i + 1 < in.size() ? static_cast<unsigned char>(in[i + 1]) : 0;
    const uint32_t b2 = i + 2 < in.size() ? static_cast<unsigned char>(in[i + 2]) : 0;
    const uint32_t v = (b0 << 16) | (b1 << 8) | b2;
    out += k[(v >> 18) & 63];
    out += k[(v >> 12) & 63];
    out += i + 1 < in.size() ? k[(v >> 6) & 63] : '=';
    out += i + 2 < in.size() ? k[v & 63] : '=';
  }
  return out;
}

std::string readFile(const std::string& path) {
  std::ifstream f(path, std::ios::binary);
  std::stringstream ss;
  ss << f.rdbuf();
  return ss.str();
}

double dB(double ratio) { return 20.0 * std::log10(ratio); }

void checkOptions(const CharacterizeOptions& o) {
  if (o.steps < 50 || o.steps > 10000) throw ConfigError(fmt::format("--steps {}: EMVA 1288 asks for at least 50 (at most 10000)", o.steps));
  if (o.stack < 2 || o.stack > 10000) throw ConfigError(fmt::format("--stack {}: must be in [2, 10000]", o.stack));
  if (!(o.wavelength_nm >= 200 && o.wavelength_nm <= 2000))
    throw ConfigError(fmt::format("--wavelength-nm {}: must be in [200, 2000]", o.wavelength_nm));
  if (o.size_px < 0 || o.size_px == 1) throw ConfigError(fmt::format("--size {}: must be 0 (whole sensor) or ≥ 2", o.size_px));
}

// Acquisition: n steps of exposure time up to tMax at constant irradiance; two light and two
// dark frames per step.
void acquire(Rig& rig, int n, double tMax, EmvaResult& r) {
  bool darkClipsAtZero = false;
  for (int i = 0; i < n; ++i) {
    EmvaStep s;
    s.exposure_s = i == 0 ? tMax / (n - 1) * 1e-3 : tMax * i / (n - 1);
    s.photons = rig.photons(s.exposure_s);
    const Sensor sensor = rig.sensorAt(s.exposure_s);
    const RawFrame a = rig.shoot(sensor, true), b = rig.shoot(sensor, true);
    const RawFrame c = rig.shoot(sensor, false), d = rig.shoot(sensor, false);
    std::tie(s.mean_DN, s.var_DN2) = rig.pair(a, b);
    std::tie(s.darkMean_DN, s.darkVar_DN2) = rig.pair(c, d);
    s.saturatedFraction = rig.saturatedFraction(a) / rig.maskShare();
    size_t zeros = 0;
    for (size_t p : rig.mask_) zeros += c.dn[p] == 0;
    darkClipsAtZero = darkClipsAtZero || zeros > rig.mask_.size() / 1000;
    r.steps.push_back(s);
  }
  if (darkClipsAtZero)
    r.warnings.push_back("dark frames reach code 0 in more than 0.1 % of the pixels: raise sensor.black_level_DN, or "
                         "the dark mean and variance (and so σd, DSNU and the sensitivity threshold) are biased");
}

// The photon transfer analysis: saturation where the temporal variance peaks (§6.5); K from the
// photon transfer curve and R from the sensitivity curve, both fitted from the first step up to
// 70 % of saturation (§6.6); σd, the saturation capacity, SNRmax, the absolute sensitivity
// threshold and the dynamic range (§4.2, §4.3); the dark current (§7.1). Returns the signal's
// rate in DN/s, for the stacks.
double analysePhotonTransfer(EmvaResult& r) {
  const int n = static_cast<int>(r.steps.size());
  for (int i = 1; i < n; ++i)
    if (r.steps[i].var_DN2 > r.steps[r.saturationStep].var_DN2) r.saturationStep = i;
  const EmvaStep& sat = r.steps[r.saturationStep];
  const double dSat = sat.mean_DN - sat.darkMean_DN;
  if (r.saturationStep < 10) r.warnings.push_back("saturation came within the first 10 steps: the fits have few points");
  r.ptcFitMaxSignal_DN = 0.7 * dSat;
  std::vector<double> sig, var, ph, tt;
  for (int i = 0; i <= r.saturationStep; ++i) {
    const EmvaStep& s = r.steps[i];
    if (s.mean_DN - s.darkMean_DN > r.ptcFitMaxSignal_DN) continue;
    sig.push_back(s.mean_DN - s.darkMean_DN);
    var.push_back(s.var_DN2 - s.darkVar_DN2);
    ph.push_back(s.photons);
    tt.push_back(s.exposure_s);
  }
  if (sig.size() < 5) throw ConfigError("characterize: fewer than 5 steps below 70 % of saturation; raise --steps");
  r.K = fitLine(sig, var).slope;
  r.responsivity = fitLine(ph, sig).slope;
  r.eta = r.responsivity / r.K;
  const double dnPerSecond = fitLine(tt, sig).slope;
  // σd = √(σ²y.dark − σ²q)/K at the shortest exposure, σ²q = 1/12 DN²; below 0.24 DN² only an
  // upper limit can be given.
  r.darkVar_DN2 = r.steps[0].darkVar_DN2;
  if (r.darkVar_DN2 < 0.24) {
    r.sigmaDUpperLimit = true;
    r.sigmaD_e = 0.40 / r.K;
    r.warnings.push_back("σ²y.dark < 0.24 DN²: the temporal dark noise is an upper limit (EMVA 1288 §6.6)");
  } else {
    r.sigmaD_e = std::sqrt(r.darkVar_DN2 - 1.0 / 12.0) / r.K;
  }
  // μp.min = (σy.dark/K + 1/2)/η.
  r.muPSat = sat.photons;
  r.muESat = r.eta * r.muPSat;
  r.snrMax = std::sqrt(r.muESat);
  r.muPMin = (std::sqrt(r.darkVar_DN2) / r.K + 0.5) / r.eta;
  r.muEMin = r.eta * r.muPMin;
  r.dynamicRange = r.muPSat / r.muPMin;
  // Dark current from the dark mean against exposure time.
  std::vector<double> t, m;
  for (const auto& s : r.steps) t.push_back(s.exposure_s), m.push_back(s.darkMean_DN);
  r.darkCurrent_DN_per_s = fitLine(t, m).slope;
  r.darkCurrent_e_per_s = r.darkCurrent_DN_per_s / r.K;
  return dnPerSecond;
}

struct LinearityFit {
  std::vector<double> x, y, deviation;  ///< photons, signal (DN), percent deviation from the fit
  Line line;
};

// Linearity (§6.7): a line fitted between 5 % and 95 % of saturation, minimising the relative
// deviations; LE = (max δ − min δ)/2 of the percent deviations from it.
LinearityFit fitLinearity(EmvaResult& r) {
  const EmvaStep& sat = r.steps[r.saturationStep];
  const double dSat = sat.mean_DN - sat.darkMean_DN;
  LinearityFit lin;
  std::vector<double> w;
  for (int i = 0; i <= r.saturationStep; ++i) {
    const EmvaStep& s = r.steps[i];
    const double d = s.mean_DN - s.darkMean_DN;
    if (d < 0.05 * dSat || d > 0.95 * dSat) continue;
    lin.x.push_back(s.photons), lin.y.push_back(d), w.push_back(1.0 / (d * d));
  }
  if (lin.x.size() >= 2) {
    lin.line = fitLine(lin.x, lin.y, w);
    double lo = 1e300, hi = -1e300;
    for (size_t i = 0; i < lin.x.size(); ++i) {
      const double fit = lin.line.intercept + lin.line.slope * lin.x[i];
      lin.deviation.push_back(100.0 * (lin.y[i] - fit) / fit);
      lo = std::min(lo, lin.deviation.back()), hi = std::max(hi, lin.deviation.back());
    }
    r.linearityError_percent = 0.5 * (hi - lo);
  }
  return lin;
}

// Nonuniformity (§8): L-frame stacks at dark and at 50 % saturation; the spatial variance of
// the averaged image less the residual temporal variance σ²/L.
void measureNonuniformity(Rig& rig, int stack, double tMax, double dnPerSecond, EmvaResult& r) {
  const EmvaStep& sat = r.steps[r.saturationStep];
  r.stackExposure_s = std::min(tMax, 0.5 * (sat.mean_DN - sat.darkMean_DN) / dnPerSecond);
  const Sensor stackSensor = rig.sensorAt(r.stackExposure_s);
  const size_t npx = static_cast<size_t>(rig.w_) * rig.h_;
  auto stackStats = [&](bool lit, std::vector<float>* meanImage) {
    std::vector<double> sum(npx, 0.0), sum2(npx, 0.0);
    for (int k = 0; k < stack; ++k) {
      const RawFrame f = rig.shoot(stackSensor, lit);
      for (size_t p : rig.mask_) sum[p] += f.dn[p], sum2[p] += static_cast<double>(f.dn[p]) * f.dn[p];
    }
    const double L = stack;
    double m = 0, m2 = 0, temporal = 0;
    for (size_t p : rig.mask_) {
      const double mp = sum[p] / L;
      m += mp, m2 += mp * mp;
      temporal += (sum2[p] - L * mp * mp) / (L - 1);
      if (meanImage) meanImage->push_back(static_cast<float>(mp));
    }
    const double N = static_cast<double>(rig.mask_.size());
    m /= N;
    const double spatial = m2 / N - m * m;
    return std::array<double, 3>{m, spatial - temporal / N / L, temporal / N};
  };
  const auto dk = stackStats(false, &r.darkStackMean);
  const auto lt = stackStats(true, nullptr);
  r.dsnu_e = std::sqrt(std::max(0.0, dk[1])) / r.K;
  r.prnu_percent = 100.0 * std::sqrt(std::max(0.0, lt[1] - dk[1])) / (lt[0] - dk[0]);
}

// What the configuration says the results should be: the saturation capacity is the full well
// (or the ADC's top code, if lower); SNRmax and the dynamic range are the closed forms √μe.sat
// and μe.sat / (√(σd² + σq²/K²) + 1/2).
json configuredValues(const SensorDesc& sd, double eta, double shortestExposure_s) {
  const double Kc = sd.K();
  const double maxCode = std::ldexp(1.0, sd.adcBits) - 1.0;
  const double adcSat_e = (maxCode - sd.blackLevel_DN) / Kc;
  const double satC = sd.noise.fullWell ? std::min(sd.fullWell_e, adcSat_e) : adcSat_e;
  const double darkE0 = sd.noise.dark ? sd.darkCurrentAtTemperature_e_per_s() * shortestExposure_s : 0.0;
  const double read = sd.noise.read ? sd.readNoise_e : 0.0;
  const double rowCol = sd.noise.rowColumn ? sd.rowNoise_e * sd.rowNoise_e + sd.columnNoise_e * sd.columnNoise_e : 0.0;
  const double sigmaDc = std::sqrt(read * read + rowCol + darkE0);
  const double sigmaYDarkC_e = std::sqrt(sigmaDc * sigmaDc + 1.0 / 12.0 / (Kc * Kc));
  const double drC = satC / (sigmaYDarkC_e + 0.5);
  return {{"K_DN_per_e", Kc},
          {"quantum_efficiency", eta},
          {"temporal_dark_noise_e", sigmaDc},
          {"saturation_capacity_e", satC},
          {"snr_max_dB", dB(std::sqrt(satC))},
          {"dynamic_range_dB", dB(drC)},
          {"dark_current_e_per_s", sd.noise.dark ? sd.darkCurrentAtTemperature_e_per_s() : 0.0},
          {"dsnu_e", sd.noise.dsnu ? sd.dsnu_e : 0.0},
          {"prnu_percent", sd.noise.prnu ? 100.0 * sd.prnu : 0.0}};
}

// emva.json without its wall time: the operating point, the results, the configured values
// and the photon transfer table.
json emvaJson(const SensorDesc& sd, const CharacterizeOptions& o, const Rig& rig, const EmvaResult& r) {
  json j;
  j["standard"] = kRelease;
  j["method"] = "photon transfer: exposure time varied at constant monochromatic irradiance; K and R fitted from the "
                "first step to 70 % of saturation; saturation where the temporal variance peaks; linearity between 5 % "
                "and 95 % of saturation; DSNU and PRNU from L-frame stacks corrected for the residual temporal variance";
  j["camsim_version"] = CAMSIM_VERSION;
  j["operating_point"] = {{"wavelength_nm", o.wavelength_nm},
                          {"irradiance_W_per_m2", rig.E_},
                          {"exposure_s", {r.steps.front().exposure_s, r.steps.back().exposure_s}},
                          {"steps", static_cast<int>(r.steps.size())},
                          {"frames_per_step", {{"light", 2}, {"dark", 2}}},
                          {"stack_frames", o.stack},
                          {"stack_exposure_s", r.stackExposure_s},
                          {"region_px", {rig.x0_, rig.y0_, rig.w_, rig.h_}},
                          {"channel", sd.cfa == Cfa::Mono ? "mono" : std::string(1, "RGB"[rig.channel_])},
                          {"pixels_analysed", rig.mask_.size()},
                          {"pixel_area_um2", rig.area_ * 1e12},
                          {"temperature_C", sd.temperature_C},
                          {"analogue_gain", sd.analogueGain},
                          {"adc_bits", sd.adcBits},
                          {"black_level_DN", sd.blackLevel_DN},
                          {"seed", o.seed}};
  j["results"] = {{"K_DN_per_e", r.K},
                  {"responsivity_DN_per_photon", r.responsivity},
                  {"quantum_efficiency", r.eta},
                  {"temporal_dark_noise_e", r.sigmaD_e},
                  {"temporal_dark_noise_is_upper_limit", r.sigmaDUpperLimit},
                  {"dark_variance_DN2", r.darkVar_DN2},
                  {"saturation_capacity_e", r.muESat},
                  {"saturation_capacity_photons", r.muPSat},
                  {"snr_max", r.snrMax},
                  {"snr_max_dB", dB(r.snrMax)},
                  {"snr_max_bits", std::log2(r.snrMax)},
                  {"absolute_sensitivity_threshold_photons", r.muPMin},
                  {"absolute_sensitivity_threshold_e", r.muEMin},
                  {"dynamic_range", r.dynamicRange},
                  {"dynamic_range_dB", dB(r.dynamicRange)},
                  {"dynamic_range_bits", std::log2(r.dynamicRange)},
                  {"dark_current_e_per_s", r.darkCurrent_e_per_s},
                  {"dark_current_DN_per_s", r.darkCurrent_DN_per_s},
                  {"dsnu_e", r.dsnu_e},
                  {"prnu_percent", r.prnu_percent},
                  {"linearity_error_percent", r.linearityError_percent}};
  j["configured"] = configuredValues(sd, rig.eta(), r.steps[0].exposure_s);
  json steps = json::array();
  for (const auto& s : r.steps)
    steps.push_back({{"exposure_s", s.exposure_s}, {"photons", s.photons}, {"mean_DN", s.mean_DN}, {"var_DN2", s.var_DN2},
                     {"dark_mean_DN", s.darkMean_DN}, {"dark_var_DN2", s.darkVar_DN2},
                     {"saturated_fraction", s.saturatedFraction}});
  j["steps"] = steps;
  j["saturation_step"] = r.saturationStep;
  j["warnings"] = r.warnings;
  return j;
}

// The photon transfer, SNR and linearity curves.
void writeCurvePlots(const std::function<std::string(const std::string&)>& path, const EmvaResult& r,
                     const LinearityFit& lin) {
  PlotSpec ptc{"Photon transfer", "mu_y - mu_y.dark (DN)", "sigma2_y - sigma2_y.dark (DN^2)", false, false, {}};
  PlotSeries used, rest, fit;
  used.rgb = 0x1f77b4, rest.rgb = 0xb0b0b0, fit.rgb = 0xd62728;
  used.label = "fitted (to 70 % of saturation)", rest.label = "measured";
  fit.style = PlotSeries::Style::Line;
  fit.label = fmt::format("K = {:.5g} DN/e-", r.K);
  for (const auto& s : r.steps) {
    PlotSeries& dst = (s.mean_DN - s.darkMean_DN <= r.ptcFitMaxSignal_DN && &s - &r.steps[0] <= r.saturationStep) ? used : rest;
    dst.x.push_back(s.mean_DN - s.darkMean_DN), dst.y.push_back(s.var_DN2 - s.darkVar_DN2);
  }
  fit.x = {0.0, r.ptcFitMaxSignal_DN}, fit.y = {0.0, r.K * r.ptcFitMaxSignal_DN};
  ptc.series = {rest, used, fit};
  writePlotPng(path("ptc.png"), ptc);

  PlotSpec snr{"SNR", "mu_p (photons per pixel)", "SNR", true, true, {}};
  PlotSeries meas, model, ideal;
  meas.rgb = 0x1f77b4, meas.label = "measured";
  model.style = ideal.style = PlotSeries::Style::Line;
  model.rgb = 0xd62728, model.label = "EMVA model from the fitted values";
  ideal.rgb = 0x2ca02c, ideal.label = "ideal sensor (sqrt mu_p)";
  for (int i = 0; i <= r.saturationStep; ++i) {
    const EmvaStep& s = r.steps[i];
    if (s.photons <= 0 || s.var_DN2 <= 0) continue;
    meas.x.push_back(s.photons), meas.y.push_back((s.mean_DN - s.darkMean_DN) / std::sqrt(s.var_DN2));
  }
  const double pLo = std::max(1e-2, 0.3 * r.muPMin);
  for (int k = 0; k <= 100; ++k) {
    const double p = pLo * std::pow(r.muPSat / pLo, k / 100.0);
    const double e = r.eta * p;
    model.x.push_back(p), model.y.push_back(e / std::sqrt(r.darkVar_DN2 / (r.K * r.K) + e));
    ideal.x.push_back(p), ideal.y.push_back(std::sqrt(p));
  }
  snr.series = {ideal, model, meas};
  writePlotPng(path("snr.png"), snr);

  PlotSpec linp{"Linearity", "mu_p (photons per pixel)", "mu_y - mu_y.dark (DN)", false, false, {}};
  PlotSeries lm, lf;
  lm.rgb = 0x1f77b4, lm.label = "measured";
  lf.style = PlotSeries::Style::Line, lf.rgb = 0xd62728;
  lf.label = fmt::format("fit 5-95 %: R = {:.5g} DN/photon", lin.line.slope);
  for (const auto& s : r.steps) lm.x.push_back(s.photons), lm.y.push_back(s.mean_DN - s.darkMean_DN);
  if (!lin.x.empty()) lf.x = {0.0, r.muPSat}, lf.y = {lin.line.intercept, lin.line.intercept + lin.line.slope * r.muPSat};
  linp.series = {lm, lf};
  writePlotPng(path("linearity.png"), linp);
}

// The deviation from linearity and the histogram of the averaged dark image.
void writeResidualPlots(const std::function<std::string(const std::string&)>& path, const EmvaResult& r,
                        const LinearityFit& lin, int stack) {
  PlotSpec dev{fmt::format("Deviation from linearity (LE = {:.3g} %)", r.linearityError_percent), "mu_p (photons per pixel)",
               "deviation (%)", false, false, {}};
  PlotSeries dv;
  dv.rgb = 0x1f77b4, dv.x = lin.x, dv.y = lin.deviation;
  dev.series = {dv};
  writePlotPng(path("linearity_deviation.png"), dev);

  PlotSpec hist{"Dark signal (L-frame average)", "mean dark signal (DN)", "pixels", false, true, {}};
  PlotSeries hb;
  hb.style = PlotSeries::Style::Bars, hb.rgb = 0x555555;
  if (!r.darkStackMean.empty()) {
    const auto [mn, mx] = std::minmax_element(r.darkStackMean.begin(), r.darkStackMean.end());
    const int bins = 96;
    // Averages of L integer codes fall on multiples of 1/L DN: bins are whole multiples of it.
    const double q = 1.0 / stack;
    const double width = std::max(1.0, std::ceil(static_cast<double>(*mx - *mn) / bins / q)) * q;
    const double lo = *mn - 0.5 * q;
    std::vector<double> count(bins, 0.0);
    for (float v : r.darkStackMean) count[std::clamp(static_cast<int>((v - lo) / width), 0, bins - 1)] += 1;
    for (int b = 0; b < bins; ++b) hb.x.push_back(lo + (b + 0.5) * width), hb.y.push_back(count[b]);
  }
  hist.series = {hb};
  writePlotPng(path("dark_histogram.png"), hist);
}

// report.html: self-contained (plots inlined as data URIs), so it opens with no network.
std::string reportHtml(const json& j, const EmvaResult& r, const Rig& rig, const CharacterizeOptions& o,
                       const SensorDesc& sd, const std::function<std::string(const std::string&)>& path) {
  struct Row {
    const char* name;
    const char* key;
    const char* unit;
  };
  const Row rows[] = {{"System gain K", "K_DN_per_e", "DN/e⁻"},
                      {"Quantum efficiency η", "quantum_efficiency", ""},
                      {"Temporal dark noise σd", "temporal_dark_noise_e", "e⁻"},
                      {"Saturation capacity μe.sat", "saturation_capacity_e", "e⁻"},
                      {"SNRmax", "snr_max_dB", "dB"},
                      {"Dynamic range", "dynamic_range_dB", "dB"},
                      {"Dark current", "dark_current_e_per_s", "e⁻/s"},
                      {"DSNU", "dsnu_e", "e⁻"},
                      {"PRNU", "prnu_percent", "%"}};
  std::ostringstream h;
  h << "<!DOCTYPE html>\n<html lang=\"en\"><head><meta charset=\"utf-8\"><title>camsim EMVA 1288 report</title>\n"
       "<style>body{font-family:sans-serif;max-width:960px;margin:2em auto;color:#222}"
       "table{border-collapse:collapse}td,th{border:1px solid #bbb;padding:4px 10px;text-align:right}"
       "th{background:#eee}td:first-child{text-align:left}img{max-width:100%}</style></head><body>\n";
  h << "<h1>EMVA 1288 characterization of the simulated camera</h1>\n";
  h << fmt::format("<p>Method: {}. Equations of {}.</p>\n", j["method"].get<std::string>(), kRelease);
  h << fmt::format("<p>Operating point: {:g} nm, {:.4g} W/m², exposure {:.4g} s to {:.4g} s in {} steps; region {}×{} px "
                   "at ({}, {}), {} pixels of channel {}; {:g} °C; analogue gain {:g}; {} bits; black level {:g} DN; "
                   "stacks of {} frames at {:.4g} s. camsim {}.</p>\n",
                   o.wavelength_nm, rig.E_, r.steps.front().exposure_s, r.steps.back().exposure_s, r.steps.size(), rig.w_,
                   rig.h_, rig.x0_, rig.y0_, rig.mask_.size(), j["operating_point"]["channel"].get<std::string>(),
                   sd.temperature_C, sd.analogueGain, sd.adcBits, sd.blackLevel_DN, o.stack, r.stackExposure_s,
                   CAMSIM_VERSION);
  h << "<table><tr><th>quantity</th><th>measured</th><th>configured</th><th>difference</th><th>unit</th></tr>\n";
  for (const Row& row : rows) {
    const double m = j["results"][row.key].get<double>(), c = j["configured"][row.key].get<double>();
    const bool isDb = std::string(row.unit) == "dB";
    const std::string diff = isDb ? fmt::format("{:+.3f} dB", m - c)
                             : c != 0 ? fmt::format("{:+.2f} %", 100.0 * (m - c) / c)
                                      : fmt::format("{:+.3g}", m - c);
    h << fmt::format("<tr><td>{}</td><td>{:.5g}</td><td>{:.5g}</td><td>{}</td><td>{}</td></tr>\n", row.name, m, c, diff,
                     row.unit);
  }
  h << fmt::format("<tr><td>Absolute sensitivity threshold</td><td>{:.4g} photons ({:.4g} e⁻)</td><td></td><td></td><td></td></tr>\n",
                   r.muPMin, r.muEMin);
  h << fmt::format("<tr><td>Linearity error LE</td><td>{:.3g}</td><td></td><td></td><td>%</td></tr>\n",
                   r.linearityError_percent);
  h << "</table>\n";
  if (!r.warnings.empty()) {
    h << "<h2>Warnings</h2><ul>\n";
    for (const auto& w : r.warnings) h << "<li>" << w << "</li>\n";
    h << "</ul>\n";
  }
  for (const char* png : {"ptc.png", "snr.png", "linearity.png", "linearity_deviation.png", "dark_histogram.png"})
    h << "<h2>" << png << "</h2><img alt=\"" << png << "\" src=\"data:image/png;base64," << base64(readFile(path(png)))
      << "\">\n";
  h << "<p>Configured values are those of the sensor section; the configured saturation capacity is the full well (or "
       "the ADC's top code, if lower), and the configured SNRmax and dynamic range are the closed forms √μe.sat and "
       "μe.sat / (√(σd² + σq²/K²) + 1/2).</p>\n</body></html>\n";
  return h.str();
}

void writeText(const std::string& path, const std::string& text, const char* name) {
  std::ofstream f(path);
  f << text;
  if (!f) throw RunError(std::string("cannot write ") + name);
}

}  // namespace

EmvaResult runCharacterize(const Config& cfg, const CharacterizeOptions& o) {
  checkOptions(o);
  std::unique_ptr<OutputDir> out;
  out = openOutputFolder(o.outDir);
  const auto t0 = std::chrono::steady_clock::now();
  Rig rig(cfg, o);
  EmvaResult r;
  const double tHalf = findSaturation(rig, o.irradiance_W_per_m2 > 0 ? o.irradiance_W_per_m2 : 0.01);
  const double tMax = 1.2 * tHalf;
  acquire(rig, o.steps, tMax, r);
  const double dnPerSecond = analysePhotonTransfer(r);
  const LinearityFit lin = fitLinearity(r);
  measureNonuniformity(rig, o.stack, tMax, dnPerSecond, r);
  json j = emvaJson(cfg.sensor, o, rig, r);

  std::map<std::string, std::string> staged;
  auto path = [&](const std::string& name) {
    auto it = staged.find(name);
    if (it == staged.end()) it = staged.emplace(name, out->stage(name)).first;
    return it->second;
  };
  try {
    writeCurvePlots(path, r, lin);
    writeResidualPlots(path, r, lin, o.stack);
    j["wall_seconds"] = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    requireFiniteJson(j, "emva.json");
    writeText(path("emva.json"), j.dump(2, ' ', false, json::error_handler_t::replace) + "\n", "emva.json");
    writeText(path("report.html"), reportHtml(j, r, rig, o, cfg.sensor, path), "report.html");
    commitOutputFolder(*out, o.outDir);
  } catch (const std::runtime_error& e) {
    throw ConfigError(fmt::format("--out {}: {}", o.outDir, e.what()));
  }
  return r;
}

}  // namespace camsim
