// Shared helpers for the test suites: scenes from YAML text, quick renders.
#pragma once

#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <algorithm>
#include <array>
#include <cmath>
#include <memory>
#include <sstream>
#include <string>

#include "core/colour_chart.h"
#include "core/pixel_array.h"
#include "core/spectrum.h"
#include "optics/camera.h"
#include "render/frame_job.h"
#include "scene/scene.h"
#include "sensor/sensor.h"
#include "sim/config.h"
#include "sim/frame.h"

namespace camsim::test {

/// ColorChecker patch p (Ohta 1997 reflectance) as a spectrum.
inline Spectrum chartPatch(int p) {
  Spectrum::Tabulated t;
  for (int i = 0; i < chart::kSamples; ++i) {
    t.nm.push_back(chart::kStart_nm + i * chart::kStep_nm);
    t.value.push_back(chart::kColorCheckerOhta[p].reflectance[i]);
  }
  return Spectrum(t);
}

/// CIE 1931 XYZ of a reflectance under D65 (1 nm steps over 380–730 nm), the perfect white at Y = 1.
inline std::array<double, 3> xyzUnderD65(const Spectrum& reflectance) {
  double X = 0, Y = 0, Z = 0, Yw = 0;
  for (double nm = 380; nm <= 730; nm += 1) {
    const double e = cieD65(nm);
    Yw += e * cieY(nm);
    X += e * reflectance.eval(nm) * cieX(nm);
    Y += e * reflectance.eval(nm) * cieY(nm);
    Z += e * reflectance.eval(nm) * cieZ(nm);
  }
  return {X / Yw, Y / Yw, Z / Yw};
}

/// CIE 1976 L*a*b* of XYZ against the D65 white (CIE 15:2004).
inline std::array<double, 3> labD65(const std::array<double, 3>& xyz) {
  const double n[3] = {0.95047, 1.0, 1.08883};
  double f[3];
  for (int i = 0; i < 3; ++i) {
    const double t = xyz[i] / n[i];
    f[i] = t > 216.0 / 24389 ? std::cbrt(t) : (24389.0 / 27 * t + 16) / 116;
  }
  return {116 * f[1] - 16, 500 * (f[0] - f[1]), 200 * (f[1] - f[2])};
}

/// The ColorChecker filling the view of a long lens (cos⁴ falloff < 0.02 %), under a uniform D65
/// sky, through a 240×160 Bayer sensor with the built-in R, G, B curves, an IR-cut and noise.
inline constexpr const char* kColourChartScene = R"(
render: {spp: 64}
camera: {model: pinhole, position_m: [0, 0, 0], look_at_m: [0, 1, 0], focal_length_mm: 35, f_number: 4}
sensor: {resolution_px: [240, 160], pixel_pitch_um: 3.45, cfa: RGGB, exposure_time_ms: 10,
         ir_cut: {tabulated: [[380, 0.0], [400, 0.9], [640, 0.92], [660, 0.5], [680, 0.05], [730, 0.0]]},
         full_well_e: 10500, system_gain_DN_per_e: 0.39, adc_bits: 12, black_level_DN: 64, read_noise_e: 2.3}
materials: {chart: {type: lambert, albedo: {colour_chart: {surround: 0.03}}}}
objects: [{shape: rectangle, size_m: [0.023657, 0.015771], material: chart, transform: {rotate_deg: [90, 0, 0], translate_m: [0, 1, 0]}}]
lights: [{type: environment, radiance_W_per_sr_m2: 2.7, spectrum: {cie: D65}}]
)";

/// \brief A rendered ColorChecker against Ohta's reflectances under D65. `linearSrgbAt(x, y)`
/// gives a pixel's linear sRGB (IEC 61966-2-1 primaries); the chart fills a 240×160 frame in
/// 6×4 patches of 40 px, each measured over its central 20×20 px; the exposure is normalised
/// once on the white patch's Y.
struct ChartScore {
  std::array<double, 24> deltaE{};  ///< ΔE*ab per patch
  std::array<double, 24> chroma{};  ///< C*ab of the rendered patch
  double mean = 0.0, exposure = 1.0;
};
template <class F>
ChartScore scoreColourChart(F linearSrgbAt) {
  ChartScore s;
  std::array<std::array<double, 3>, 24> xyz;
  for (int p = 0; p < 24; ++p) {
    const int r = p / 6, c = p % 6;
    double rgb[3] = {0, 0, 0};
    int n = 0;
    for (int y = (4 * r + 1) * 10; y < (4 * r + 3) * 10; ++y)
      for (int x = (4 * c + 1) * 10; x < (4 * c + 3) * 10; ++x, ++n) {
        const std::array<double, 3> v = linearSrgbAt(x, y);
        for (int k = 0; k < 3; ++k) rgb[k] += v[k];
      }
    for (double& v : rgb) v /= n;
    xyz[p] = {0.4124 * rgb[0] + 0.3576 * rgb[1] + 0.1805 * rgb[2], 0.2126 * rgb[0] + 0.7152 * rgb[1] + 0.0722 * rgb[2],
              0.0193 * rgb[0] + 0.1192 * rgb[1] + 0.9505 * rgb[2]};
  }
  const int white = 18;
  s.exposure = xyzUnderD65(chartPatch(white))[1] / xyz[white][1];
  for (int p = 0; p < 24; ++p) {
    for (double& v : xyz[p]) v *= s.exposure;
    const auto L1 = labD65(xyz[p]), L0 = labD65(xyzUnderD65(chartPatch(p)));
    s.deltaE[p] = std::hypot(L1[0] - L0[0], L1[1] - L0[1], L1[2] - L0[2]);
    s.chroma[p] = std::hypot(L1[1], L1[2]);
    s.mean += s.deltaE[p] / 24;
  }
  return s;
}

inline Config configFrom(const std::string& yaml, const std::vector<Override>& overrides = {}) {
  return parseConfig(yaml, "test.yaml", ".", overrides);
}

/// The ConfigError message a config gives, or "(no error)".
inline std::string configError(const std::string& yaml, const std::vector<Override>& overrides = {}) {
  try {
    configFrom(yaml, overrides);
  } catch (const ConfigError& e) {
    return e.what();
  }
  return "(no error)";
}

/// A parsed config and its frame job (makeFrameJob), with the job's scene, camera and grid.
struct Built {
  Config cfg;
  FrameJob job;
  WavelengthGrid grid;
  std::shared_ptr<const Scene> scene;
  std::shared_ptr<const Camera> camera;
};

inline Built build(const std::string& yaml, const std::vector<Override>& overrides = {}) {
  Built b{configFrom(yaml, overrides), {}, {}, nullptr, nullptr};
  b.job = makeFrameJob(b.cfg);
  b.grid = b.job.grid();
  b.scene = b.job.scene;
  b.camera = b.job.camera;
  return b;
}

/// Renders a frame job (renderFrame); `stats`, when given, receives what it cost.
inline IrradianceImage render(const FrameJob& job, int threads = 1, RenderStats* stats = nullptr) {
  RenderedFrame f = renderFrame(job, threads);
  if (stats) *stats = f.stats;
  return std::move(f.image);
}
inline IrradianceImage render(const Built& b, int threads = 1, RenderStats* stats = nullptr) {
  return render(b.job, threads, stats);
}

/// The mean of each band over a frame, and its standard error from the spread of the pixels (for
/// a narrow view in which every pixel estimates the same radiance).
struct BandStats {
  std::vector<double> mean, se;
};
inline BandStats bandStats(const IrradianceImage& img) {
  BandStats s{std::vector<double>(img.bands, 0.0), std::vector<double>(img.bands, 0.0)};
  const double n = static_cast<double>(img.pixels());
  std::vector<double> sq(img.bands, 0.0);
  for (size_t p = 0; p < img.pixels(); ++p)
    for (int b = 0; b < img.bands; ++b) {
      const double v = img.E[p * img.bands + b];
      s.mean[b] += v / n;
      sq[b] += v * v / n;
    }
  for (int b = 0; b < img.bands; ++b) s.se[b] = std::sqrt(std::max(0.0, sq[b] - s.mean[b] * s.mean[b]) / (n - 1.0));
  return s;
}

/// A pixel array of w × h square pixels of area `area_m2`, without a region of interest.
inline PixelArray pixelArray(int w, int h, double area_m2) {
  PixelArray p;
  p.width = w;
  p.height = h;
  p.pitchX_m = p.pitchY_m = std::sqrt(area_m2);
  return p;
}

/// The whole file, as bytes ("" if it cannot be read).
inline std::string slurp(const std::filesystem::path& p) {
  std::ifstream f(p, std::ios::binary);
  std::stringstream ss;
  ss << f.rdbuf();
  return ss.str();
}

/// A fresh scratch folder for one test: <tmp>/camsim_<prefix>_<pid>/<name>.
inline std::filesystem::path tempDir(const std::string& prefix, const std::string& name) {
  namespace fs = std::filesystem;
  const fs::path d = fs::temp_directory_path() / ("camsim_" + prefix + "_" + std::to_string(::getpid())) / name;
  fs::remove_all(d);
  fs::create_directories(d);
  return d;
}

/// Renders with a noise budget of `fraction` against `sensor`, up to the config's max_spp.
inline IrradianceImage renderBudgeted(const Built& b, double fraction, const Sensor& sensor) {
  FrameJob job = b.job;
  job.noiseBudget = sensor.noiseBudget(fraction);
  return render(job, 2);
}

/// The first band of the radiance an integrator estimates along one ray, over n independent
/// samples (Philox draws keyed by seed, key and the sample index): mean, standard error of the
/// mean, and how many samples were exactly 0.
struct RadianceStats {
  double mean = 0.0, se = 0.0;
  int zeros = 0;
};
inline RadianceStats sampleRadiance(const PathIntegrator& integ, const glm::dvec3& eye, const glm::dvec3& dir, int n,
                                    uint64_t seed, uint64_t key, RayCounts* counts = nullptr) {
  double sum = 0.0, sum2 = 0.0;
  RayCounts c;
  RadianceStats r;
  for (int i = 0; i < n; ++i) {
    Sampler s(seed, key, static_cast<uint32_t>(i));
    const double L = integ.radiance(eye, dir, s, c)[0];
    r.zeros += L == 0.0;
    sum += L;
    sum2 += L * L;
  }
  r.mean = sum / n;
  r.se = std::sqrt(std::max(0.0, sum2 / n - r.mean * r.mean) / n);
  if (counts) *counts += c;
  return r;
}

inline double meanSpp(const IrradianceImage& img) {
  double m = 0;
  for (uint32_t k : img.spp) m += k;
  return img.spp.empty() ? 0.0 : m / img.spp.size();
}

}  // namespace camsim::test
