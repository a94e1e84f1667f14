// The render and expose commands: config → frame job → irradiance → sensor → files, with
// per-stage timings in metadata.json.
#pragma once

#include <memory>
#include <string>
#include <vector>

#include "core/irradiance_image.h"
#include "core/spectrum.h"
#include "sim/config.h"

namespace camsim {

struct RunOptions {
  std::string outDir;
  int threads = 1;
  double configSeconds = 0.0;  ///< time spent loading the config, reported as a stage
};

/// \brief What a finished run says about itself (also written to metadata.json).
struct RunSummary {
  int width = 0, height = 0, bands = 0, spp = 0;
  double adaptiveMeanSpp = 0.0;  ///< > 0 when adaptive sampling ran
  double seconds = 0.0;
  unsigned long long rays = 0;
  double meanRelativeStdError = 0.0;
  std::string outDir;
};

/// Runs the render job (scene → optics → sensor unless sensor.enabled is false); throws
/// ConfigError for user errors and writes nothing then.
RunSummary runRender(const Config& cfg, const RunOptions& opts);

/// \brief A saved irradiance.exr, validated for the config's sensor: its bands (finite,
/// increasing, contiguous edges), its layers and its size.
struct IrradianceInput {
  IrradianceImage image;
  WavelengthGrid grid;
  std::vector<float> lower_nm, upper_nm;
};
/// Reads and validates `exrPath`; every problem is a ConfigError naming the file.
IrradianceInput readIrradianceInput(const Config& cfg, const std::string& exrPath);

/// Runs only the sensor stage on a saved irradiance.exr (the irradiance seam): the config's
/// sensor section and seeds apply; its size and bands must match the EXR.
RunSummary runExpose(const Config& cfg, const std::string& exrPath, const RunOptions& opts);

}  // namespace camsim
