// Camera rays in packets: stratified pixel and aperture samples, keyed by (seed, pixel, sample),
// turned into rays by the camera and traced 16 at a time (rtcIntersect16).
#pragma once

#include <cstdint>
#include <embree3/rtcore_ray.h>
#include <glm/vec3.hpp>
#include <limits>
#include <type_traits>
#include <vector>

#include "core/sampler.h"
#include "optics/camera.h"
#include "render/sampling.h"
#include "render/tiles.h"
#include "scene/scene.h"

namespace camsim {

/// Camera rays per Embree packet.
inline constexpr int kPacketSize = 16;
using CameraPacketHit = std::conditional_t<kPacketSize == 16, RTCRayHit16, RTCRayHit8>;

/// Fresh rays of an Embree packet: t in [0, ∞), every mask bit, no hit yet.
template <class Packet>
void initRayPacket(Packet& rh) {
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

/// \brief One packet of camera rays and their hits.
struct CameraPacket {
  CameraPacket();
  alignas(64) CameraPacketHit rh;
  alignas(64) int valid[kPacketSize];
  float ox[kPacketSize], oy[kPacketSize], oz[kPacketSize];
  float dx[kPacketSize], dy[kPacketSize], dz[kPacketSize];
  float weight[kPacketSize];  ///< radiance → focal-plane irradiance (before T)
  float time[kPacketSize];    ///< ray time (0 without a frame timing)
  /// The ray cone's angle (rad): its sample's stratum of the pixel seen from the camera, which
  /// filtered textures average over.
  float spread[kPacketSize];
  uint64_t pixel[kPacketSize];
  uint32_t block[4][kPacketSize];  ///< each lane's first Philox block; words 0, 1 jitter the ray
  /// Sobol sampling: each lane's sequence key and the packet's index in the sequence.
  uint64_t sobolKey[kPacketSize];
  uint32_t sobolSample = 0;
  bool sobol = false;
  int lanes = 0;
  glm::dvec3 origin(int i) const { return {ox[i], oy[i], oz[i]}; }
  glm::dvec3 dir(int i) const { return {dx[i], dy[i], dz[i]}; }
  /// The lane's random stream for shading, continuing after the camera's four values (pixel
  /// jitter, aperture sample).
  Sampler sampler(uint64_t seed, int i, int sample) const;
};

/// \brief Makes a frame's camera rays: `spp` strata over each pixel's active area (a centred
/// square of side √(fill factor)) and over the aperture, in an order rotated per pixel.
class CameraRayGenerator {
 public:
  /// With `timing`, each ray also gets a time within its row's exposure, stratified over the
  /// samples, and a moving camera's rays are moved to their time.
  /// With `sobol`, the pixel, lens and time samples are dimensions 0, 1 and 2 of each pixel's
  /// Owen-scrambled Sobol sequence (core/sampler.h), and the lanes' samplers go on from there.
  CameraRayGenerator(const Camera& camera, uint64_t seed, int spp, const FrameTiming* timing = nullptr, bool sobol = false);

  /// Per-pixel rotation of the stratum order (pixel strata, aperture strata, time strata): with
  /// spp < strata every stratum is equally likely to be used, so the footprint is sampled
  /// without bias.
  /// `stream` gives independent rotations (adaptive sampling's second phase takes stream 1, so
  /// which strata its samples use does not depend on those the pilot used).
  void strataRotation(const Tile& t, std::vector<uint32_t>& rotation, uint32_t stream = 0) const;
  /// Fills the camera rays of pixels k0..k0+15 of a tile for sample s (lanes past the tile are
  /// masked off). Each lane's sampler continues into the integrator. With Sobol sampling the
  /// sample is s − indexBase of the sequence of `stream` (no rotation needed).
  void fill(const Tile& t, int k0, int s, const uint32_t* rotation, CameraPacket& cp, uint32_t stream = 0,
            int indexBase = 0) const;
  /// Traces the packet's valid lanes.
  static void trace(const Scene& scene, CameraPacket& cp) { scene.embree().intersectPacket(cp.valid, cp.rh); }

 private:
  /// The lanes' rays from their pixel positions, aperture samples and exposure fractions tu.
  void finishRays(const int* row, const double* x, const double* y, const double* lu, const double* lv, const double* tu,
                  CameraPacket& cp) const;
  uint64_t pixelKey(const Tile& t, int k) const { return camera_.pixels().keyOf(t.x0 + k % t.width(), t.y0 + k / t.width()); }

  const Camera& camera_;
  uint64_t seed_;
  int strataX_ = 1, strataY_ = 1;
  double invStrataX_ = 1.0, invStrataY_ = 1.0;
  std::vector<double> cellX_, cellY_;  // stratum column and row of each cell
  uint64_t lensStride_ = 1, timeStride_ = 1;
  const FrameTiming* timing_ = nullptr;
  bool sobol_ = false;
  double activeSide_ = 1.0;
  double stratumAngle_ = 0.0;  // a stratum's width seen from the centre of projection, on axis (rad)
};

}  // namespace camsim
