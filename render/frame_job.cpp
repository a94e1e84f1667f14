#include "render/frame_job.h"

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>
#include <tbb/task_arena.h>

#include <algorithm>
#include <chrono>

#include "core/finite_check.h"
#include "optics/diffraction.h"
#include "render/accumulator.h"
#include "render/adaptive.h"
#include "render/error_estimate.h"
#include "render/sample_loop.h"
#include "render/tiles.h"

namespace camsim {

namespace {

double secondsSince(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

IrradianceImage blankImage(const Camera& camera, int bands) {
  IrradianceImage img;
  img.width = camera.intrinsics().width;
  img.height = camera.intrinsics().height;
  img.bands = bands;
  const size_t n = img.pixels();
  img.E.assign(n * img.bands, 0.0f);
  img.variance.assign(n, 0.0f);
  img.depth_m.assign(n, 0.0f);
  img.normal.assign(n * 3, 0.0f);
  img.objectId.assign(n, 0u);
  img.materialId.assign(n, 0u);
  return img;
}

// Runs body(tile index) over every tile on `threads` threads.
template <class F>
void forEachTile(size_t tiles, int threads, F&& body) {
  tbb::task_arena arena(std::max(1, threads));
  arena.execute([&] {
    tbb::parallel_for(tbb::blocked_range<size_t>(0, tiles, 1), [&](const auto& r) {
      for (size_t i = r.begin(); i != r.end(); ++i) body(i);
    });
  });
}

// The sample loop and the AOVs: fixed spp, or adaptive to a target error or a noise budget.
IrradianceImage renderIrradiance(const FrameJob& job, int threads, const TileProgress& progress, RenderStats& stats) {
  const auto start = std::chrono::steady_clock::now();
  const Scene& scene = *job.scene;
  const Camera& camera = *job.camera;
  const SamplingSettings& s = job.sampling;
  IrradianceImage img = blankImage(camera, scene.bands());
  const std::vector<Tile> tiles = makeTiles(img.width, img.height, s.tileSize);
  const PathIntegrator integrator(scene, s.integrator);
  const NoiseBudget* budget = job.noiseBudget.enabled() ? &job.noiseBudget : nullptr;
  const bool adaptive = s.targetRelativeError > 0.0 || budget;
  // Adaptive sampling sizes the strata for the most samples any pixel may take.
  const TileRenderer renderer(scene, camera, s, adaptive ? s.maxSpp : s.spp, integrator, budget, img);
  Accumulator acc(img.pixels(), img.bands, budget != nullptr);
  std::vector<RayCounts> counts(tiles.size());
  std::vector<uint64_t> aov(tiles.size(), 0);
  std::string stop;
  if (adaptive) {
    stop = sampleAdaptively(renderer, tiles, s, budget, threads, acc, counts, start);
    acc.resolve(img);
    img.spp.assign(img.pixels(), 0);
    for (size_t p = 0; p < img.pixels(); ++p) img.spp[p] = static_cast<uint32_t>(acc.welford[p].n);
    forEachTile(tiles.size(), threads, [&](size_t i) { renderer.aovs(tiles[i], aov[i]); });
  } else {
    forEachTile(tiles.size(), threads, [&](size_t i) {
      renderer.renderPass(tiles[i], 0, s.spp, acc, counts[i]);
      renderer.aovs(tiles[i], aov[i]);
      if (progress) progress(1, static_cast<uint64_t>(tiles[i].pixels()) * s.spp);
    });
    acc.resolve(img);
  }
  stats = RenderStats{};
  for (size_t i = 0; i < tiles.size(); ++i) {
    stats.rays += counts[i];
    stats.aovRays += aov[i];
  }
  stats.adaptiveStop = stop;
  summariseError(img, stats);
  stats.seconds = secondsSince(start);
  return img;
}

}  // namespace

int FrameJob::tileCount() const {
  const int ts = sampling.tileSize, w = camera->intrinsics().width, h = camera->intrinsics().height;
  return ((w + ts - 1) / ts) * ((h + ts - 1) / ts);
}

RenderedFrame renderFrame(const FrameJob& job, int threads, const TileProgress& progress) {
  RenderedFrame f;
  auto t0 = std::chrono::steady_clock::now();
  f.image = renderIrradiance(job, threads, progress, f.stats);
  f.stages.emplace_back("render", secondsSince(t0));
  if (job.diffraction) {
    // The Airy pattern of the stop at the working f-number, per band.
    t0 = std::chrono::steady_clock::now();
    const PixelArray& px = job.camera->pixels();
    applyDiffraction(f.image.E, f.image.width, f.image.height, job.grid(), job.camera->workingFNumber(), px.pitchX_m,
                     px.pitchY_m);
    f.stages.emplace_back("diffraction", secondsSince(t0));
  }
  // What the render hands on must be finite: float accumulation of extreme radiance overflows.
  const char* hint =
      "a light or emitter too strong, or too close to a surface, for single-precision accumulation "
      "(lights.N.power_W and the other quantities, materials.NAME.radiance_W_per_sr_m2, lights.N.position_m)";
  requireFinite(f.image.E, f.image.width, f.image.bands, "render", "the focal-plane irradiance", hint);
  requireFinite(f.image.variance, f.image.width, 1, "render", "the irradiance's variance estimate", hint);
  return f;
}

}  // namespace camsim
