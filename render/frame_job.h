// The render job: one API that renders a frame for every caller (camsim render, sweep,
// converge, the frame interface, the stability suite, the benchmarks and the tests).
#pragma once

#include <cstdint>
#include <functional>
#include <memory>
#include <string>
#include <utility>
#include <vector>

#include "core/irradiance_image.h"
#include "core/noise_budget.h"
#include "optics/camera.h"
#include "optics/diffraction.h"
#include "render/sampling.h"
#include "scene/scene.h"

namespace camsim {

/// \brief Everything the render stage needs for one frame, built once (sim/frame.h makes it
/// from a config) and rendered as often as a caller likes. Copies share the scene and camera.
struct FrameJob {
  std::shared_ptr<const Scene> scene;    ///< geometry, materials, lights and the wavelength grid
  std::shared_ptr<const Camera> camera;  ///< pose, optics and the pixel array's image
  SamplingSettings sampling;
  bool diffraction = false;  ///< focal-plane optics: the stop's Airy PSF, band by band
  NoiseBudget noiseBudget;   ///< when enabled: sample until the render's error is this small

  const WavelengthGrid& grid() const { return scene->grid(); }
  /// Tiles of the frame (the unit of progress), its diffraction margin included.
  int tileCount() const;
  /// The pixels the sample loop renders: the camera's, or with diffraction and a region of
  /// interest, the region widened by the PSF's radius (within the sensor), so that light from
  /// just outside the region diffracts into it as it does in a full frame.
  PixelArray renderArea() const;
};

/// Told after every tile, from worker threads: tiles done, pixel samples in them.
using TileProgress = std::function<void(uint64_t tiles, uint64_t samples)>;

/// \brief A rendered frame: the irradiance image with its AOVs, what it cost, and the wall
/// time of each render stage that ran ("render", then "diffraction" when on).
struct RenderedFrame {
  IrradianceImage image;
  RenderStats stats;
  std::vector<std::pair<std::string, double>> stages;
  /// With diffraction: the kernel's radius, the least PSF energy a band's kernel held, and the
  /// margin rendered around a region of interest (px, left/top; 0 without one).
  int diffractionRadius_px = 0, diffractionMarginX_px = 0, diffractionMarginY_px = 0;
  double diffractionKernelEnergy = 1.0;
};

/// The stop shape whose diffraction pattern a camera has: its polygon (thin lens with blades) or a circle.
StopShape stopShapeOf(const Camera& camera);

/// \brief Renders the job's frame on `threads` threads: the sample loop (fixed spp, or
/// adaptive to a target error or a noise budget), the AOVs, then the focal-plane optics.
/// Deterministic for any thread count (without a max_seconds cap).
RenderedFrame renderFrame(const FrameJob& job, int threads, const TileProgress& progress = {});

}  // namespace camsim
