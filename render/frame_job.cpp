#include "core/cpus.h"
#include "render/frame_job.h"

#include "core/huge_pages.h"

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>
#include <tbb/task_arena.h>

#include <algorithm>
#include <array>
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
  // On huge pages when large: a first touch per 4 KiB page is expensive (core/huge_pages.h).
  assignOnHugePages(img.E, n * img.bands, 0.0f);
  assignOnHugePages(img.variance, n, 0.0f);
  return img;
}

// The AOVs' buffers (depth, normal, ids: 24 bytes per pixel), allocated only once the sample
// loop's accumulators and variance terms are gone, so that the two never add up in the peak.
void allocateAovs(IrradianceImage& img) {
  const size_t n = img.pixels();
  assignOnHugePages(img.depth_m, n, 0.0f);
  assignOnHugePages(img.normal, n * 3, 0.0f);
  assignOnHugePages(img.objectId, n, 0u);
  assignOnHugePages(img.materialId, n, 0u);
}

// Runs body(tile index) over every tile on `threads` threads.
template <class F>
void forEachTile(size_t tiles, int threads, F&& body) {
  tbb::task_arena arena(usableThreads(threads));  // never more than the CPUs the process may use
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
  SamplingSettings s = job.sampling;
  IrradianceImage img = blankImage(camera, scene.bands());
  const std::vector<Tile> tiles = makeTiles(img.width, img.height, s.tileSize);
  const PathIntegrator integrator(scene, s.integrator);
  const NoiseBudget* budget = job.noiseBudget.enabled() ? &job.noiseBudget : nullptr;
  const bool adaptive = s.targetRelativeError > 0.0 || budget;
  // Adaptive sampling sizes the strata for the most samples any pixel may take.
  const TileRenderer renderer(scene, camera, s, adaptive ? 2 * s.maxSpp : s.spp, integrator, budget, img);
  std::vector<RayCounts> counts(tiles.size());
  std::vector<uint64_t> aov(tiles.size(), 0);
  std::string stop;
  if (adaptive) {
    // Adaptive passes revisit every tile: one frame-wide accumulator.
    Accumulator acc(img.pixels(), img.bands, budget != nullptr, s.sobol);
    stop = sampleAdaptively(renderer, tiles, s, budget, threads, acc, counts, start);
    acc.resolve(img);
    img.spp.assign(img.pixels(), 0);
    for (size_t p = 0; p < img.pixels(); ++p) img.spp[p] = static_cast<uint32_t>(acc.welford[p].n);
  } else {
    // Each tile's samples in one pass: its own accumulator, resolved into the image when done
    // (the same arithmetic as a frame-wide one, without a frame of double sums: 8 bytes per
    // pixel per band, 537 MB at 2048² × 16 bands).
    std::vector<double> rep, iid;  // the replicates' variance terms, per frame pixel
    if (s.sobol) {
      rep.assign(img.pixels(), 0.0);
      iid.assign(img.pixels(), 0.0);
    }
    forEachTile(tiles.size(), threads, [&](size_t i) {
      checkInterrupt(s);
      Accumulator acc(static_cast<size_t>(tiles[i].pixels()), img.bands, false, s.sobol);
      acc.tileLocal = true;
      renderer.renderPass(tiles[i], 0, s.spp, acc, counts[i]);
      acc.resolveTile(tiles[i], img, rep, iid);
      if (progress) progress(1, static_cast<uint64_t>(tiles[i].pixels()) * s.spp);
    });
    if (s.sobol) Accumulator::replicateVarianceOf(img.width, img.height, rep, iid, img.variance);
  }
  // The AOVs (one chief ray per pixel centre, no sampling) after the accumulators are gone.
  allocateAovs(img);
  forEachTile(tiles.size(), threads, [&](size_t i) {
    checkInterrupt(s);
    renderer.aovs(tiles[i], aov[i]);
  });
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

StopShape stopShapeOf(const Camera& camera) {
  const CameraDesc& d = camera.desc();
  if (camera.samplesAperture() && d.aperture == CameraDesc::Aperture::Polygon) return {d.blades, d.bladeRotation_rad};
  return {};
}

PixelArray FrameJob::renderArea() const {
  const PixelArray& px = camera->pixels();
  if (!diffraction || !px.hasRoi()) return px;
  const WavelengthGrid& g = grid();
  const StopShape stop = stopShapeOf(*camera);
  int margin = 0;
  for (int b = 0; b < g.bands(); ++b)
    margin = std::max(margin, diffractionKernelRadius(g.centre_nm(b) * 1e-9, camera->workingFNumber(),
                                                      std::min(px.pitchX_m, px.pitchY_m), stop, px.width, px.height));
  PixelArray wide = px;
  wide.roiX0 = std::max(0, px.roiX0 - margin);
  wide.roiY0 = std::max(0, px.roiY0 - margin);
  wide.roiWidth = std::min(px.width, px.roiX0 + px.roiWidth + margin) - wide.roiX0;
  wide.roiHeight = std::min(px.height, px.roiY0 + px.roiHeight + margin) - wide.roiY0;
  return wide;
}

int FrameJob::tileCount() const {
  const PixelArray area = renderArea();
  const int ts = sampling.tileSize, w = area.imageWidth(), h = area.imageHeight();
  return ((w + ts - 1) / ts) * ((h + ts - 1) / ts);
}

namespace {

// The w×h block at (x0, y0) of every layer of an image.
IrradianceImage cropImage(const IrradianceImage& in, int x0, int y0, int w, int h) {
  IrradianceImage out;
  out.width = w;
  out.height = h;
  out.bands = in.bands;
  const size_t n = static_cast<size_t>(w) * h;
  auto crop = [&](const auto& src, auto& dst, int per) {
    if (src.empty()) return;
    dst.resize(n * per);
    for (int y = 0; y < h; ++y)
      std::copy_n(src.begin() + (static_cast<size_t>(y + y0) * in.width + x0) * per, static_cast<size_t>(w) * per,
                  dst.begin() + static_cast<size_t>(y) * w * per);
  };
  crop(in.E, out.E, in.bands);
  crop(in.variance, out.variance, 1);
  crop(in.depth_m, out.depth_m, 1);
  crop(in.normal, out.normal, 3);
  crop(in.objectId, out.objectId, 1);
  crop(in.materialId, out.materialId, 1);
  crop(in.spp, out.spp, 1);
  return out;
}

}  // namespace

RenderedFrame renderFrame(const FrameJob& job, int threads, const TileProgress& progress) {
  RenderedFrame f;
  auto t0 = std::chrono::steady_clock::now();
  // A region of interest with diffraction renders a margin as wide as the PSF, then crops it.
  const PixelArray& px = job.camera->pixels();
  const PixelArray area = job.renderArea();
  const int mx = area.hasRoi() ? px.roiX0 - area.roiX0 : 0, my = area.hasRoi() ? px.roiY0 - area.roiY0 : 0;
  const bool widened = area.imageWidth() != px.imageWidth() || area.imageHeight() != px.imageHeight();
  FrameJob wide = job;
  if (widened) {
    wide.camera = std::make_shared<const Camera>(job.camera->desc(), area, job.grid());
    if (wide.noiseBudget.enabled()) {
      // The budget's CFA tile is seen from the image's first pixel: shift it by the margin.
      const std::array<int, 4> t = job.noiseBudget.channelTile;
      for (int y = 0; y < 2; ++y)
        for (int x = 0; x < 2; ++x) wide.noiseBudget.channelTile[y * 2 + x] = t[((y - my) & 1) * 2 + ((x - mx) & 1)];
    }
  }
  f.image = renderIrradiance(wide, threads, progress, f.stats);
  f.stages.emplace_back("render", secondsSince(t0));
  if (job.diffraction) {
    // The stop's PSF (Airy pattern or polygon transform) at the working f-number, per band.
    t0 = std::chrono::steady_clock::now();
    const DiffractionReport rep =
        applyDiffraction(f.image.E, f.image.width, f.image.height, job.grid(), job.camera->workingFNumber(), px.pitchX_m,
                         px.pitchY_m, stopShapeOf(*job.camera), px.width, px.height);
    f.diffractionRadius_px = rep.kernelRadius_px;
    f.diffractionKernelEnergy = rep.minKernelEnergy;
    f.diffractionMarginX_px = mx;
    f.diffractionMarginY_px = my;
    if (widened) {
      f.image = cropImage(f.image, mx, my, px.imageWidth(), px.imageHeight());
      summariseError(f.image, f.stats);  // the frame's error, not the margin's
    }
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
