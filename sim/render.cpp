#include "sim/render.h"

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>
#include <tbb/task_arena.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>
#include <numeric>

#include "core/sampler.h"

namespace camsim {

namespace {

struct Tile {
  int x0, y0, x1, y1;
};

// Welford's running mean and sum of squared deviations, per pixel.
struct Welford {
  double mean = 0.0, m2 = 0.0;
  int n = 0;
  void add(double x, int count) {  // count: samples including x
    n = count;
    const double delta = x - mean;
    mean += delta / count;
    m2 += delta * (x - mean);
  }
};

template <class Packet>
void initPacket(Packet& rh) {
  constexpr int n = sizeof(rh.ray.tfar) / sizeof(float);
  for (int i = 0; i < n; ++i) {
    rh.ray.tnear[i] = 0.0f;
    rh.ray.tfar[i] = std::numeric_limits<float>::infinity();
    rh.ray.time[i] = 0.0f;
    rh.ray.mask[i] = 0xFFFFFFFFu;
    rh.ray.id[i] = static_cast<unsigned>(i);
    rh.ray.flags[i] = 0;
    rh.hit.geomID[i] = RTC_INVALID_GEOMETRY_ID;
    rh.hit.instID[0][i] = RTC_INVALID_GEOMETRY_ID;
  }
}

template <class Packet>
void setLane(Packet& rh, int i, const glm::dvec3& o, const glm::dvec3& d) {
  rh.ray.org_x[i] = static_cast<float>(o.x);
  rh.ray.org_y[i] = static_cast<float>(o.y);
  rh.ray.org_z[i] = static_cast<float>(o.z);
  rh.ray.dir_x[i] = static_cast<float>(d.x);
  rh.ray.dir_y[i] = static_cast<float>(d.y);
  rh.ray.dir_z[i] = static_cast<float>(d.z);
}

using CameraPacketHit = std::conditional_t<kPacketSize == 16, RTCRayHit16, RTCRayHit8>;

struct CameraPacket {
  CameraPacket();
  alignas(64) CameraPacketHit rh;
  alignas(64) int valid[kPacketSize];
  float ox[kPacketSize], oy[kPacketSize], oz[kPacketSize];
  float dx[kPacketSize], dy[kPacketSize], dz[kPacketSize];
  float weight[kPacketSize];  ///< radiance → focal-plane irradiance (before T)
  uint64_t pixel[kPacketSize];
  uint32_t block[4][kPacketSize];  ///< each lane's first Philox block; words 0, 1 jitter the ray
  int lanes = 0;
  glm::dvec3 origin(int i) const { return {ox[i], oy[i], oz[i]}; }
  glm::dvec3 dir(int i) const { return {dx[i], dy[i], dz[i]}; }
  /// The lane's random stream for shading, continuing after the camera's four values (pixel
  /// jitter, aperture sample).
  Sampler sampler(uint64_t seed, int i, int sample) const {
    const uint32_t first[4] = {block[0][i], block[1][i], block[2][i], block[3][i]};
    Sampler smp(seed, pixel[i], static_cast<uint32_t>(sample), first);
    smp.next2D();
    smp.next2D();
    return smp;
  }
};

CameraPacket::CameraPacket() { initPacket(rh); }

std::vector<Tile> makeTiles(int width, int height, int ts) {
  std::vector<Tile> tiles;
  for (int y = 0; y < height; y += ts)
    for (int x = 0; x < width; x += ts)
      tiles.push_back({x, y, std::min(x + ts, width), std::min(y + ts, height)});
  return tiles;
}

class TileRenderer {
 public:
  TileRenderer(const Scene& scene, const Camera& camera, const RenderSettings& s,
               const PathIntegrator& integrator, IrradianceImage& img)
      : scene_(scene), camera_(camera), s_(s), integrator_(integrator), img_(img) {
    strataX_ = static_cast<int>(std::ceil(std::sqrt(static_cast<double>(s.spp))));
    strataY_ = (s.spp + strataX_ - 1) / strataX_;
    activeSide_ = std::sqrt(camera.focalPlane().fillFactor);
    invStrataX_ = 1.0 / strataX_;
    invStrataY_ = 1.0 / strataY_;
    const int cells = strataX_ * strataY_;
    for (int c = 0; c < cells; ++c) {
      cellX_.push_back(c % strataX_);
      cellY_.push_back(c / strataX_);
    }
    lensStride_ = 7919;  // a prime; stepped up until coprime with the cell count
    while (std::gcd(lensStride_, static_cast<uint64_t>(cells)) != 1) lensStride_ += 2;
  }

  /// Per-pixel rotation of the stratum order: with spp < strata every stratum is equally
  /// likely to be used, so the pixel footprint is sampled without bias.
  void strataRotation(const Tile& t, std::vector<uint32_t>& rotation) const {
    const int npx = (t.x1 - t.x0) * (t.y1 - t.y0);
    rotation.resize(2 * static_cast<size_t>(npx));  // pixel strata, then aperture strata
    const uint32_t cells = static_cast<uint32_t>(strataX_ * strataY_);
    // The first word of Philox at counter {pixel, 0xFFFFFFFF, 0}, eight pixels at a time.
    for (int k0 = 0; k0 < npx; k0 += kPacketSize) {
      uint32_t ctr[4][kPacketSize], out[4][kPacketSize];
      for (int i = 0; i < kPacketSize; ++i) {
        const uint64_t pix = pixelIndex(t, std::min(k0 + i, npx - 1));
        ctr[0][i] = static_cast<uint32_t>(pix);
        ctr[1][i] = static_cast<uint32_t>(pix >> 32);
        ctr[2][i] = 0xFFFFFFFFu;
        ctr[3][i] = 0u;
      }
      philox4x32x10Lanes(ctr, static_cast<uint32_t>(s_.seed), static_cast<uint32_t>(s_.seed >> 32), out);
      for (int i = 0; i < kPacketSize && k0 + i < npx; ++i) {
        rotation[k0 + i] = out[0][i] % cells;
        rotation[npx + k0 + i] = out[1][i] % cells;
      }
    }
  }

  /// Fills the camera rays of pixels k0..k0+7 of a tile for sample s (lanes past the tile are
  /// masked off). Each lane's sampler continues into the integrator.
  void fillCameraPacket(const Tile& t, int k0, int s, const uint32_t* rotation, CameraPacket& cp) const {
    constexpr int N = kPacketSize;
    const int tw = t.x1 - t.x0, npx = tw * (t.y1 - t.y0);
    const uint32_t cells = static_cast<uint32_t>(strataX_ * strataY_);
    // Embree writes only tfar and the hit; the other ray fields keep their initial values.
    for (int i = 0; i < N; ++i) {
      cp.rh.ray.tfar[i] = std::numeric_limits<float>::infinity();
      cp.rh.hit.geomID[i] = RTC_INVALID_GEOMETRY_ID;
      cp.rh.hit.instID[0][i] = RTC_INVALID_GEOMETRY_ID;
    }
    cp.lanes = std::min(N, npx - k0);
    // Pixel coordinates of the lanes, stepping along the tile's rows (no divisions per lane).
    // Masked lanes past the tile only feed the RNG counter.
    double x[N], y[N];
    {
      int xi = t.x0 + k0 % tw, yi = t.y0 + k0 / tw;
      for (int i = 0; i < N; ++i) {
        x[i] = xi;
        y[i] = yi;
        cp.pixel[i] = keyOf(xi, yi);
        if (++xi == t.x1) {
          xi = t.x0;
          ++yi;
        }
      }
    }
    // The first random block of every lane in one vectorised Philox call.
    uint32_t ctr[4][N];
    for (int i = 0; i < N; ++i) {
      ctr[0][i] = static_cast<uint32_t>(cp.pixel[i]);
      ctr[1][i] = static_cast<uint32_t>(cp.pixel[i] >> 32);
      ctr[2][i] = static_cast<uint32_t>(s);
      ctr[3][i] = 0u;
    }
    philox4x32x10Lanes(ctr, static_cast<uint32_t>(s_.seed), static_cast<uint32_t>(s_.seed >> 32), cp.block);
    double lu[N], lv[N];
    for (int i = 0; i < N; ++i) {
      const int k = std::min(k0 + i, npx - 1);
      uint32_t cell = static_cast<uint32_t>(s) + rotation[k];  // < 2·cells
      if (cell >= cells) cell -= cells;
      const double sx = (cellX_[cell] + cp.block[0][i] * 0x1p-32) * invStrataX_;
      const double sy = (cellY_[cell] + cp.block[1][i] * 0x1p-32) * invStrataY_;
      // Samples cover the pixel's active area: a centred square of side √(fill factor).
      x[i] += (sx - 0.5) * activeSide_;
      y[i] += (sy - 0.5) * activeSide_;
    }
    if (camera_.samplesAperture()) {
      // Aperture samples are stratified too, in a stride through the cells that decorrelates
      // them from the pixel strata. A pinhole samples no aperture.
      const uint64_t step = static_cast<uint64_t>(s) * lensStride_ % cells;
      for (int i = 0; i < N; ++i) {
        const int k = std::min(k0 + i, npx - 1);
        uint32_t lensCell = static_cast<uint32_t>(step) + rotation[npx + k];
        if (lensCell >= cells) lensCell -= cells;
        lu[i] = (cellX_[lensCell] + cp.block[2][i] * 0x1p-32) * invStrataX_;
        lv[i] = (cellY_[lensCell] + cp.block[3][i] * 0x1p-32) * invStrataY_;
      }
    }
    camera_.generate<N>(x, y, lu, lv, cp.ox, cp.oy, cp.oz, cp.dx, cp.dy, cp.dz, cp.weight);
    for (int i = 0; i < N; ++i) {
      cp.valid[i] = i < cp.lanes ? -1 : 0;
      cp.rh.ray.org_x[i] = cp.ox[i];
      cp.rh.ray.org_y[i] = cp.oy[i];
      cp.rh.ray.org_z[i] = cp.oz[i];
      cp.rh.ray.dir_x[i] = cp.dx[i];
      cp.rh.ray.dir_y[i] = cp.dy[i];
      cp.rh.ray.dir_z[i] = cp.dz[i];
    }
  }

  void traceCameraPacket(CameraPacket& cp) const {
    scene_.embree().intersectPacket(cp.valid, cp.rh);
  }

  /// Image-wide running sums, kept across the passes of adaptive sampling.
  struct Accumulator {
    std::vector<double> sum;        // per pixel per band
    std::vector<Welford> welford;   // per pixel, total irradiance
    std::vector<Welford> electrons; // per pixel, expected electrons (noise budget only)
    std::vector<uint8_t> active;    // pixels still sampling
  };

  /// Samples [sBegin, sEnd) of the tile's active pixels into `acc`: the whole of a fixed-spp
  /// render, or one pass of adaptive sampling.
  void renderPass(const Tile& t, int sBegin, int sEnd, Accumulator& acc, RayCounts& counts) const {
    EmbreeScene::setFlushDenormals();
    const int tw = t.x1 - t.x0, npx = tw * (t.y1 - t.y0), nb = img_.bands;
    std::vector<uint32_t> rotation;
    strataRotation(t, rotation);
    auto global = [&](int k) { return static_cast<size_t>(t.y0 + k / tw) * img_.width + (t.x0 + k % tw); };
    bool any = false;
    for (int k = 0; k < npx && !any; ++k) any = acc.active[global(k)] != 0;
    if (!any) return;
    CameraPacket cp;
    for (int s = sBegin; s < sEnd; ++s) {
      for (int k0 = 0; k0 < npx; k0 += kPacketSize) {
        fillCameraPacket(t, k0, s, rotation.data(), cp);
        int live = 0;
        for (int i = 0; i < cp.lanes; ++i) {
          if (!acc.active[global(k0 + i)]) cp.valid[i] = 0;
          live += cp.valid[i] != 0;
        }
        if (live == 0) continue;
        traceCameraPacket(cp);
        const CameraPacketHit& rh = cp.rh;
        counts.camera += static_cast<uint64_t>(live);
        for (int i = 0; i < cp.lanes; ++i) {
          if (!cp.valid[i]) continue;
          const size_t p = global(k0 + i);
          SurfaceHit hit;
          const bool found = rh.hit.geomID[i] != RTC_INVALID_GEOMETRY_ID;
          const glm::dvec3 dir = cp.dir(i), org = cp.origin(i);
          if (found)
            scene_.resolveHit(org, dir, rh.hit.geomID[i], rh.hit.primID[i], rh.hit.u[i], rh.hit.v[i], rh.ray.tfar[i], hit);
          Sampler sampler = cp.sampler(s_.seed, i, s);
          const BandValues E = integrator_.radiance(org, dir, found ? &hit : nullptr, sampler, counts) *
                               camera_.transmittance() * cp.weight[i];
          double total = 0.0;
          for (int b = 0; b < nb; ++b) {
            acc.sum[p * nb + b] += E[b];
            total += E[b];
          }
          acc.welford[p].add(total, s + 1);
          if (!acc.electrons.empty()) {
            // The sample in expected electrons of this pixel's channel: Σ_b E_b·w_b.
            const Sensor& sensor = *s_.noiseBudget->sensor;
            const int x = static_cast<int>(p % img_.width), y = static_cast<int>(p / img_.width);
            const BandValues& w = sensor.electronsPerIrradiance()[sensor.channelAt(x, y)];
            double e = 0.0;
            for (int b = 0; b < nb; ++b) e += static_cast<double>(E[b]) * w[b];
            acc.electrons[p].add(e, s + 1);
          }
        }
      }
    }
  }

  void aovs(const Tile& t, uint64_t& aovRays) const { renderAovs(t, aovRays); }

 private:
  // The random-number key of image pixel (x, y): its index on the full sensor.
  uint64_t keyOf(int x, int y) const {
    const int w = s_.roiFullWidth > 0 ? s_.roiFullWidth : img_.width;
    return static_cast<uint64_t>(y + s_.roiY0) * w + (x + s_.roiX0);
  }
  uint64_t pixelIndex(const Tile& t, int k) const {
    const int tw = t.x1 - t.x0;
    return keyOf(t.x0 + k % tw, t.y0 + k / tw);
  }

  // Depth, normal and ids from one unjittered ray through each pixel centre.
  void renderAovs(const Tile& t, uint64_t& aovRays) const {
    const int tw = t.x1 - t.x0, npx = tw * (t.y1 - t.y0);
    const glm::dvec3 origin = camera_.position();
    alignas(32) RTCRayHit8 rh;
    alignas(32) int valid[8];
    glm::dvec3 dirs[8];
    for (int k0 = 0; k0 < npx; k0 += 8) {
      initPacket(rh);
      const int lanes = std::min(8, npx - k0);
      for (int i = 0; i < 8; ++i) {
        valid[i] = i < lanes ? -1 : 0;
        if (i >= lanes) continue;
        const int k = k0 + i;
        double c;
        dirs[i] = camera_.direction(t.x0 + k % tw, t.y0 + k / tw, c);
        setLane(rh, i, origin, dirs[i]);
      }
      scene_.embree().intersect8(valid, rh);
      aovRays += static_cast<uint64_t>(lanes);
      for (int i = 0; i < lanes; ++i) {
        const int k = k0 + i;
        const size_t p = static_cast<size_t>(t.y0 + k / tw) * img_.width + (t.x0 + k % tw);
        if (rh.hit.geomID[i] == RTC_INVALID_GEOMETRY_ID) {
          img_.depth_m[p] = std::numeric_limits<float>::infinity();
          continue;
        }
        SurfaceHit hit;
        scene_.resolveHit(origin, dirs[i], rh.hit.geomID[i], rh.hit.primID[i], rh.hit.u[i],
                          rh.hit.v[i], rh.ray.tfar[i], hit);
        img_.depth_m[p] = static_cast<float>(camera_.depth(hit.p));
        for (int c = 0; c < 3; ++c) img_.normal[p * 3 + c] = static_cast<float>(hit.ng[c]);
        img_.objectId[p] = static_cast<uint32_t>(hit.object + 1);
        img_.materialId[p] = hit.material >= 0 ? static_cast<uint32_t>(hit.material + 1) : 0u;
      }
    }
  }

  const Scene& scene_;
  const Camera& camera_;
  const RenderSettings& s_;
  const PathIntegrator& integrator_;
  IrradianceImage& img_;
  int strataX_ = 1, strataY_ = 1;
  double invStrataX_ = 1.0, invStrataY_ = 1.0;
  std::vector<double> cellX_, cellY_;  // stratum column and row of each cell
  uint64_t lensStride_ = 1;
  double activeSide_ = 1.0;
};

}  // namespace

void summariseError(const IrradianceImage& img, RenderStats& stats) {
  const size_t n = img.pixels();
  // Error summary from the per-pixel variance of the mean (a conservative estimate for
  // stratified samples, which vary less than independent ones).
  std::vector<double> rel;
  rel.reserve(n);
  double sumMean = 0.0, sumVar = 0.0;
  for (size_t p = 0; p < n; ++p) {
    const double m = img.totalIrradiance(p);
    sumMean += m;
    sumVar += img.variance[p];
    if (m > 0.0) rel.push_back(std::sqrt(static_cast<double>(img.variance[p])) / m);
  }
  stats.pixelsWithSignal = rel.size();
  if (!rel.empty()) {
    double s = 0.0;
    for (double r : rel) s += r;
    stats.meanRelativeStdError = s / rel.size();
    const size_t k = std::min(rel.size() - 1, static_cast<size_t>(0.95 * rel.size()));
    std::nth_element(rel.begin(), rel.begin() + k, rel.end());
    stats.p95RelativeStdError = rel[k];
  }
  stats.frameRelativeStdError = sumMean > 0.0 ? std::sqrt(sumVar) / sumMean : 0.0;
}

TileRenderer::Accumulator makeAccumulator(size_t pixels, int bands, bool electrons) {
  TileRenderer::Accumulator acc;
  acc.sum.assign(pixels * bands, 0.0);
  acc.welford.assign(pixels, Welford{});
  acc.active.assign(pixels, 1);
  if (electrons) acc.electrons.assign(pixels, Welford{});
  return acc;
}

// Per pixel: the mean irradiance per band and the variance of the mean of its total, over the
// samples it took (its Welford count).
void resolveAccumulator(const TileRenderer::Accumulator& acc, IrradianceImage& img) {
  const int nb = img.bands;
  for (size_t p = 0; p < img.pixels(); ++p) {
    const int k = acc.welford[p].n;
    for (int b = 0; b < nb; ++b) img.E[p * nb + b] = k > 0 ? static_cast<float>(acc.sum[p * nb + b] / k) : 0.0f;
    img.variance[p] = k > 1 ? static_cast<float>(acc.welford[p].m2 / (k - 1.0) / k) : 0.0f;
  }
}

// Adaptive sampling to a target relative standard error: passes of doubling size over the
// pixels that have not reached it, until all have, or max_spp, or max_seconds. Random numbers
// stay keyed by (pixel, sample index), so without a time cap the result is deterministic.
IrradianceImage renderAdaptive(const Scene& scene, const Camera& camera, const RenderSettings& settingsIn,
                               const PathIntegrator& integrator, IrradianceImage& img, const std::vector<Tile>& tiles,
                               RenderStats& stats, std::chrono::steady_clock::time_point start) {
  RenderSettings settings = settingsIn;
  settings.spp = settings.maxSpp;  // strata sized for the most samples any pixel may take
  const TileRenderer renderer(scene, camera, settings, integrator, img);
  const size_t n = img.pixels();
  TileRenderer::Accumulator acc = makeAccumulator(n, img.bands, settings.noiseBudget != nullptr);
  std::vector<RayCounts> counts(tiles.size());
  std::vector<uint64_t> aov(tiles.size(), 0);
  tbb::task_arena arena(std::max(1, settings.threads));
  int done = 0, batch = std::max(2, std::min(settingsIn.spp, settings.maxSpp));
  std::string stop = "target reached";
  while (done < settings.maxSpp) {
    const int end = std::min(settings.maxSpp, done + batch);
    arena.execute([&] {
      tbb::parallel_for(tbb::blocked_range<size_t>(0, tiles.size(), 1), [&](const auto& r) {
        for (size_t i = r.begin(); i != r.end(); ++i) renderer.renderPass(tiles[i], done, end, acc, counts[i]);
      });
    });
    done = end;
    size_t active = 0;
    for (size_t p = 0; p < n; ++p) {
      if (!acc.active[p]) continue;
      const double mean = acc.welford[p].mean;
      const double se = std::sqrt(acc.welford[p].m2 / (done - 1.0) / done);
      bool converged;
      if (settings.noiseBudget) {
        // Noise budget: the render's standard error in expected electrons within `fraction` of
        // the pixel's temporal noise √(shot + dark + read²).
        const Sensor& sensor = *settings.noiseBudget->sensor;
        const double read = sensor.desc().noise.read ? sensor.desc().readNoise_e : 0.0;
        const double me = std::max(0.0, acc.electrons[p].mean);
        const double see = std::sqrt(acc.electrons[p].m2 / (done - 1.0) / done);
        converged = see <= settings.noiseBudget->fraction * std::sqrt(me + sensor.meanDarkElectrons() + read * read);
      } else {
        // Converged: relative standard error at target; or no signal at all after a full batch.
        converged = (mean > 0.0 && se <= settings.targetRelativeError * mean) || (mean == 0.0 && se == 0.0);
      }
      if (converged)
        acc.active[p] = 0;
      else
        ++active;
    }
    if (active == 0) break;
    const double elapsed = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    if (done >= settings.maxSpp) {
      stop = "max_spp";
      break;
    }
    if (settings.maxSeconds > 0.0 && elapsed * 2.0 > settings.maxSeconds) {  // the next pass would double the time
      stop = "max_seconds";
      break;
    }
    batch = done;  // doubling
  }
  resolveAccumulator(acc, img);
  img.spp.assign(n, 0);
  for (size_t p = 0; p < n; ++p) img.spp[p] = static_cast<uint32_t>(acc.welford[p].n);
  arena.execute([&] {
    tbb::parallel_for(tbb::blocked_range<size_t>(0, tiles.size(), 1), [&](const auto& r) {
      for (size_t i = r.begin(); i != r.end(); ++i) renderer.aovs(tiles[i], aov[i]);
    });
  });
  stats = RenderStats{};
  for (size_t i = 0; i < tiles.size(); ++i) {
    stats.rays += counts[i];
    stats.aovRays += aov[i];
  }
  stats.adaptiveStop = stop;
  summariseError(img, stats);
  stats.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return img;
}

IrradianceImage renderIrradiance(const Scene& scene, const Camera& camera,
                                 const RenderSettings& settings, RenderStats& stats) {
  const auto start = std::chrono::steady_clock::now();
  IrradianceImage img;
  img.width = camera.intrinsics().width;
  img.height = camera.intrinsics().height;
  img.bands = scene.bands();
  const size_t n = img.pixels();
  img.E.assign(n * img.bands, 0.0f);
  img.variance.assign(n, 0.0f);
  img.depth_m.assign(n, 0.0f);
  img.normal.assign(n * 3, 0.0f);
  img.objectId.assign(n, 0u);
  img.materialId.assign(n, 0u);

  const std::vector<Tile> tiles = makeTiles(img.width, img.height, settings.tileSize);

  const PathIntegrator integrator(scene, settings.integrator);
  if (settings.targetRelativeError > 0.0 || settings.noiseBudget) return renderAdaptive(scene, camera, settings, integrator, img, tiles, stats, start);
  const TileRenderer renderer(scene, camera, settings, integrator, img);
  TileRenderer::Accumulator acc = makeAccumulator(n, img.bands, false);
  std::vector<RayCounts> counts(tiles.size());
  std::vector<uint64_t> aov(tiles.size(), 0);
  tbb::task_arena arena(std::max(1, settings.threads));
  arena.execute([&] {
    tbb::parallel_for(tbb::blocked_range<size_t>(0, tiles.size(), 1), [&](const auto& r) {
      for (size_t i = r.begin(); i != r.end(); ++i) {
        renderer.renderPass(tiles[i], 0, settings.spp, acc, counts[i]);
        renderer.aovs(tiles[i], aov[i]);
        if (settings.progress) {
          const Tile& t = tiles[i];
          settings.progress->advance(1, static_cast<uint64_t>(t.x1 - t.x0) * (t.y1 - t.y0) * settings.spp);
        }
      }
    });
  });
  resolveAccumulator(acc, img);
  stats = RenderStats{};
  for (size_t i = 0; i < tiles.size(); ++i) {
    stats.rays += counts[i];
    stats.aovRays += aov[i];
  }

  summariseError(img, stats);
  stats.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return img;
}

namespace {

// Calls f(packet) for every camera packet of a frame, in the renderer's order, on this thread.
template <class F>
void forEachCameraPacket(const Scene& scene, const Camera& camera, const RenderSettings& settings, F&& f) {
  IrradianceImage none;
  none.width = camera.intrinsics().width;
  const PathIntegrator integrator(scene, settings.integrator);
  const TileRenderer r(scene, camera, settings, integrator, none);
  std::vector<uint32_t> rotation;
  CameraPacket cp;
  for (const Tile& t : makeTiles(camera.intrinsics().width, camera.intrinsics().height, settings.tileSize)) {
    r.strataRotation(t, rotation);
    const int npx = (t.x1 - t.x0) * (t.y1 - t.y0);
    for (int s = 0; s < settings.spp; ++s)
      for (int k0 = 0; k0 < npx; k0 += kPacketSize) {
        r.fillCameraPacket(t, k0, s, rotation.data(), cp);
        f(r, cp);
      }
  }
}

}  // namespace

std::vector<CameraRay> cameraRays(const Scene& scene, const Camera& camera,
                                  const RenderSettings& settings) {
  std::vector<CameraRay> rays;
  forEachCameraPacket(scene, camera, settings, [&](const TileRenderer&, const CameraPacket& cp) {
    for (int i = 0; i < cp.lanes; ++i)
      rays.push_back({{cp.rh.ray.org_x[i], cp.rh.ray.org_y[i], cp.rh.ray.org_z[i]},
                      {cp.rh.ray.dir_x[i], cp.rh.ray.dir_y[i], cp.rh.ray.dir_z[i]},
                      static_cast<uint8_t>(i == 0)});
  });
  return rays;
}

uint64_t traceCameraRays(const Scene& scene, const Camera& camera, const RenderSettings& settings,
                         bool trace) {
  EmbreeScene::setFlushDenormals();
  uint64_t hits = 0;
  forEachCameraPacket(scene, camera, settings, [&](const TileRenderer& r, CameraPacket& cp) {
    if (trace) r.traceCameraPacket(cp);
    for (int i = 0; i < cp.lanes; ++i) hits += cp.rh.hit.geomID[i] != RTC_INVALID_GEOMETRY_ID;
  });
  return hits;
}

}  // namespace camsim
