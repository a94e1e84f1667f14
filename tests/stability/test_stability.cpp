// The stability suite: every config in configs/stability/ rendered and exposed end to end, with
// the invariants physics guarantees checked per case (finite and non-negative everywhere, DN in
// range, mean DN monotone in exposure and gain, deterministic across thread counts, a finite
// metadata.json, energy, and
// convergence to the analytic limits where there is one). It writes the table of cases to
// stability.md in the build folder and checks that docs/stability.md is that table; with
// CAMSIM_UPDATE_DOCS=1 (scripts/stability-report) it rewrites docs/stability.md instead.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fmt/format.h>
#include <fstream>
#include <functional>
#include <regex>
#include <set>
#include <sstream>
#include <unistd.h>

#include <nlohmann/json.hpp>

#include "sensor/sensor.h"
#include "sim/config.h"
#include "sim/frame.h"
#include "sim/pipeline.h"
#include "core/photometry.h"
#include "core/spectrum.h"

namespace camsim {
namespace {

namespace fs = std::filesystem;

const fs::path kCases = fs::path(CAMSIM_SOURCE_DIR) / "configs" / "stability";

struct Frame {
  Config cfg;
  FrameJob job;
  IrradianceImage img;
  RenderStats stats;
};

// The case's frame through the frame job, as camsim render makes it.
Frame render(const Config& cfg, int threads) {
  Frame f{cfg, makeFrameJob(cfg), {}, {}};
  RenderedFrame r = renderFrame(f.job, threads);
  f.img = std::move(r.image);
  f.stats = r.stats;
  return f;
}

Sensor sensorFor(const Frame& f, const SensorDesc& d) { return Sensor(d, f.cfg.pixels, f.job.grid()); }

// The sensor stage on the frame; `electrons`, when given, receives the expected electrons.
RawFrame shoot(const Sensor& s, const Frame& f, uint64_t frameSeed, int threads, std::vector<float>* electrons) {
  ExposedFrame x = exposeFrame(s, f.img, frameSeed, threads, electrons != nullptr);
  if (electrons) *electrons = std::move(x.electrons);
  return std::move(x.raw);
}

double meanOf(const std::vector<uint16_t>& v) {
  double s = 0;
  for (auto x : v) s += x;
  return s / v.size();
}

double meanIrradiance(const IrradianceImage& img) {
  double s = 0;
  for (size_t p = 0; p < img.pixels(); ++p) s += img.totalIrradiance(p);
  return s / img.pixels();
}

double centreIrradiance(const IrradianceImage& img) {
  // The mean of the central 2×2 (or 1×1) pixels.
  const int x0 = (img.width - 1) / 2, y0 = (img.height - 1) / 2;
  double s = 0;
  int n = 0;
  for (int y = y0; y <= img.height / 2; ++y)
    for (int x = x0; x <= img.width / 2; ++x) s += img.totalIrradiance(static_cast<size_t>(y) * img.width + x), ++n;
  return s / n;
}

// The pinhole camera equation for a uniform radiance field, on axis: E = π·L·T/(4N²(1+m)²).
double cameraEquation(double L, double N) { return M_PI * L / (4.0 * N * N); }

struct Outcome {
  std::vector<std::string> checks;  // what was checked, for the table
  std::string detail;               // the numbers
  bool ok = true;
};

struct Case {
  std::string name;
  bool refused = false;  // the config must be refused with a clear message
  std::function<void(const Frame&, Outcome&)> extra;
};

#define CHECK_OR_FAIL(cond, what)              \
  do {                                         \
    const bool c_ = (cond);                    \
    EXPECT_TRUE(c_) << out.checks.back() << ": " << (what); \
    if (!c_) out.ok = false;                   \
  } while (0)

void expectNear(Outcome& out, const std::string& label, double got, double want, double relTol) {
  out.checks.push_back(label);
  const double rel = want != 0 ? std::abs(got / want - 1.0) : std::abs(got);
  CHECK_OR_FAIL(rel <= relTol, fmt::format("{} = {:.6g}, expected {:.6g} (±{:g} %)", label, got, want, 100 * relTol));
  out.detail += fmt::format("{}: {:.4g} vs {:.4g}; ", label, got, want);
}

// The invariants every case that renders gets.
Outcome checkGeneric(const Frame& f, const Frame& f1thread) {
  Outcome out;
  const SensorDesc& d = f.cfg.sensor;
  // 1. No NaN or Inf (and nothing negative) in the irradiance, its variance, the electrons.
  out.checks.push_back("finite, non-negative");
  bool finite = true;
  for (float v : f.img.E) finite = finite && std::isfinite(v) && v >= 0;
  for (float v : f.img.variance) finite = finite && std::isfinite(v) && v >= 0;
  finite = finite && std::isfinite(f.stats.meanRelativeStdError);
  const Sensor s = sensorFor(f, d);
  std::vector<float> meanE;
  const RawFrame raw = shoot(s, f, d.frameSeed.value_or(f.cfg.render.seed), 2, &meanE);
  for (float v : meanE) finite = finite && std::isfinite(v) && v >= 0;
  CHECK_OR_FAIL(finite, "NaN, Inf or a negative value");
  // 2. DN within [0, 2^bits − 1].
  out.checks.push_back("DN in [0, 2^bits − 1]");
  const double maxDn = std::ldexp(1.0, d.adcBits) - 1.0;
  bool inRange = true;
  for (uint16_t v : raw.dn) inRange = inRange && v <= maxDn;
  CHECK_OR_FAIL(inRange, "a DN above the top code");
  // 3. The mean DN (its expectation: the noise terms off) is monotone in exposure and in gain.
  out.checks.push_back("mean DN monotone in exposure and gain");
  SensorDesc q = d;
  q.noise = SensorDesc::Switches{false, false, false, false, false, false, true};
  double prev = -1;
  bool monotone = true;
  for (double k : {0.25, 1.0, 4.0}) {
    SensorDesc e = q;
    e.exposureTime_s = std::clamp(d.exposureTime_s * k, 1e-9, 1e3);
    const double m = meanOf(shoot(sensorFor(f, e), f, 1, 1, nullptr).dn);
    monotone = monotone && m >= prev;
    prev = m;
  }
  prev = -1;
  for (double g : {1.0, 4.0, 64.0}) {
    SensorDesc e = q;
    e.analogueGain = std::min(1e4, d.analogueGain * g);
    const double m = meanOf(shoot(sensorFor(f, e), f, 1, 1, nullptr).dn);
    monotone = monotone && m >= prev;
    prev = m;
  }
  CHECK_OR_FAIL(monotone, "the mean DN fell as exposure or gain rose");
  // 4. Deterministic across thread counts: irradiance and raw frame bit-identical.
  out.checks.push_back("identical with 1 and 2 threads");
  const RawFrame raw1 = shoot(sensorFor(f1thread, d), f1thread, d.frameSeed.value_or(f.cfg.render.seed), 1, nullptr);
  CHECK_OR_FAIL(f.img.E == f1thread.img.E && raw.dn == raw1.dn, "the frame depends on the thread count");
  // 5. metadata.json of the same config through the whole pipeline: no null (how a NaN or an
  // Inf would be written), every number finite.
  out.checks.push_back("metadata.json finite");
  {
    const fs::path dir = fs::temp_directory_path() / fmt::format("camsim_stab_{}", ::getpid());
    fs::remove_all(dir);
    RunOptions ro;
    ro.outDir = dir.string();
    ro.threads = 2;
    runRender(f.cfg, ro);
    std::ifstream mf(dir / "metadata.json");
    const nlohmann::json meta = nlohmann::json::parse(mf);
    std::function<bool(const nlohmann::json&)> clean = [&](const nlohmann::json& j) {
      if (j.is_null()) return false;
      if (j.is_number_float()) return std::isfinite(j.get<double>());
      if (j.is_structured())
        for (const auto& v : j) if (!clean(v)) return false;
      return true;
    };
    CHECK_OR_FAIL(clean(meta), "a null, NaN or Inf in metadata.json");
    fs::remove_all(dir);
  }
  double eMax = 0, eMinPos = 1e300;
  for (size_t p = 0; p < f.img.pixels(); ++p) {
    const double e = f.img.totalIrradiance(p);
    eMax = std::max(eMax, e);
    if (e > 0) eMinPos = std::min(eMinPos, e);
  }
  double eMean = 0;
  for (float v : meanE) eMean += v;
  eMean /= meanE.size();
  out.detail = fmt::format("E {:.3g}…{:.3g} W/m²; {:.3g} e⁻/px; {:.1f} DN mean; ", eMinPos > 1e299 ? 0.0 : eMinPos, eMax, eMean,
                           meanOf(raw.dn));
  return out;
}

Config load(const std::string& name, std::vector<Override> ov = {}) {
  return loadConfigFile((kCases / (name + ".yaml")).string(), ov);
}

// The reference of the scale cases, rendered once: the same seeds, so only float precision
// at 10⁻³ and 10⁴ m can differ (measured: 4 digits equal).
double scale1mMeanE() {
  static const double e = meanIrradiance(render(load("scale_1m"), 2).img);
  return e;
}

const std::vector<Case>& cases() {
  static const std::vector<Case> all = {
      {"radiance_range", false, [](const Frame& f, Outcome& out) {
         double eMax = 0, eMin = 1e300;
         for (size_t p = 0; p < f.img.pixels(); ++p) {
           const double e = f.img.totalIrradiance(p);
           eMax = std::max(eMax, e);
           if (e > 0) eMin = std::min(eMin, e);
         }
         out.checks.push_back("irradiance spans ≥ 10¹² in one frame");
         CHECK_OR_FAIL(eMax / eMin >= 1e12, fmt::format("span {:.3g}", eMax / eMin));
       }},
      {"starlight", false, {}},
      {"direct_sun", false, {}},
      {"exposure_1us", false, {}},
      {"exposure_10s", false, {}},
      {"full_well_100", false, {}},
      {"full_well_1e6", false, {}},
      {"adc_8bit", false, {}},
      {"adc_16bit", false, {}},
      {"gain_64", false, {}},
      {"f0.95", false, {}},
      {"f64", false, [](const Frame& f, Outcome& out) {
         // The thin lens at f/64 converges to the pinhole at f/64 (its limit).
         Config pin = load("f64", {{"camera.model", "pinhole", "test"}});
         const Frame p = render(pin, 2);
         // The same seeds and one band: only the aperture sampling differs (measured 4 digits equal).
         expectNear(out, "thin lens / pinhole mean E", meanIrradiance(f.img), meanIrradiance(p.img), 0.005);
       }},
      {"focus_near_f", false, [](const Frame& f, Outcome& out) {
         // A uniform radiance field through the thin lens at magnification m: E ∝ 1/(1+m)²
         // (docs/config.md), against the same lens focused at infinity.
         const double m = 0.0080008 / (0.0080008 - 0.008) - 1.0;  // m = v/s = f/(s − f) = s/(s − f) − 1
         const Frame inf = render(load("focus_near_f", {{"camera.focus_distance_m", "infinity", "test"}}), 2);
         expectNear(out, "E(m) / E(∞) = 1/(1+m)²", centreIrradiance(f.img) / centreIrradiance(inf.img),
                    1.0 / ((1.0 + m) * (1.0 + m)), 0.01);  // measured −0.44 %
         out.detail += fmt::format("magnification {:.0f}; ", m);
       }},
      {"object_inside_f", false, {}},
      {"infinity_near_object", false, {}},
      {"fisheye_170", false, [](const Frame& f, Outcome& out) {
         // The central pixels' centres sit 2° off axis (74 µm pixels, f = 1 mm): cos⁴ and the
         // equidistant projection's area factor take 0.7 % off the on-axis value.
         expectNear(out, "centre E = πL/(4N²)", centreIrradiance(f.img), cameraEquation(0.5, 2.8), 0.01);
         out.checks.push_back("corners (85° off axis) lit");
         CHECK_OR_FAIL(f.img.totalIrradiance(0) > 0, "corner pixel dark");
       }},
      {"grazing", false, [](const Frame& f, Outcome& out) {
         // E_plane = 1000 W/m² · 1e-6, L = ρE/π, E_focal = πL/(4N²) on axis.
         // Direct light from a directional source carries no Monte Carlo noise; the central
         // pixels are 0.07° off axis.
         expectNear(out, "centre E", centreIrradiance(f.img), cameraEquation(0.5 * 1000 * 1e-6 / M_PI, 2.8), 0.005);
       }},
      {"scale_1mm", false, [](const Frame& f, Outcome& out) {
         expectNear(out, "mean E / the 1 m scene's", meanIrradiance(f.img), scale1mMeanE(), 0.005);
       }},
      {"scale_1m", false, {}},
      {"scale_10km", false, [](const Frame& f, Outcome& out) {
         expectNear(out, "mean E / the 1 m scene's", meanIrradiance(f.img), scale1mMeanE(), 0.005);
       }},
      {"coplanar", false, [](const Frame& f, Outcome& out) {
         // Whichever coplanar surface is hit, no pixel can be brighter than the white (0.9) plane
         // under the light: E ≤ π·(0.9·E_light·cos 45°/π)/(4N²), E_light = 1000 lx / K(flat).
         const double K = luminousEfficacy_lmPerW(Spectrum::constant(1.0), 380, 730);
         const double bound = cameraEquation(0.9 * (1000.0 / K) * std::cos(M_PI / 4) / M_PI, 2.8);
         double mx = 0;
         for (size_t p = 0; p < f.img.pixels(); ++p) mx = std::max<double>(mx, f.img.totalIrradiance(p));
         out.checks.push_back("no pixel brighter than the albedo-0.9 plane allows (+1 %)");
         CHECK_OR_FAIL(mx <= 1.01 * bound, fmt::format("max E {:.4g} against {:.4g}", mx, bound));
         out.detail += fmt::format("max E {:.4g} ≤ {:.4g}; ", mx, bound);
       }},
      {"point_light_1um", false, {}},
      {"camera_inside_object", false, [](const Frame& f, Outcome& out) {
         out.checks.push_back("no light reaches a camera inside a closed object");
         CHECK_OR_FAIL(meanIrradiance(f.img) == 0.0, "light inside");
       }},
      {"phong_1e5", false, {}},
      {"tiny_bright_light", false, {}},
      {"furnace_64", false, [](const Frame& f, Outcome& out) {
         // Albedo 1 in a uniform environment: every pixel sees radiance L, so the frame's
         // irradiance is the camera equation's; more would be energy created.
         double s = 0, want = 0;
         for (size_t p = 0; p < f.img.pixels(); ++p) s += f.img.totalIrradiance(p);
         const Frame empty = render(load("furnace_64", {{"objects", "[]", "test"}}), 2);
         for (size_t p = 0; p < empty.img.pixels(); ++p) want += empty.img.totalIrradiance(p);
         expectNear(out, "furnace E / environment-only E", s / want, 1.0, 0.01);
       }},
      {"poisson_1e-9", false, [](const Frame& f, Outcome& out) {
         const Sensor s = sensorFor(f, f.cfg.sensor);
         std::vector<float> e;
         shoot(s, f, 1, 1, &e);
         double m = 0;
         for (float v : e) m += v;
         m /= e.size();
         out.checks.push_back("mean electrons ≤ 1e-6 and > 0");
         CHECK_OR_FAIL(m > 0 && m <= 1e-6, fmt::format("{:.3g} e⁻", m));
       }},
      {"poisson_1e12", false, [](const Frame& f, Outcome& out) {
         // EMVA mean: μy = K(η·μp + μd) + black, here ≈ K·μe + black with μe ≈ 1e11.
         const SensorDesc& d = f.cfg.sensor;
         const Sensor s = sensorFor(f, d);
         std::vector<float> e;
         const RawFrame raw = shoot(s, f, 1, 1, &e);
         double me = 0;
         for (float v : e) me += v;
         me /= e.size();
         out.checks.push_back("mean electrons above 1e10");
         CHECK_OR_FAIL(me > 1e10, fmt::format("{:.3g} e⁻", me));
         expectNear(out, "mean DN = K·μe + black", meanOf(raw.dn), d.K() * me + d.blackLevel_DN, 0.001);
       }},
      {"full_well_1", false, [](const Frame& f, Outcome& out) {
         const SensorDesc& d = f.cfg.sensor;
         SensorDesc q = d;
         q.noise.read = false;
         const RawFrame raw = shoot(sensorFor(f, q), f, 1, 1, nullptr);
         out.checks.push_back("DN ≤ K·1 e⁻ + black");
         uint16_t mx = 0;
         for (auto v : raw.dn) mx = std::max(mx, v);
         CHECK_OR_FAIL(mx <= std::nearbyint(d.K() * 1.0 + d.blackLevel_DN), fmt::format("max DN {}", mx));
       }},
      {"dark_80C", false, [](const Frame& f, Outcome& out) {
         const SensorDesc& d = f.cfg.sensor;
         const double expect = 10.0 * std::exp2((80.0 - 25.0) / 6.5) * 1.0;
         const Sensor s = sensorFor(f, d);
         expectNear(out, "dark electrons = I·2^(ΔT/6.5 K)·t", s.meanDarkElectrons(), expect, 1e-12);
         const RawFrame raw = shoot(s, f, 1, 1, nullptr);
         // Shot noise of the mean over 768 pixels of 3525 e⁻: 0.06 %; rounding to DN adds less.
         expectNear(out, "mean DN (EMVA: K·μd + black)", meanOf(raw.dn), d.K() * expect + d.blackLevel_DN, 0.005);
       }},
      {"noise_off", false, [](const Frame& f, Outcome& out) {
         const SensorDesc& d = f.cfg.sensor;
         const Sensor s = sensorFor(f, d);
         std::vector<float> e;
         const RawFrame a = shoot(s, f, 1, 2, &e), b = shoot(s, f, 999, 1, nullptr);
         out.checks.push_back("exact: DN = round(K·μe + black), the same for any seed");
         bool exact = a.dn == b.dn;
         for (size_t p = 0; p < e.size(); ++p)
           exact = exact && a.dn[p] == std::clamp(std::nearbyint(d.K() * std::min<double>(e[p], d.fullWell_e) + d.blackLevel_DN), 0.0, 4095.0);
         CHECK_OR_FAIL(exact, "noise crept in");
       }},
      {"sensor_1x1", false, {}},
      {"sensor_8192", true, {}},
      {"emva_flat_field", false, [](const Frame& f, Outcome& out) {
         // The camera equation on axis, then the EMVA 1288 mean and temporal variance:
         // μy = K(ημp + μd) + black, σ²y = K²σd² + σq² + K(μy − μy.dark), from a frame pair.
         expectNear(out, "centre E = πL/(4N²)", centreIrradiance(f.img), cameraEquation(0.5, 4.0), 0.001);
         const SensorDesc& d = f.cfg.sensor;
         const Sensor s = sensorFor(f, d);
         std::vector<float> e;
         const RawFrame a = shoot(s, f, 11, 2, &e), b = shoot(s, f, 12, 2, nullptr);
         double me = 0, sd = 0, sd2 = 0;
         for (float v : e) me += v;
         me /= e.size();
         for (size_t p = 0; p < a.dn.size(); ++p) {
           const double diff = double(a.dn[p]) - b.dn[p];
           sd += diff, sd2 += diff * diff;
         }
         const double n = a.dn.size(), var = 0.5 * (sd2 / n - (sd / n) * (sd / n));
         const double K = d.K(), muY = 0.5 * (meanOf(a.dn) + meanOf(b.dn));
         expectNear(out, "EMVA mean DN", muY, K * me + d.blackLevel_DN, 0.002);
         // σd² is the read noise and the dark current's shot noise; μy.dark = K·μd + black.
         const double mud = s.meanDarkElectrons(), muDark = K * mud + d.blackLevel_DN;
         const double wantVar = K * K * (d.readNoise_e * d.readNoise_e + mud) + 1.0 / 12.0 + K * (muY - muDark);
         // 4096 pixels: the variance of a frame pair has a relative standard error of √(2/4096) ≈ 2.2 %.
         expectNear(out, "EMVA temporal variance", var, wantVar, 0.08);
       }},
  };
  return all;
}

std::string stressOf(const std::string& name) {
  std::ifstream f(kCases / (name + ".yaml"));
  std::string title, stress;
  std::getline(f, title);
  std::getline(f, stress);
  const std::string prefix = "# Stresses: ";
  return stress.rfind(prefix, 0) == 0 ? stress.substr(prefix.size()) : stress;
}

}  // namespace

TEST(Stability, EveryCaseHoldsItsInvariants) {
  // Every config in configs/stability/ is a case here, and every case a config there.
  std::set<std::string> files, listed;
  for (const auto& e : fs::directory_iterator(kCases))
    if (e.path().extension() == ".yaml") files.insert(e.path().stem().string());
  for (const Case& c : cases()) listed.insert(c.name);
  EXPECT_EQ(files, listed);

  std::ostringstream md;
  md << "# Stability report\n\n"
        "Generated by `tests/stability/test_stability.cpp` (`build/tests/stability/camsim_stability_tests`; "
        "`bash scripts/stability-report` rewrites this file). Every case is a config in `configs/stability/`, "
        "rendered and exposed end to end; run one with `camsim render configs/stability/NAME.yaml --out DIR`.\n\n"
        "Every case that renders is checked for: no NaN, Inf or negative value in the irradiance, its variance or the "
        "electrons; DN within [0, 2^bits − 1]; the mean DN (its expectation, noise terms off) non-decreasing over "
        "exposure ×¼, ×1, ×4 and gain ×1, ×4, ×64; a bit-identical frame with 1 and 2 threads; and a metadata.json "
        "(from the whole render pipeline) with no null, NaN or Inf. The cases add the checks in the third column.\n\n"
        "| case | stresses | checks beyond the five above | result | measured |\n|---|---|---|---|---|\n";
  for (const Case& c : cases()) {
    SCOPED_TRACE(c.name);
    Outcome out;
    if (c.refused) {
      out.checks.push_back("refused up front with a clear error");
      std::string msg;
      try {
        load(c.name);
      } catch (const ConfigError& e) {
        msg = e.what();
      }
      const bool ok = msg.find("sensor.resolution_px") != std::string::npos && msg.find("memory_limit_MiB") != std::string::npos;
      EXPECT_TRUE(ok) << msg;
      out.ok = ok;
      out.detail = msg.substr(msg.find("sensor.resolution_px"));
      out.detail = std::regex_replace(out.detail, std::regex(R"(^.*?: a )"), "a ");
    } else {
      const Config cfg = load(c.name);
      const Frame f = render(cfg, 2), f1 = render(cfg, 1);
      out = checkGeneric(f, f1);
      const size_t generic = out.checks.size();
      if (c.extra) c.extra(f, out);
      out.checks.erase(out.checks.begin(), out.checks.begin() + generic);
    }
    std::string checks;
    for (const auto& k : out.checks) checks += (checks.empty() ? "" : "; ") + k;
    std::string detail = out.detail;
    while (!detail.empty() && (detail.back() == ' ' || detail.back() == ';')) detail.pop_back();
    md << fmt::format("| [`{0}`](../configs/stability/{0}.yaml) | {1} | {2} | {3} | {4} |\n", c.name, stressOf(c.name),
                      checks.empty() ? "–" : checks, out.ok ? "pass" : "**FAIL**", detail);
  }
  const std::string report = md.str();
  { std::ofstream(fs::path(CAMSIM_BINARY_DIR) / "stability.md") << report; }
  const fs::path doc = fs::path(CAMSIM_SOURCE_DIR) / "docs" / "stability.md";
  if (const char* u = std::getenv("CAMSIM_UPDATE_DOCS"); u && std::string(u) == "1") {
    std::ofstream(doc) << report;
    return;
  }
  // docs/stability.md must be this table: the same cases, checks and results (the measured
  // numbers may differ in the last digits between machines, so that column is not compared).
  auto skeleton = [](const std::string& text) {
    std::string s;
    std::istringstream in(text);
    for (std::string line; std::getline(in, line);) {
      if (line.rfind("| [`", 0) == 0) line = line.substr(0, line.rfind(" | ", line.size() - 3));
      s += line + "\n";
    }
    return s;
  };
  std::ifstream f(doc);
  std::stringstream ss;
  ss << f.rdbuf();
  EXPECT_EQ(skeleton(ss.str()), skeleton(report)) << "docs/stability.md is stale: run bash scripts/stability-report";
}

}  // namespace camsim
