// Camera-ray throughput, in one run and on the same rays: camsim's own camera-ray path (ray
// generation with stratified jitter + rtcIntersect16 packets, as the renderer does it) against
// raw Embree on the pre-generated rays with rtcIntersect1 and with rtcIntersect8/16 packets.
// Single-threaded, so that the ratio measures per-ray cost, not scheduling.
//
//   build/bench/bench_camera_rays [CONFIG] [--spp N] [--repeats R]
#include <embree3/rtcore.h>
#include <fmt/format.h>

#include <algorithm>
#include <chrono>
#include <cstring>
#include <limits>
#include <string>
#include <vector>

#include "render/camera_packet.h"
#include "render/frame_job.h"
#include "sim/config.h"
#include "sim/default_config.h"
#include "sim/frame.h"

using namespace camsim;

namespace {

/// \brief One camera ray as the renderer traces it (float, as Embree sees it).
struct TracedRay {
  glm::vec3 origin, direction;
  uint8_t packetStart;  ///< 1 where a new packet of kPacketSize begins
};

// Calls f(packet) for every camera packet of a frame, in the renderer's order (tile, sample,
// packet), on this thread: the renderer's own camera-ray path.
template <class F>
void forEachCameraPacket(const FrameJob& job, F&& f) {
  const Camera& camera = *job.camera;
  // As the renderer builds it (render/sample_loop.cpp): its timing and its Sobol points when on.
  const CameraRayGenerator gen(camera, job.sampling.seed, job.sampling.spp, job.sampling.timing.get(), job.sampling.sobol);
  std::vector<uint32_t> rotation;
  CameraPacket cp;
  for (const Tile& t : makeTiles(camera.intrinsics().width, camera.intrinsics().height, job.sampling.tileSize)) {
    gen.strataRotation(t, rotation);
    for (int s = 0; s < job.sampling.spp; ++s)
      for (int k0 = 0; k0 < t.pixels(); k0 += kPacketSize) {
        gen.fill(t, k0, s, rotation.data(), cp);
        f(cp);
      }
  }
}

// The renderer's camera rays, in its order: the input of the raw-Embree variants.
std::vector<TracedRay> cameraRays(const FrameJob& job) {
  std::vector<TracedRay> rays;
  forEachCameraPacket(job, [&](const CameraPacket& cp) {
    for (int i = 0; i < cp.lanes; ++i)
      rays.push_back({{cp.rh.ray.org_x[i], cp.rh.ray.org_y[i], cp.rh.ray.org_z[i]},
                      {cp.rh.ray.dir_x[i], cp.rh.ray.dir_y[i], cp.rh.ray.dir_z[i]},
                      static_cast<uint8_t>(i == 0)});
  });
  return rays;
}

// Generates and traces the renderer's camera rays on this thread, without shading; returns the
// hits. With trace = false it only generates them (to measure generation alone).
uint64_t traceCameraRays(const FrameJob& job, bool trace = true) {
  EmbreeScene::setFlushDenormals();
  uint64_t hits = 0;
  forEachCameraPacket(job, [&](CameraPacket& cp) {
    if (trace) CameraRayGenerator::trace(*job.scene, cp);
    for (int i = 0; i < cp.lanes; ++i) hits += cp.rh.hit.geomID[i] != RTC_INVALID_GEOMETRY_ID;
  });
  return hits;
}

double seconds(const std::chrono::steady_clock::time_point& t0) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

template <int N, class Packet, class Fn>
uint64_t rawPackets(RTCScene scene, const std::vector<TracedRay>& rays, Fn intersect) {
  uint64_t hits = 0;
  alignas(64) Packet rh;
  alignas(64) int valid[N];
  RTCIntersectContext ctx;
  rtcInitIntersectContext(&ctx);
  ctx.flags = RTC_INTERSECT_CONTEXT_FLAG_COHERENT;
  // Packets follow the renderer's grouping (8 neighbouring pixels); 16-wide packets take two.
  size_t i = 0;
  while (i < rays.size()) {
    int lanes = 0;
    for (; lanes < N && i < rays.size(); ++lanes, ++i) {
      if (lanes > 0 && rays[i].packetStart && N <= kPacketSize) break;
      const TracedRay& r = rays[i];
      rh.ray.org_x[lanes] = r.origin.x;
      rh.ray.org_y[lanes] = r.origin.y;
      rh.ray.org_z[lanes] = r.origin.z;
      rh.ray.dir_x[lanes] = r.direction.x;
      rh.ray.dir_y[lanes] = r.direction.y;
      rh.ray.dir_z[lanes] = r.direction.z;
      rh.ray.tnear[lanes] = 0.0f;
      rh.ray.tfar[lanes] = std::numeric_limits<float>::infinity();
      rh.ray.time[lanes] = 0.0f;
      rh.ray.mask[lanes] = 0xFFFFFFFFu;
      rh.ray.id[lanes] = 0;
      rh.ray.flags[lanes] = 0;
      rh.hit.geomID[lanes] = RTC_INVALID_GEOMETRY_ID;
      rh.hit.instID[0][lanes] = RTC_INVALID_GEOMETRY_ID;
    }
    for (int k = 0; k < N; ++k) valid[k] = k < lanes ? -1 : 0;
    intersect(valid, scene, &ctx, &rh);
    for (int k = 0; k < lanes; ++k) hits += rh.hit.geomID[k] != RTC_INVALID_GEOMETRY_ID;
  }
  return hits;
}

uint64_t rawSingle(RTCScene scene, const std::vector<TracedRay>& rays) {
  uint64_t hits = 0;
  RTCIntersectContext ctx;
  rtcInitIntersectContext(&ctx);
  for (const TracedRay& r : rays) {
    RTCRayHit rh;
    rh.ray = {r.origin.x, r.origin.y, r.origin.z, 0.0f, r.direction.x, r.direction.y, r.direction.z,
              0.0f, std::numeric_limits<float>::infinity(), 0xFFFFFFFFu, 0, 0};
    rh.hit.geomID = RTC_INVALID_GEOMETRY_ID;
    rh.hit.instID[0] = RTC_INVALID_GEOMETRY_ID;
    rtcIntersect1(scene, &ctx, &rh);
    hits += rh.hit.geomID != RTC_INVALID_GEOMETRY_ID;
  }
  return hits;
}

}  // namespace

int main(int argc, char** argv) {
  std::string configPath;
  int spp = 4, repeats = 5;
  for (int i = 1; i < argc; ++i) {
    if (!std::strcmp(argv[i], "--spp") && i + 1 < argc) spp = std::atoi(argv[++i]);
    else if (!std::strcmp(argv[i], "--repeats") && i + 1 < argc) repeats = std::atoi(argv[++i]);
    else configPath = argv[i];
  }
  const Config cfg = configPath.empty()
                         ? parseConfig(defaultConfigYaml(), "<built-in default.yaml>", ".", {})
                         : loadConfigFile(configPath, {});
  FrameJob job = makeFrameJob(cfg);
  job.sampling.spp = spp;
  const Camera& camera = *job.camera;
  const std::vector<TracedRay> rays = cameraRays(job);
  EmbreeScene::setFlushDenormals();
  const RTCScene raw = job.scene->embree().handle();

  struct Row {
    const char* name;
    double best = 1e30;
    uint64_t hits = 0;
  };
  Row camsimRow{"camsim camera rays (generate + packets)"};
  Row single{"raw Embree rtcIntersect1"};
  Row p8{"raw Embree rtcIntersect8"};
  Row p16{"raw Embree rtcIntersect16"};
  Row gen{"camsim ray generation alone (no tracing)"};
  // Interleave the variants so that clock drift and other load affect them alike.
  for (int r = 0; r < repeats; ++r) {
    auto t0 = std::chrono::steady_clock::now();
    camsimRow.hits = traceCameraRays(job);
    camsimRow.best = std::min(camsimRow.best, seconds(t0));
    t0 = std::chrono::steady_clock::now();
    single.hits = rawSingle(raw, rays);
    single.best = std::min(single.best, seconds(t0));
    t0 = std::chrono::steady_clock::now();
    p8.hits = rawPackets<8, RTCRayHit8>(raw, rays, rtcIntersect8);
    p8.best = std::min(p8.best, seconds(t0));
    t0 = std::chrono::steady_clock::now();
    p16.hits = rawPackets<16, RTCRayHit16>(raw, rays, rtcIntersect16);
    p16.best = std::min(p16.best, seconds(t0));
    t0 = std::chrono::steady_clock::now();
    gen.hits = traceCameraRays(job, false);
    gen.best = std::min(gen.best, seconds(t0));
  }
  const double n = static_cast<double>(rays.size());
  fmt::print("scene: {}, {}x{} px, {} spp, {} camera rays, best of {} runs, 1 thread\n",
             cfg.source, camera.intrinsics().width, camera.intrinsics().height, spp, rays.size(), repeats);
  for (const Row* row : {&camsimRow, &single, &p8, &p16, &gen})
    fmt::print("  {:<48} {:8.2f} Mrays/s  (hits {})\n", row->name, n / row->best * 1e-6, row->hits);
  fmt::print("ratio camsim / raw rtcIntersect8:  {:.3f}\n", p8.best / camsimRow.best);
  fmt::print("ratio camsim / raw rtcIntersect16: {:.3f}\n", p16.best / camsimRow.best);
  fmt::print("ratio camsim / raw rtcIntersect1:  {:.3f}\n", single.best / camsimRow.best);
  fmt::print("ns per ray: camsim {:.1f} = generation {:.1f} + tracing; raw rtcIntersect16 {:.1f}\n",
             camsimRow.best / n * 1e9, gen.best / n * 1e9, p16.best / n * 1e9);
  const bool same = camsimRow.hits == single.hits && single.hits == p8.hits && p8.hits == p16.hits;
  fmt::print("same hits in every variant: {}\n", same ? "yes" : "NO");
  return same ? 0 : 1;
}
