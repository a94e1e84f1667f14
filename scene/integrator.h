// The radiance integrator: direct lighting with shadow rays for every light, MIS between light
// and BRDF sampling for area and environment lights, and optional path-traced indirect light.
#pragma once

#include <cstdint>
#include <glm/vec3.hpp>
#include <vector>

#include "core/sampler.h"
#include "scene/scene.h"
#include "core/spectrum.h"

namespace camsim {

/// \brief Rays traced, by kind (camera rays are counted by the renderer).
struct RayCounts {
  uint64_t camera = 0, shadow = 0, bounce = 0;
  uint64_t total() const { return camera + shadow + bounce; }
  RayCounts& operator+=(const RayCounts& o) {
    camera += o.camera;
    shadow += o.shadow;
    bounce += o.bounce;
    return *this;
  }
};

struct IntegratorSettings {
  int maxBounces = 0;     ///< indirect bounces after the first hit; 0 = direct light only
  int rouletteDepth = 3;  ///< Russian roulette starts at this bounce
  /// Direct light from one of the selectable lights (Light::selectable), picked at each vertex in
  /// proportion to its Light::selectionWeight there, instead of one sample of each; the other
  /// lights are still sampled at every vertex (render.light_selection).
  bool selectLights = false;
};

/// \brief One path's light as its terms in the order the path found them, its shadow rays
/// left to be traced later, with other paths' (PathIntegrator::resolveShadows): a term counts
/// unless its shadow ray is blocked. Summed in order, the terms give the radiance bit for bit
/// as the path traced at once would.
struct DeferredPath {
  /// A shadow ray, as Scene::unoccluded takes it.
  struct ShadowRay {
    glm::dvec3 o, d;
    double reach;
    float time;
    int key;  ///< the light, so that rays alike are traced together
  };
  std::vector<ShadowRay> rays;
  std::vector<float> values;  ///< the terms' band values, term after term
  std::vector<int> terms;     ///< per term, its shadow ray in `rays`, or −1 for none (an emitter found)
  std::vector<uint8_t> visible;  ///< per ray, filled by resolveShadows
  void clear() {
    rays.clear();
    values.clear();
    terms.clear();
  }
  void add(const BandValues& c, int ray) {
    values.insert(values.end(), c.v.begin(), c.v.begin() + c.n);
    terms.push_back(ray);
  }
};

class PathIntegrator {
 public:
  PathIntegrator(const Scene& scene, IntegratorSettings settings);

  /// \brief Radiance (per band, W·sr⁻¹·m⁻²) arriving at o from direction d (unit).
  /// `firstHit` is the closest hit already found for this ray, or nullptr when it escaped. The
  /// whole path lives at ray time `time` (motion blur: the scene as it is at that instant).
  /// `spread` is the ray's cone angle (rad): the width of the image region the sample stands for
  /// per metre along the ray, which filtered textures are averaged over (0: point lookups).
  /// With `defer` (only where defersShadows()), the light goes to its terms and shadow rays
  /// instead, and the returned value is zero: resolveShadows gives the radiance.
  BandValues radiance(const glm::dvec3& o, const glm::dvec3& d, const SurfaceHit* firstHit,
                      Sampler& sampler, RayCounts& counts, float time = 0.0f, double spread = 0.0,
                      DeferredPath* defer = nullptr) const;
  /// Whether radiance can defer its shadow rays: in a scene without participating media, where
  /// a shadow ray's answer changes nothing but whether its term counts, and without moving
  /// objects or lights (Embree instances with motion blur), which Embree 3.13.5's packet
  /// occlusion did not finish on (configs/examples/sequence.yaml: rtcOccluded16 never returned).
  bool defersShadows() const { return !scene_.hasMedia() && !scene_.hasMovingObjects() && !scene_.hasMovingLights(); }
  /// Traces the shadow rays of paths[0 … n − 1] (n ≤ 16) together, those toward one light in
  /// packets of 16 where there are enough of them, and writes each path's radiance to L[i].
  /// Only the first hits' rays toward lights other than the environment are deferred: those
  /// start side by side and run alike; the others are traced where they are made.
  void resolveShadows(DeferredPath* paths, int n, BandValues* L) const;
  /// Same, tracing the first hit itself.
  BandValues radiance(const glm::dvec3& o, const glm::dvec3& d, Sampler& sampler,
                      RayCounts& counts, float time = 0.0f) const;

  const IntegratorSettings& settings() const { return settings_; }
  /// True when a path can continue past its first hit or pick up emitters by BSDF sampling.
  bool tracesBsdfRays() const { return settings_.maxBounces > 0 || needEmissionRays_; }

 private:
  /// Draws where the ray from its origin scatters in medium m before tMax (t < tMax) or passes
  /// (t ≥ tMax), multiplying beta by the event's weight; false when the path ends.
  bool sampleMediumDistance(const Medium& m, double tMax, int heroBand, glm::dvec2 u, BandValues& beta,
                            double& t) const;
  /// Transmittance along p + s·w for s in (0, reach) starting in `medium`, through medium
  /// boundaries; zero when a surface blocks it.
  BandValues shadowTransmittance(glm::dvec3 p, const glm::dvec3& w, double reach, int medium, float time,
                                 Sampler& sampler) const;
  /// Transmittance of medium m over o + t·d, t in (0, s): exact when homogeneous, ratio tracking
  /// (an unbiased estimate) when heterogeneous.
  BandValues segmentTransmittance(const Medium& m, const glm::dvec3& o, const glm::dvec3& d, double s,
                                  Sampler& sampler) const;
  /// Scene::mediumAt, remembered per thread for the last point asked (a camera's centre).
  int mediumAt(const glm::dvec3& p, float time) const;
  /// sampleMediumDistance for a heterogeneous medium: spectral delta tracking along o + t·d.
  bool deltaTrack(const Medium& m, const glm::dvec3& o, const glm::dvec3& d, double tMax, int heroBand, Sampler& sampler,
                  BandValues& beta, double& t) const;

  /// The light picked at x (receiver null: a point in a medium) by the uniform u in [0, 1) in
  /// proportion to the selectable lights' weights, and its probability; −1 when none can reach x.
  /// `total` gets the weights' sum.
  int selectLight(const glm::dvec3& x, const Receiver* receiver, double t_s, double u, double& prob, double& total) const;

  const Scene& scene_;
  IntegratorSettings settings_;
  bool needEmissionRays_;
  std::vector<int> always_;      ///< lights sampled at every vertex, in order
  std::vector<int> selectable_;  ///< with selectLights, the lights one is picked from
};

}  // namespace camsim
