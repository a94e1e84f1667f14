// The per-pixel sample loop: for each sample of each pixel of a tile, a camera ray, its closest
// hit, the integrator's radiance and the camera's irradiance weight, accumulated per pixel; and
// the AOV pass (depth, normal, ids) from one ray through each pixel centre.
#pragma once

#include <cstdint>

#include "core/irradiance_image.h"
#include "core/noise_budget.h"
#include "optics/camera.h"
#include "render/accumulator.h"
#include "render/camera_packet.h"
#include "render/sampling.h"
#include "render/tiles.h"
#include "scene/integrator.h"
#include "scene/scene.h"

namespace camsim {

class TileRenderer {
 public:
  /// `budget`, when enabled, makes each sample also count as expected electrons of its
  /// pixel's channel (Accumulator::electrons). Strata are sized for `strataSpp` samples.
  TileRenderer(const Scene& scene, const Camera& camera, const SamplingSettings& s, int strataSpp,
               const PathIntegrator& integrator, const NoiseBudget* budget, IrradianceImage& img);

  /// Samples [sBegin, sEnd) of the tile's active pixels into `acc`: the whole of a fixed-spp
  /// render, or one pass of adaptive sampling.
  /// `strataStream` keys the phase's strata rotation or Sobol sequence; with Sobol sampling
  /// sample s is index s − indexBase of its sequence.
  void renderPass(const Tile& t, int sBegin, int sEnd, Accumulator& acc, RayCounts& counts, uint32_t strataStream = 0,
                  int indexBase = 0) const;
  /// Depth, normal and ids of the tile's pixels from one unjittered chief ray through each
  /// pixel centre.
  void aovs(const Tile& t, uint64_t& aovRays) const;

 private:
  const Scene& scene_;
  const Camera& camera_;
  const SamplingSettings& s_;
  const PathIntegrator& integrator_;
  const NoiseBudget* budget_;
  IrradianceImage& img_;
  CameraRayGenerator rays_;
};

}  // namespace camsim
