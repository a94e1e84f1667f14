#include "render/sample_loop.h"

#include <algorithm>
#include <array>
#include <limits>

namespace camsim {

namespace {

template <class Packet>
void setLane(Packet& rh, int i, const glm::dvec3& o, const glm::dvec3& d) {
  rh.ray.org_x[i] = static_cast<float>(o.x);
  rh.ray.org_y[i] = static_cast<float>(o.y);
  rh.ray.org_z[i] = static_cast<float>(o.z);
  rh.ray.dir_x[i] = static_cast<float>(d.x);
  rh.ray.dir_y[i] = static_cast<float>(d.y);
  rh.ray.dir_z[i] = static_cast<float>(d.z);
}

}  // namespace

TileRenderer::TileRenderer(const Scene& scene, const Camera& camera, const SamplingSettings& s, int strataSpp,
                           const PathIntegrator& integrator, const NoiseBudget* budget, IrradianceImage& img)
    : scene_(scene), camera_(camera), s_(s), integrator_(integrator), budget_(budget && budget->enabled() ? budget : nullptr),
      img_(img), rays_(camera, s.seed, strataSpp, s.timing.get(), s.sobol) {}

void TileRenderer::renderPass(const Tile& t, int sBegin, int sEnd, Accumulator& acc, RayCounts& counts,
                              uint32_t strataStream, int indexBase) const {
  EmbreeScene::setFlushDenormals();
  const int tw = t.width(), npx = t.pixels(), nb = img_.bands;
  std::vector<uint32_t> rotation;
  rays_.strataRotation(t, rotation, strataStream);
  auto global = [&](int k) { return static_cast<size_t>(t.y0 + k / tw) * img_.width + (t.x0 + k % tw); };
  // The accumulator's index of the tile's pixel k: its own, or the frame's.
  auto slot = [&](int k) { return acc.tileLocal ? static_cast<size_t>(k) : global(k); };
  bool any = false;
  for (int k = 0; k < npx && !any; ++k) any = acc.active[slot(k)] != 0;
  if (!any) return;
  CameraPacket cp;
  // Without media or motion, the packet's paths leave their first hits' shadow rays to be traced
  // together, those toward one light in packets (PathIntegrator::resolveShadows).
  const bool defer = integrator_.defersShadows();
  std::array<DeferredPath, kPacketSize> paths;
  std::array<BandValues, kPacketSize> radiance;
  for (int s = sBegin; s < sEnd; ++s) {
    for (int k0 = 0; k0 < npx; k0 += kPacketSize) {
      rays_.fill(t, k0, s, rotation.data(), cp, strataStream, indexBase);
      int live = 0;
      for (int i = 0; i < cp.lanes; ++i) {
        if (!acc.sampling(slot(k0 + i), s)) cp.valid[i] = 0;
        live += cp.valid[i] != 0;
      }
      if (live == 0) continue;
      CameraRayGenerator::trace(scene_, cp);
      const CameraPacketHit& rh = cp.rh;
      counts.camera += static_cast<uint64_t>(live);
      if (defer)
        for (DeferredPath& dp : paths) dp.clear();  // an invalid lane's stays empty: zero radiance, unused
      for (int i = 0; i < cp.lanes; ++i) {
        if (!cp.valid[i]) continue;
        SurfaceHit hit;
        const bool found = rh.hit.geomID[i] != RTC_INVALID_GEOMETRY_ID;
        const glm::dvec3 dir = cp.dir(i), org = cp.origin(i);
        if (found)
          scene_.resolveHit(org, dir, rh.hit.instID[0][i], rh.hit.geomID[i], rh.hit.primID[i], rh.hit.u[i], rh.hit.v[i],
                            rh.ray.tfar[i], cp.time[i], hit);
        Sampler sampler = cp.sampler(s_.seed, i, s);
        const double spread = s_.textureFootprint ? cp.spread[i] : 0.0;
        radiance[i] = integrator_.radiance(org, dir, found ? &hit : nullptr, sampler, counts, cp.time[i], spread,
                                           defer ? &paths[i] : nullptr);
      }
      if (defer) integrator_.resolveShadows(paths.data(), cp.lanes, radiance.data());
      for (int i = 0; i < cp.lanes; ++i) {
        if (!cp.valid[i]) continue;
        const size_t p = slot(k0 + i);
        const BandValues E = radiance[i] * camera_.transmittance() * cp.weight[i];
        double total = 0.0;
        for (int b = 0; b < nb; ++b) {
          acc.sum[p * nb + b] += E[b];
          total += E[b];
        }
        acc.welford[p].add(total);
        if (!acc.oddSum.empty() && ((s - indexBase) & 1)) acc.oddSum[p] += total;
        if (budget_) {
          // The sample in expected electrons of this pixel's channel: Σ_b E_b·w_b.
          const size_t g = global(k0 + i);
          const int x = static_cast<int>(g % img_.width), y = static_cast<int>(g / img_.width);
          const BandValues& w = budget_->weightsAt(x, y);
          double e = 0.0;
          for (int b = 0; b < nb; ++b) e += static_cast<double>(E[b]) * w[b];
          acc.electrons[p].add(e);
        }
      }
    }
  }
}

void TileRenderer::aovs(const Tile& t, uint64_t& aovRays) const {
  const int tw = t.width(), npx = t.pixels();
  const FrameTiming* timing = s_.timing.get();
  alignas(32) RTCRayHit8 rh;
  alignas(32) int valid[8];
  glm::dvec3 dirs[8], origins[8], axes[8];
  float times[8] = {0, 0, 0, 0, 0, 0, 0, 0};
  for (int k0 = 0; k0 < npx; k0 += 8) {
    initRayPacket(rh);
    const int lanes = std::min(8, npx - k0);
    for (int i = 0; i < 8; ++i) {
      valid[i] = i < lanes ? -1 : 0;
      if (i >= lanes) continue;
      const int k = k0 + i;
      const int y = t.y0 + k / tw;
      dirs[i] = camera_.direction(t.x0 + k % tw, y);
      origins[i] = camera_.position();
      axes[i] = camera_.axis();
      if (timing) {
        // Ground truth of the row's mid-exposure: the scene and the camera at that instant.
        times[i] = timing->rayTime(y, 0.5);
        if (timing->cameraMoves) {
          const Pose d = timing->cameraDelta(times[i]);
          origins[i] = d.point(origins[i]);
          dirs[i] = d.q.rotate(dirs[i]);
          axes[i] = d.q.rotate(axes[i]);
        }
      }
      setLane(rh, i, origins[i], dirs[i]);
      rh.ray.time[i] = times[i];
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
      scene_.resolveHit(origins[i], dirs[i], rh.hit.instID[0][i], rh.hit.geomID[i], rh.hit.primID[i], rh.hit.u[i], rh.hit.v[i],
                        rh.ray.tfar[i], times[i], hit);
      // A medium's boundary (material none) is no surface: the outputs see what lies beyond it.
      if (scene_.hasBoundedMedia() && !scene_.firstSolid(dirs[i], times[i], hit)) {
        img_.depth_m[p] = std::numeric_limits<float>::infinity();
        continue;
      }
      // Depth along the optical axis of the camera as it was when the ray left.
      img_.depth_m[p] = static_cast<float>(glm::dot(hit.p - origins[i], axes[i]));
      for (int c = 0; c < 3; ++c) img_.normal[p * 3 + c] = static_cast<float>(hit.ng[c]);
      img_.objectId[p] = static_cast<uint32_t>(hit.object + 1);
      img_.materialId[p] = hit.material >= 0 ? static_cast<uint32_t>(hit.material + 1) : 0u;
    }
  }
}

}  // namespace camsim
