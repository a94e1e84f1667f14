// The render and expose commands: config → frame job → irradiance → sensor → files, with
// per-stage timings in metadata.json.
#pragma once

#include <atomic>
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "core/irradiance_image.h"
#include "core/spectrum.h"
#include "sensor/sensor.h"
#include "sim/config.h"

namespace camsim {

struct RunOptions {
  std::string outDir;
  int threads = 1;
  int threadsRequested = 0;  ///< what --threads asked for (0: the default), for metadata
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

/// \brief A frame rendered (and exposed) in memory: what `camsim render` writes, as arrays, for
/// an embedding (the Python module). Nothing is written to disk.
struct InMemoryFrame {
  IrradianceImage image;  ///< the bands and the AOVs
  WavelengthGrid grid;
  bool sensorRan = false;
  RawFrame raw;                      ///< the raw frame (when the sensor ran)
  std::vector<float> electrons;      ///< expected electrons per pixel before noise (when the sensor ran)
  std::vector<uint8_t> previewBgr;   ///< preview.png's pixels, H×W×3, B G R
  std::string metadataJson;          ///< metadata.json's content (its `outputs` empty)
  RunSummary summary;
  /// A sequence frame with sequence.flow_exr: flow.exr's channels (px, px, 0/1, m), H×W each.
  std::vector<float> flowU, flowV, flowValid, flowDepthNext;
};
/// Renders `cfg` as runRender does, into memory. `interrupt`, when set and true, stops the
/// render at its next tile with RenderInterrupted (render/sampling.h).
InMemoryFrame renderInMemory(const Config& cfg, int threads, const std::atomic<bool>* interrupt = nullptr);
/// \brief A sequence rendered in memory, frame by frame (the Python module's iterator): the
/// frames `camsim render` writes to frames/NNNNNN/, with their metadata's `frame` timing.
class SequenceInMemory {
 public:
  /// Builds the scene once (a rig's cameras share it); a config without a sequence is a ConfigError.
  SequenceInMemory(const Config& cfg, int threads);
  ~SequenceInMemory();
  int frames() const;
  /// The index of the frame render() makes next.
  int next() const;
  /// A rig's camera names, in the config's order; empty for one camera.
  const std::vector<std::string>& cameras() const;
  /// Renders and exposes the next frame of one camera (std::out_of_range past the last; a rig
  /// is a std::logic_error: renderCameras); `interrupt` as renderInMemory.
  InMemoryFrame render(const std::atomic<bool>* interrupt = nullptr);
  /// The next frame of every camera: the rig's in cameras() order at the same simulated time (the
  /// rig's motion with each camera's fixed place on it), or the one camera's.
  std::vector<InMemoryFrame> renderCameras(const std::atomic<bool>* interrupt = nullptr);

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

/// Exposes an irradiance image on `grid` with the config's sensor and seeds, as runExpose does.
InMemoryFrame exposeInMemory(const Config& cfg, IrradianceImage image, const WavelengthGrid& grid, int threads);

/// Runs only the sensor stage on a saved irradiance.exr (the irradiance seam): the config's
/// sensor section and seeds apply; its size and bands must match the EXR.
RunSummary runExpose(const Config& cfg, const std::string& exrPath, const RunOptions& opts);

}  // namespace camsim
