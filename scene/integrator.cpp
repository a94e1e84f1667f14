#include "scene/integrator.h"

#include <algorithm>
#include <cmath>
#include <glm/geometric.hpp>
#include <limits>

#include "scene/geometry.h"

namespace camsim {

namespace {
constexpr double kInf = std::numeric_limits<double>::infinity();

// Veach's power heuristic (β = 2) for one sample from each of two strategies.
inline double powerHeuristic(double pa, double pb) {
  const double a = pa * pa, b = pb * pb;
  return a + b > 0.0 ? a / (a + b) : 0.0;
}
}  // namespace

PathIntegrator::PathIntegrator(const Scene& scene, IntegratorSettings settings)
    : scene_(scene),
      settings_(settings),
      needEmissionRays_(scene.hasSampledEmitters() || scene.hasEmissiveSurfaces()) {}

BandValues PathIntegrator::radiance(const glm::dvec3& o, const glm::dvec3& d, Sampler& sampler,
                                    RayCounts& counts, float time) const {
  SurfaceHit hit;
  ++counts.camera;
  const bool found = scene_.intersect(o, d, kInf, hit, time);
  return radiance(o, d, found ? &hit : nullptr, sampler, counts, time);
}

BandValues PathIntegrator::radiance(const glm::dvec3& origin, const glm::dvec3& dir,
                                    const SurfaceHit* firstHit, Sampler& sampler,
                                    RayCounts& counts, float time) const {
  const int nb = scene_.bands();
  BandValues L(nb), beta(nb, 1.0f);
  SurfaceHit hitStore;
  const SurfaceHit* hit = firstHit;
  glm::dvec3 d = dir, prevP = origin;
  double prevBsdfPdf = 0.0;  // 0 marks "no MIS": the camera ray
  bool emissionOnly = false;
  const auto& lights = scene_.lights();
  // Flickering lights: their power at the path's time (a factor 1 for steady ones).
  const double tAbs = scene_.hasFlicker() || scene_.hasMovingLights() ? scene_.timeOf(time) : 0.0;
  auto power = [&](const Light& l) { return l.flickers() ? static_cast<float>(l.powerScale(tAbs)) : 1.0f; };
  // A moving area light where its geometry is at the path's time; nullptr for any other light.
  auto placement = [&](int li, Pose& store) -> const Pose* {
    if (!lights[li].isArea() || !lights[li].moves()) return nullptr;
    store = scene_.lightPose(li, time);
    return &store;
  };

  for (int depth = 0;; ++depth) {
    if (!hit) {
      if (scene_.environment() >= 0) {
        const Light& env = lights[scene_.environment()];
        const double w = prevBsdfPdf > 0.0 ? powerHeuristic(prevBsdfPdf, env.pdf(prevP, d, prevP)) : 1.0;
        L += beta * env.bandValue() * (static_cast<float>(w) * power(env));
      }
      break;
    }
    const glm::dvec3 wo = -d;
    if (hit->light >= 0) {
      // Area-light geometry: emits, reflects nothing.
      const Light& l = lights[hit->light];
      Pose place;
      const Pose* at = placement(hit->light, place);
      const double w = prevBsdfPdf > 0.0 ? powerHeuristic(prevBsdfPdf, l.pdf(prevP, d, hit->p, at)) : 1.0;
      L += beta * l.radiance(d, at) * (static_cast<float>(w) * power(l));
      break;
    }
    const Material& mat = scene_.materials()[hit->material];
    if (mat.emits()) {
      // Emissive surfaces are found by camera and BSDF rays only, so no MIS weight.
      if (glm::dot(hit->ng, wo) > 0.0) L += beta * mat.emission();
      break;
    }
    if (emissionOnly) break;

    // Two-sided reflection: put the normals on the side the light arrives from.
    glm::dvec3 ng = hit->ng, ns = hit->ns;
    if (glm::dot(ng, wo) < 0.0) {
      ng = -ng;
      ns = -ns;
    }
    if (glm::dot(ns, wo) <= 0.0) ns = ng;  // interpolated normal facing away: use the true one
    const Frame frame(ns);
    const glm::dvec3 woL = frame.toLocal(wo);
    const BandValues kd = mat.albedo(hit->tc);
    const glm::dvec3 p = hit->p + ng * rayOffset(hit->errorScale);
    const bool traceBsdf = depth < settings_.maxBounces || needEmissionRays_;

    // Direct light: one sample of every light, with a shadow ray.
    for (size_t li = 0; li < lights.size(); ++li) {
      const Light& l = lights[li];
      LightSample ls;
      const glm::dvec2 u = sampler.next2D();
      Pose place;
      // Geometry (direction, distance, falloff) at the true surface point; only the shadow ray
      // starts from the offset origin, so the offset never biases the inverse-square law.
      if (!l.sample(hit->p, u, ls, tAbs, placement(static_cast<int>(li), place))) continue;
      const double cosS = glm::dot(ns, ls.wi);
      if (cosS <= 0.0 || glm::dot(ng, ls.wi) <= 0.0) continue;
      const glm::dvec3 wiL = frame.toLocal(ls.wi);
      const BandValues f = mat.eval(kd, woL, wiL);
      if (f.isZero() || ls.Li.isZero()) continue;
      // The shadow ray runs from the offset origin to the sampled point, stopping short of the
      // light's own surface by that surface's offset.
      ++counts.shadow;
      if (std::isinf(ls.distance)) {
        if (!scene_.unoccluded(p, ls.wi, kInf, time)) continue;
      } else {
        const glm::dvec3 toLight = ls.point - p;
        const double dist = glm::length(toLight);
        if (!scene_.unoccluded(p, toLight / dist, dist - rayOffset(ls.pointErrorScale), time)) continue;
      }
      const double w = (ls.delta || !traceBsdf) ? 1.0 : powerHeuristic(ls.pdf, mat.pdf(kd, woL, wiL));
      L += beta * f * ls.Li * (static_cast<float>(cosS * w / ls.pdf) * power(l));
    }
    if (!traceBsdf) break;

    BsdfSample bs;
    const glm::dvec2 u = sampler.next2D();
    const double uLobe = sampler.next1D();
    if (!mat.sample(kd, woL, u, uLobe, bs)) break;
    const glm::dvec3 wi = frame.toWorld(bs.wi);
    if (glm::dot(ng, wi) <= 0.0) break;
    beta *= bs.weight;
    emissionOnly = depth >= settings_.maxBounces;
    if (!emissionOnly && depth + 1 >= settings_.rouletteDepth) {
      // Russian roulette: survive with probability max(β), re-weighted, so the estimate stays
      // unbiased and β never grows above 1 for energy-conserving materials.
      const double q = std::min(1.0, static_cast<double>(beta.maxValue()));
      if (sampler.next1D() >= q) break;
      beta *= static_cast<float>(1.0 / q);
    }
    prevBsdfPdf = bs.pdf;
    prevP = p;
    d = wi;
    ++counts.bounce;
    hit = scene_.intersect(p, wi, kInf, hitStore, time) ? &hitStore : nullptr;
  }
  return L;
}

}  // namespace camsim
