// Shared helpers for the test suites: scenes from YAML text, quick renders.
#pragma once

#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <array>
#include <memory>
#include <sstream>
#include <string>

#include "optics/camera.h"
#include "core/colour_chart.h"
#include "scene/integrator.h"
#include "scene/scene.h"
#include "core/spectrum.h"
#include "sim/config.h"
#include "sim/render.h"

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

/// A parsed config with its scene, grid and camera built.
struct Built {
  Config cfg;
  WavelengthGrid grid;
  std::unique_ptr<Scene> scene;
  std::unique_ptr<Camera> camera;
};

inline Built build(const std::string& yaml) {
  Built b{configFrom(yaml), {}, nullptr, nullptr};
  const int bands = b.cfg.render.bands ? b.cfg.render.bands : (sceneIsGrey(b.cfg.scene) ? 1 : 16);
  b.grid = WavelengthGrid(b.cfg.render.wavelengthMin_nm, b.cfg.render.wavelengthMax_nm, bands);
  b.scene = std::make_unique<Scene>(b.cfg.scene, b.grid);
  b.camera = std::make_unique<Camera>(b.cfg.camera, b.cfg.focalPlane, b.grid);
  return b;
}

inline RenderSettings settingsFor(const Built& b, int threads = 1) {
  RenderSettings rs;
  rs.spp = b.cfg.render.spp;
  rs.seed = b.cfg.render.seed;
  rs.threads = threads;
  rs.tileSize = b.cfg.render.tileSize_px;
  rs.integrator.maxBounces = resolveMaxBounces(b.cfg);
  rs.integrator.rouletteDepth = b.cfg.render.rouletteDepth;
  return rs;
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
  const NoiseBudget nb{fraction, &sensor};
  RenderSettings rs = settingsFor(b, 2);
  rs.noiseBudget = &nb;
  rs.maxSpp = b.cfg.render.maxSpp;
  RenderStats st;
  return renderIrradiance(*b.scene, *b.camera, rs, st);
}

inline double meanSpp(const IrradianceImage& img) {
  double m = 0;
  for (uint32_t k : img.spp) m += k;
  return img.spp.empty() ? 0.0 : m / img.spp.size();
}

}  // namespace camsim::test
