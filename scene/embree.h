// The one RAII wrapper around Embree 3: device, scene, geometry upload and ray queries.
#pragma once

#include <embree3/rtcore.h>

#include <cstddef>
#include <functional>
#include <limits>
#include <memory>
#include <string>

namespace camsim {

/// A ray's far end as Embree takes it: tMax in float, ∞ where float cannot hold it.
inline float rayTfar(double tMax) {
  return tMax >= std::numeric_limits<float>::max() ? std::numeric_limits<float>::infinity() : static_cast<float>(tMax);
}

/// \brief Owns an RTCDevice and an RTCScene; every Embree call in camsim goes through here.
/// Errors reported by Embree are routed to the logger and, for build-time calls, thrown.
class EmbreeScene {
 public:
  EmbreeScene();
  ~EmbreeScene();
  EmbreeScene(const EmbreeScene&) = delete;
  EmbreeScene& operator=(const EmbreeScene&) = delete;

  /// \brief Adds a triangle mesh sharing the caller's buffers (which must outlive the scene).
  /// `positions` holds xyz floats with 12-byte stride and one padding float after the last vertex.
  unsigned addTriangles(const float* positions, size_t vertexCount, const unsigned* indices,
                        size_t triangleCount);
  /// \brief Adds one analytic sphere (Embree's sphere point geometry); `xyzr` must stay alive.
  unsigned addSphere(const float* xyzr);
  /// \brief A scene on the same device, to be instanced into this one (addInstance): a moving
  /// object's geometry in its own frame, or the static geometry of a scene that has moving parts.
  std::unique_ptr<EmbreeScene> makeChild() const;
  /// Adds an instance of a committed child scene, with the identity transform until
  /// setInstanceMotion moves it.
  unsigned addInstance(const EmbreeScene& child);
  /// An instance placed once and for all by `xfm` (column-major 3 × 4: the linear part's
  /// columns, then the translation).
  unsigned addInstance(const EmbreeScene& child, const float xfm[12]);
  /// \brief The instance's placement at `count` ≥ 1 time steps spread evenly over ray time
  /// [0, 1]: step i maps local x to q_i·x + t_i (Embree interpolates the translation linearly
  /// and the rotation by slerp). `tq` holds tx ty tz qw qx qy qz per step. Call commit() after.
  void setInstanceMotion(unsigned id, const double* tq, int count);
  /// Builds the BVH, after geometry is added or an instance moved; child scenes first.
  void commit();

  RTCScene handle() const { return scene_; }

  /// Closest hit for one ray (incoherent rays: bounces).
  void intersect1(RTCRayHit& rh) const {
    RTCIntersectContext ctx;
    rtcInitIntersectContext(&ctx);
    rtcIntersect1(scene_, &ctx, &rh);
  }
  /// Any hit for one ray; sets ray.tfar to -inf when occluded.
  bool occluded1(RTCRay& r) const {
    RTCIntersectContext ctx;
    rtcInitIntersectContext(&ctx);
    rtcOccluded1(scene_, &ctx, &r);
    return r.tfar < 0.0f;
  }
  /// Any hits for a packet of 16 coherent shadow rays (lanes with valid[i] = −1: rays that start
  /// near one another and head alike, as a camera packet's first hits' toward one light); sets
  /// tfar[i] to −inf where occluded.
  void occluded16(const int* valid, RTCRay16& r) const {
    RTCIntersectContext ctx;
    rtcInitIntersectContext(&ctx);
    ctx.flags = RTC_INTERSECT_CONTEXT_FLAG_COHERENT;
    rtcOccluded16(valid, scene_, &ctx, &r);
  }
  /// Closest hits for a packet of 8 coherent rays (camera rays).
  void intersect8(const int* valid, RTCRayHit8& rh) const {
    RTCIntersectContext ctx;
    rtcInitIntersectContext(&ctx);
    ctx.flags = RTC_INTERSECT_CONTEXT_FLAG_COHERENT;
    rtcIntersect8(valid, scene_, &ctx, &rh);
  }
  void intersectPacket(const int* valid, RTCRayHit8& rh) const { intersect8(valid, rh); }
  void intersectPacket(const int* valid, RTCRayHit16& rh) const { intersect16(valid, rh); }
  /// Closest hits for a packet of 16 coherent rays.
  void intersect16(const int* valid, RTCRayHit16& rh) const {
    RTCIntersectContext ctx;
    rtcInitIntersectContext(&ctx);
    ctx.flags = RTC_INTERSECT_CONTEXT_FLAG_COHERENT;
    rtcIntersect16(valid, scene_, &ctx, &rh);
  }

  /// Sets flush-to-zero and denormals-are-zero for the calling thread, as Embree asks of every
  /// thread that traces.
  static void setFlushDenormals();

 private:
  explicit EmbreeScene(RTCDevice device);
  void check(const char* what) const;
  RTCDevice device_ = nullptr;
  RTCScene scene_ = nullptr;
};

}  // namespace camsim
