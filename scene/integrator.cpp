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
  int heroBand = -1;  // the one band a dispersive refraction left the path carrying, or −1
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
        L += beta * env.environmentRadiance(d) * (static_cast<float>(w) * power(env));
      }
      for (int li : scene_.discs()) {
        // A sun disc, found by this escaping ray: MIS against its cone sampling.
        const Light& sun = lights[li];
        const double pl = sun.discPdf(d, tAbs);
        if (!(pl > 0.0)) continue;
        const double w = prevBsdfPdf > 0.0 ? powerHeuristic(prevBsdfPdf, pl) : 1.0;
        L += beta * sun.discRadiance(d, tAbs) * (static_cast<float>(w) * power(sun));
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

    // Put the normals on the side the light arrives from: opaque surfaces reflect on both sides,
    // and a dielectric knows from this which side of its interface the path is on.
    glm::dvec3 ng = hit->ng, ns = hit->ns;
    const ShadingSide side{glm::dot(ng, wo) >= 0.0, heroBand};
    if (!side.front) {
      ng = -ng;
      ns = -ns;
    }
    if (glm::dot(ns, wo) <= 0.0) ns = ng;  // interpolated normal facing away: use the true one
    // Anisotropic roughness runs along the surface's u direction.
    const Frame frame = mat.anisotropic() ? Frame(ns, hit->dpdu) : Frame(ns);
    const glm::dvec3 woL = frame.toLocal(wo);
    const BandValues kd = mat.albedo(hit->tc);
    const bool transmits = mat.transmits();
    // Ray origins leave the surface on the side their direction goes.
    const double offset = rayOffset(hit->errorScale);
    auto leave = [&](double cosG) { return hit->p + ng * (cosG > 0.0 ? offset : -offset); };
    const bool traceBsdf = depth < settings_.maxBounces || needEmissionRays_;

    // Direct light: one sample of every light, with a shadow ray (none for a mirror or a clear
    // interface, which scatter into delta directions only).
    for (size_t li = 0; li < lights.size() && !mat.deltaOnly(); ++li) {
      const Light& l = lights[li];
      LightSample ls;
      const glm::dvec2 u = sampler.next2D();
      Pose place;
      // Geometry (direction, distance, falloff) at the true surface point; only the shadow ray
      // starts from the offset origin, so the offset never biases the inverse-square law.
      if (!l.sample(hit->p, u, ls, tAbs, placement(static_cast<int>(li), place))) continue;
      const double cosS = glm::dot(ns, ls.wi), cosG = glm::dot(ng, ls.wi);
      // Above the surface; below it too for a dielectric (on the same side of both normals).
      if (transmits ? !(cosS * cosG > 0.0) : (cosS <= 0.0 || cosG <= 0.0)) continue;
      const glm::dvec3 wiL = frame.toLocal(ls.wi);
      const BandValues f = mat.eval(kd, woL, wiL, side);
      if (f.isZero() || ls.Li.isZero()) continue;
      // The shadow ray runs from the offset origin to the sampled point, stopping short of the
      // light's own surface by that surface's offset.
      ++counts.shadow;
      const glm::dvec3 p = leave(cosG);
      if (std::isinf(ls.distance)) {
        if (!scene_.unoccluded(p, ls.wi, kInf, time)) continue;
      } else {
        const glm::dvec3 toLight = ls.point - p;
        const double dist = glm::length(toLight);
        if (!scene_.unoccluded(p, toLight / dist, dist - rayOffset(ls.pointErrorScale), time)) continue;
      }
      const double w = (ls.delta || !traceBsdf) ? 1.0 : powerHeuristic(ls.pdf, mat.pdf(kd, woL, wiL, side));
      L += beta * f * ls.Li * (static_cast<float>(std::abs(cosS) * w / ls.pdf) * power(l));
    }
    if (!traceBsdf) break;

    BsdfSample bs;
    const glm::dvec2 u = sampler.next2D();
    const double uLobe = sampler.next1D();
    if (!mat.sample(kd, woL, u, uLobe, bs, side)) break;
    const glm::dvec3 wi = frame.toWorld(bs.wi);
    const double cosG = glm::dot(ng, wi);
    // A reflection stays above the surface, a refraction goes below (the shading normal's side
    // must agree with the true one's).
    if (transmits ? !(cosG * bs.wi.z > 0.0) : cosG <= 0.0) break;
    beta *= bs.weight;
    heroBand = bs.band;
    emissionOnly = depth >= settings_.maxBounces;
    if (!emissionOnly && depth + 1 >= settings_.rouletteDepth) {
      // Russian roulette: survive with probability max(β), re-weighted, so the estimate stays
      // unbiased and β never grows above 1 for energy-conserving materials.
      const double q = std::min(1.0, static_cast<double>(beta.maxValue()));
      if (sampler.next1D() >= q) break;
      beta *= static_cast<float>(1.0 / q);
    }
    // A delta direction is found by the BSDF only: the emitter it reaches takes full weight.
    prevBsdfPdf = bs.delta ? 0.0 : bs.pdf;
    const glm::dvec3 p = leave(cosG);
    prevP = p;
    d = wi;
    ++counts.bounce;
    hit = scene_.intersect(p, wi, kInf, hitStore, time) ? &hitStore : nullptr;
  }
  return L;
}

}  // namespace camsim
