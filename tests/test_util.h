// Shared helpers for the test suites: scenes from YAML text, quick renders.
#pragma once

#include <unistd.h>

#include <filesystem>
#include <fstream>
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

inline double meanSpp(const IrradianceImage& img) {
  double m = 0;
  for (uint32_t k : img.spp) m += k;
  return img.spp.empty() ? 0.0 : m / img.spp.size();
}

}  // namespace camsim::test
