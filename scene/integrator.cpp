#include "scene/integrator.h"

#include <algorithm>
#include <cmath>
#include <glm/geometric.hpp>
#include <limits>
#include <stdexcept>

#include "scene/embree.h"
#include "scene/geometry.h"

namespace camsim {

namespace {
constexpr double kInf = std::numeric_limits<double>::infinity();
// Medium boundaries a path or a shadow ray may cross before it is given up (a guard against
// rays caught between coincident boundaries).
constexpr int kMaxCrossings = 64;

// Shadow rays toward one light, fewer than this in a packet, are traced one by one: a
// packet's traversal costs more than a few single rays'
// (2 to 8 here made no difference: bench/RESULTS.md, shadow rays in packets).
constexpr int kLeastPacket = 4;

// Veach's power heuristic (β = 2) for one sample from each of two strategies.
inline double powerHeuristic(double pa, double pb) {
  const double a = pa * pa, b = pb * pb;
  return a + b > 0.0 ? a / (a + b) : 0.0;
}
}  // namespace

bool PathIntegrator::sampleMediumDistance(const Medium& m, double tMax, int heroBand, glm::dvec2 u, BandValues& beta,
                                          double& t) const {
  // Free-flight distance from one band's σ_t (the path's band, or one chosen uniformly), weighted
  // by the balance heuristic over the bands (one-sample MIS), so every band's estimate is
  // unbiased whatever its own σ_t: scattering at t weighs σ_s·T(t) / mean(σ_t·T(t)), passing to
  // tMax weighs T(tMax) / mean(T(tMax)).
  const BandValues& st = m.sigmaT();
  const int nb = st.n;
  const int b = heroBand >= 0 ? heroBand : std::min(nb - 1, static_cast<int>(u.x * nb));
  t = st[b] > 0.0f ? -std::log1p(-u.y) / st[b] : kInf;
  const int b0 = heroBand >= 0 ? heroBand : 0, b1 = heroBand >= 0 ? heroBand + 1 : nb;
  const bool scatter = t < tMax;
  const double at = scatter ? t : tMax;
  const BandValues tr = m.transmittance(at);
  double mean = 0.0;
  for (int k = b0; k < b1; ++k) mean += scatter ? static_cast<double>(st[k]) * tr[k] : tr[k];
  mean /= (b1 - b0);
  if (!(mean > 0.0)) return false;
  for (int k = 0; k < nb; ++k)
    beta[k] *= static_cast<float>((scatter ? static_cast<double>(m.sigmaS()[k]) * tr[k] : tr[k]) / mean);
  return !beta.isZero();
}

int PathIntegrator::mediumAt(const glm::dvec3& p, float time) const {
  if (!scene_.hasBoundedMedia()) return scene_.sceneMedium();
  // Every path of a pinhole camera starts at the same point: each thread keeps its last answer.
  // (Keyed by the scene's generation: another scene, or this one's objects moved, asks anew.)
  struct Last {
    uint64_t generation = 0;
    glm::dvec3 p{0.0};
    float time = 0.0f;
    int medium = -1;
  };
  thread_local Last last;
  if (last.generation == scene_.generation() && last.p == p && last.time == time) return last.medium;
  last = {scene_.generation(), p, time, scene_.mediumAt(p, time)};
  return last.medium;
}

BandValues PathIntegrator::segmentTransmittance(const Medium& m, const glm::dvec3& o, const glm::dvec3& d, double s,
                                                Sampler& sampler) const {
  if (!m.heterogeneous()) return m.transmittance(s);
  // Ratio tracking (Novák et al. 2014): tentative collisions at the majorant's rate, each
  // multiplying every band by its null-collision probability 1 − σ_t(x)/μ, an unbiased estimate
  // of exp(−∫σ_t) in [0, 1].
  BandValues tr(m.sigmaT().n, 1.0f);
  double t0, t1;
  if (!m.clip(o, d, s, t0, t1) || !(m.majorant() > 0.0)) return tr;
  const double mu = m.majorant();
  for (double t = t0;;) {
    t -= std::log1p(-sampler.next1D()) / mu;
    if (!(t < t1)) return tr;
    const double rho = m.density(o + d * t);
    for (int k = 0; k < tr.n; ++k) tr[k] *= static_cast<float>(1.0 - rho * m.sigmaT()[k] / mu);
    if (tr.maxValue() < 1e-6f) {
      // Russian roulette on a nearly opaque stretch, so that thick media end their walk.
      if (sampler.next1D() >= 0.5) return BandValues(tr.n);
      tr *= 2.0f;
    }
  }
}

bool PathIntegrator::deltaTrack(const Medium& m, const glm::dvec3& o, const glm::dvec3& d, double tMax, int heroBand,
                                Sampler& sampler, BandValues& beta, double& t) const {
  // Delta tracking with spectral weights (Kutz et al. 2017, "Spectral and decomposition
  // tracking"): tentative collisions at the grey majorant μ; each is real with probability
  // P = mean(β·σ_t)/mean(β·μ) over the path's bands, and then scatters with weight
  // σ_s/(μ·P), else it is null with weight (μ − σ_t)/(μ·(1 − P)). Unbiased in every band.
  t = kInf;
  double t0, t1;
  if (!m.clip(o, d, tMax, t0, t1) || !(m.majorant() > 0.0)) return true;
  const double mu = m.majorant();
  const int nb = beta.n, b0 = heroBand >= 0 ? heroBand : 0, b1 = heroBand >= 0 ? heroBand + 1 : nb;
  for (double s = t0;;) {
    s -= std::log1p(-sampler.next1D()) / mu;
    if (!(s < t1)) return true;  // passes the grid: weight 1
    const double rho = m.density(o + d * s);
    double real = 0.0, all = 0.0;
    for (int k = b0; k < b1; ++k) {
      real += static_cast<double>(beta[k]) * rho * m.sigmaT()[k];
      all += static_cast<double>(beta[k]) * mu;
    }
    const double P = all > 0.0 ? std::clamp(real / all, 0.0, 1.0) : 0.0;
    if (sampler.next1D() < P) {
      for (int k = 0; k < nb; ++k) beta[k] *= static_cast<float>(rho * m.sigmaS()[k] / (mu * P));
      t = s;
      return !beta.isZero();
    }
    for (int k = 0; k < nb; ++k) beta[k] *= static_cast<float>((mu - rho * m.sigmaT()[k]) / (mu * (1.0 - P)));
    if (beta.isZero()) return false;
  }
}

BandValues PathIntegrator::shadowTransmittance(glm::dvec3 p, const glm::dvec3& w, double reach, int medium,
                                               float time, Sampler& sampler) const {
  const int nb = scene_.bands();
  BandValues tr(nb, 1.0f);
  // Nothing in the way (no boundary either): one stretch of the medium it starts in.
  if (scene_.unoccluded(p, w, reach, time))
    return medium >= 0 ? segmentTransmittance(scene_.media()[medium], p, w, std::max(reach, 0.0), sampler) : tr;
  if (!scene_.hasBoundedMedia()) return BandValues(nb);  // no boundaries: a surface blocks it
  // Through medium boundaries (which let it pass), each stretch in its own medium.
  for (int i = 0; i <= kMaxCrossings; ++i) {
    if (!(reach > 0.0)) return tr;
    SurfaceHit h;
    const bool found = scene_.intersect(p, w, reach, h, time);
    const double seg = found ? h.t : reach;
    if (medium >= 0) {
      tr *= segmentTransmittance(scene_.media()[medium], p, w, seg, sampler);
      if (tr.isZero()) return tr;
    }
    if (!found) return tr;
    if (h.material < 0 || !scene_.materials()[h.material].isInterface()) return BandValues(nb);
    medium = scene_.mediumBeyond(h.object, h.ng, w);
    p = pastSurface(h, w);
    reach -= seg;
  }
  return BandValues(nb);
}

PathIntegrator::PathIntegrator(const Scene& scene, IntegratorSettings settings)
    : scene_(scene),
      settings_(settings),
      needEmissionRays_(scene.hasSampledEmitters() || scene.hasEmissiveSurfaces()) {
  const auto& lights = scene.lights();
  for (int i = 0; i < static_cast<int>(lights.size()); ++i)
    (settings_.selectLights && lights[i].selectable() ? selectable_ : always_).push_back(i);
}

int PathIntegrator::selectLight(const glm::dvec3& x, const Receiver* receiver, double t_s, double u, double& prob,
                                double& total) const {
  const auto& lights = scene_.lights();
  thread_local std::vector<double> w;
  w.resize(selectable_.size());
  double sum = 0.0;
  for (size_t k = 0; k < selectable_.size(); ++k) sum += w[k] = lights[selectable_[k]].selectionWeight(x, receiver, t_s);
  total = sum;
  if (!(sum > 0.0)) return -1;
  // The first light whose running sum passes u·sum (the last one that can reach x, whatever
  // rounding leaves of the sum).
  const double target = u * sum;
  double acc = 0.0;
  size_t pick = selectable_.size();
  for (size_t k = 0; k < selectable_.size(); ++k) {
    if (!(w[k] > 0.0)) continue;
    pick = k;
    acc += w[k];
    if (target < acc) break;
  }
  prob = w[pick] / sum;
  return selectable_[pick];
}

BandValues PathIntegrator::radiance(const glm::dvec3& o, const glm::dvec3& d, Sampler& sampler,
                                    RayCounts& counts, float time) const {
  SurfaceHit hit;
  ++counts.camera;
  const bool found = scene_.intersect(o, d, kInf, hit, time);
  return radiance(o, d, found ? &hit : nullptr, sampler, counts, time);
}

BandValues PathIntegrator::radiance(const glm::dvec3& origin, const glm::dvec3& dir,
                                    const SurfaceHit* firstHit, Sampler& sampler,
                                    RayCounts& counts, float time, double spread, DeferredPath* defer) const {
  const int nb = scene_.bands();
  BandValues L(nb), beta(nb, 1.0f);
  if (defer && !defersShadows()) throw std::logic_error("PathIntegrator::radiance: shadow rays deferred in a scene with media or motion");
  // Light found without a shadow ray (an emitter the path reaches): into L, or the path's next term.
  auto emitted = [&](const BandValues& c) {
    if (defer) defer->add(c, -1);
    else L += c;
  };
  SurfaceHit hitStore;
  const SurfaceHit* hit = firstHit;
  glm::dvec3 d = dir, prevP = origin;
  double prevBsdfPdf = 0.0;  // 0 marks "no MIS": the camera ray
  // The surface the last BSDF sample left (a uniform environment's light samples follow its
  // cosine); none after a medium's scattering.
  Receiver prevReceiver;
  bool prevOnSurface = false;
  bool emissionOnly = false;
  // Where the last vertex picked a light by its weight (render.light_selection), for the MIS
  // weight of an emitter its BSDF sample finds: the point, its receiver, the weights' sum.
  struct {
    glm::dvec3 at{0.0};
    Receiver receiver{glm::dvec3(0.0, 0.0, 1.0), false};
    bool onSurface = false;
    double total = 0.0;
  } picked;
  int heroBand = -1;  // the one band a dispersive refraction left the path carrying, or −1
  const auto& lights = scene_.lights();
  // Participating media: only a scene with one runs any of their code. `rayO` is where the
  // current ray starts (past a crossed medium boundary), prevP the last scattering vertex.
  const bool media = scene_.hasMedia();
  int medium = media ? mediumAt(origin, time) : -1;
  glm::dvec3 rayO = origin;
  int crossings = 0;
  // Filtered textures: the ray cone's width grows by `spread` per metre along the path (kept
  // through bounces: a conservative footprint after a curved or rough one).
  const bool footprints = spread > 0.0 && scene_.needsFootprints();
  double coneWidth = 0.0;
  // Flickering lights: their power at the path's time (a factor 1 for steady ones).
  const double tAbs = scene_.hasFlicker() || scene_.hasMovingLights() ? scene_.timeOf(time) : 0.0;
  auto power = [&](const Light& l) { return l.flickers() ? static_cast<float>(l.powerScale(tAbs)) : 1.0f; };
  // A moving area light where its geometry is at the path's time; nullptr for any other light.
  auto placement = [&](int li, Pose& store) -> const Pose* {
    if (!lights[li].isArea() || !lights[li].moves()) return nullptr;
    store = scene_.lightPose(li, time);
    return &store;
  };

  const auto roulette = [&](int depth) {
    // Russian roulette: survive with probability max(β), re-weighted, so the estimate stays
    // unbiased and β never grows above 1 for energy-conserving materials.
    if (emissionOnly || depth + 1 < settings_.rouletteDepth) return true;
    const double q = std::min(1.0, static_cast<double>(beta.maxValue()));
    if (sampler.next1D() >= q) return false;
    beta *= static_cast<float>(1.0 / q);
    return true;
  };

  for (int depth = 0;; ++depth) {
    if (media && medium >= 0) {
      // The segment from rayO to the hit (or to infinity) crosses a medium: it scatters there,
      // or the path passes with its transmittance.
      const Medium& m = scene_.media()[medium];
      const double tMax = hit ? hit->t : kInf;
      if (emissionOnly || !m.scatters()) {
        // Looking for an emitter only, or a pure absorber: the exact transmittance.
        beta *= segmentTransmittance(m, rayO, d, tMax, sampler);
        if (beta.isZero()) break;
      } else {
        double tScatter = 0.0;
        const bool alive = m.heterogeneous() ? deltaTrack(m, rayO, d, tMax, heroBand, sampler, beta, tScatter)
                                             : sampleMediumDistance(m, tMax, heroBand, sampler.next2D(), beta, tScatter);
        if (!alive) break;
        if (tScatter < tMax) {
          const glm::dvec3 ps = rayO + d * tScatter;
          coneWidth += spread * tScatter;
          const bool traceBsdf = depth < settings_.maxBounces || needEmissionRays_;
          // Direct light at the scattering point: one sample of every light (or of the lights
          // selection leaves, and one picked from the rest), its shadow ray attenuated on its
          // way out, MIS against phase-function sampling.
          auto oneLight = [&](int li, double pick) {
            const Light& l = lights[li];
            LightSample ls;
            const glm::dvec2 u = sampler.next2D();
            Pose place;
            if (!l.sample(ps, u, ls, tAbs, placement(li, place))) return;
            if (ls.Li.isZero()) return;
            const double ph = henyeyGreenstein(glm::dot(d, ls.wi), m.g());
            ++counts.shadow;
            const double reach = std::isinf(ls.distance) ? kInf : ls.distance - rayOffset(ls.pointErrorScale);
            const BandValues tr = shadowTransmittance(ps, ls.wi, reach, medium, time, sampler);
            if (tr.isZero()) return;
            const double pdf = pick * ls.pdf;  // the light's pick times its own sample's density
            const double w = (ls.delta || !traceBsdf) ? 1.0 : powerHeuristic(pdf, ph);
            L += beta * tr * ls.Li * (static_cast<float>(ph * w / pdf) * power(l));
          };
          for (int li : always_) oneLight(li, 1.0);
          if (!selectable_.empty()) {
            double pick = 0.0;
            const int li = selectLight(ps, nullptr, tAbs, sampler.next1D(), pick, picked.total);
            picked.at = ps;
            picked.onSurface = false;
            if (li >= 0) oneLight(li, pick);
          }
          if (!traceBsdf) break;
          const glm::dvec3 wi = sampleHenyeyGreenstein(d, m.g(), sampler.next2D());
          emissionOnly = depth >= settings_.maxBounces;
          if (!roulette(depth)) break;
          prevBsdfPdf = henyeyGreenstein(glm::dot(d, wi), m.g());
          prevOnSurface = false;
          prevP = rayO = ps;
          d = wi;
          ++counts.bounce;
          hit = scene_.intersect(ps, wi, kInf, hitStore, time) ? &hitStore : nullptr;
          continue;
        }
      }
    }
    if (!hit) {
      if (scene_.environment() >= 0) {
        const Light& env = lights[scene_.environment()];
        const double w = prevBsdfPdf > 0.0
                             ? powerHeuristic(prevBsdfPdf, env.pdf(prevP, d, prevP, nullptr, prevOnSurface ? &prevReceiver : nullptr))
                             : 1.0;
        emitted(beta * env.environmentRadiance(d) * (static_cast<float>(w) * power(env)));
      }
      for (int li : scene_.discs()) {
        // A sun disc, found by this escaping ray: MIS against its cone sampling.
        const Light& sun = lights[li];
        const double pl = sun.discPdf(d, tAbs);
        if (!(pl > 0.0)) continue;
        const double w = prevBsdfPdf > 0.0 ? powerHeuristic(prevBsdfPdf, pl) : 1.0;
        emitted(beta * sun.discRadiance(d, tAbs) * (static_cast<float>(w) * power(sun)));
      }
      break;
    }
    const glm::dvec3 wo = -d;
    coneWidth += spread * hit->t;
    if (hit->light >= 0) {
      // Area-light geometry: emits, reflects nothing.
      const Light& l = lights[hit->light];
      Pose place;
      const Pose* at = placement(hit->light, place);
      double w = 1.0;
      if (prevBsdfPdf > 0.0) {
        double lightPdf = l.pdf(prevP, d, hit->p, at);
        // A light picked by its weight: times the chance the last vertex had of picking it.
        if (!selectable_.empty() && l.selectable())
          lightPdf *= picked.total > 0.0
                          ? l.selectionWeight(picked.at, picked.onSurface ? &picked.receiver : nullptr, tAbs) / picked.total
                          : 0.0;
        w = powerHeuristic(prevBsdfPdf, lightPdf);
      }
      emitted(beta * l.radiance(d, at) * (static_cast<float>(w) * power(l)));
      break;
    }
    const Material& mat = scene_.materials()[hit->material];
    if (media && mat.isInterface()) {
      // A medium's boundary and nothing else: the ray goes on into the medium beyond, and the
      // crossing is no bounce.
      if (++crossings > kMaxCrossings) break;
      medium = scene_.mediumBeyond(hit->object, hit->ng, d);
      rayO = pastSurface(*hit, d);
      hit = scene_.intersect(rayO, d, kInf, hitStore, time) ? &hitStore : nullptr;
      --depth;
      continue;
    }
    if (mat.emits()) {
      // Emissive surfaces are found by camera and BSDF rays only, so no MIS weight.
      if (glm::dot(hit->ng, wo) > 0.0) emitted(beta * mat.emission());
      break;
    }
    if (emissionOnly) break;

    // Put the normals on the side the light arrives from: opaque surfaces reflect on both sides,
    // and a dielectric knows from this which side of its interface the path is on.
    // The material's parameters here: textures and maps over the sample's footprint.
    const TexCoord tc = footprints && mat.usesFootprint() ? withFootprint(*hit, d, coneWidth) : hit->tc;
    const Shading sh = mat.shading(tc);
    glm::dvec3 ng = hit->ng, ns = mat.hasNormalMap() ? mat.mappedNormal(hit->ns, hit->dpdu, hit->dpdv, tc) : hit->ns;
    const ShadingSide side{glm::dot(ng, wo) >= 0.0, heroBand};
    if (!side.front) {
      ng = -ng;
      ns = -ns;
    }
    if (glm::dot(ns, wo) <= 0.0) ns = ng;  // interpolated normal facing away: use the true one
    // Anisotropic roughness runs along the surface's u direction.
    const Frame frame = mat.anisotropic() ? Frame(ns, hit->dpdu) : Frame(ns);
    const glm::dvec3 woL = frame.toLocal(wo);
    const bool transmits = mat.transmits();
    // Ray origins leave the surface on the side their direction goes.
    const double offset = rayOffset(hit->errorScale);
    auto leave = [&](double cosG) { return hit->p + ng * (cosG > 0.0 ? offset : -offset); };
    const bool traceBsdf = depth < settings_.maxBounces || needEmissionRays_;
    const Receiver receiver{ns, transmits};

    // Direct light: one sample of every light (or of the lights selection leaves, and one picked
    // from the rest), with a shadow ray (none for a mirror or a clear interface, which scatter
    // into delta directions only).
    auto oneLight = [&](int li, double pick) {
      const Light& l = lights[li];
      LightSample ls;
      const glm::dvec2 u = sampler.next2D();
      Pose place;
      // Geometry (direction, distance, falloff) at the true surface point; only the shadow ray
      // starts from the offset origin, so the offset never biases the inverse-square law.
      if (!l.sample(hit->p, u, ls, tAbs, placement(li, place), &receiver)) return;
      const double cosS = glm::dot(ns, ls.wi), cosG = glm::dot(ng, ls.wi);
      // Above the surface; below it too for a dielectric (on the same side of both normals).
      if (transmits ? !(cosS * cosG > 0.0) : (cosS <= 0.0 || cosG <= 0.0)) return;
      const glm::dvec3 wiL = frame.toLocal(ls.wi);
      const BandValues f = mat.eval(sh, woL, wiL, side);
      if (f.isZero() || ls.Li.isZero()) return;
      // The shadow ray runs from the offset origin to the sampled point, stopping short of the
      // light's own surface by that surface's offset.
      ++counts.shadow;
      // Deferred, and traced with the other paths' toward the same light, where they run alike:
      // from the first hits toward a light of one place or direction. An environment's are
      // spread over the sky, and those from later vertices start apart.
      const bool coherent = depth == 0 && l.type() != LightDesc::Type::Environment;
      const glm::dvec3 p = leave(cosG);
      glm::dvec3 toward = ls.wi;
      double reach = kInf;
      if (!std::isinf(ls.distance)) {
        // A sphere's: to the point lifted off its surface along the normal; the others': to
        // the point, less its offset along the ray.
        const bool lift = ls.normal != glm::dvec3(0.0);
        const glm::dvec3 toLight = (lift ? ls.point + ls.normal * rayOffset(ls.pointErrorScale) : ls.point) - p;
        const double dist = glm::length(toLight);
        toward = toLight / dist;
        reach = lift ? dist : dist - rayOffset(ls.pointErrorScale);
      }
      BandValues tr;
      if (media) {
        // Through the medium on the light's side: across the surface for a transmission.
        tr = shadowTransmittance(p, toward, reach, cosG > 0.0 ? medium : scene_.mediumBeyond(hit->object, hit->ng, ls.wi), time,
                                 sampler);
        if (tr.isZero()) return;
      } else if (!(defer && coherent) && !scene_.unoccluded(p, toward, reach, time)) {
        return;
      }
      const double pdf = pick * ls.pdf;  // the light's pick times its own sample's density
      const double w = (ls.delta || !traceBsdf) ? 1.0 : powerHeuristic(pdf, mat.pdf(sh, woL, wiL, side));
      const BandValues c = beta * f * ls.Li * (static_cast<float>(std::abs(cosS) * w / pdf) * power(l));
      if (defer) {
        // The term counts once its shadow ray, traced with other paths', is found unblocked; a
        // ray that reaches nothing is unblocked, as Scene::unoccluded has it.
        if (!coherent || !(reach > 0.0)) {
          defer->add(c, -1);
          return;
        }
        defer->add(c, static_cast<int>(defer->rays.size()));
        defer->rays.push_back({p, toward, reach, time, li});
        return;
      }
      L += media ? c * tr : c;
    };
    if (!mat.deltaOnly()) {
      for (int li : always_) oneLight(li, 1.0);
      if (!selectable_.empty()) {
        double pick = 0.0;
        const int li = selectLight(hit->p, &receiver, tAbs, sampler.next1D(), pick, picked.total);
        picked.at = hit->p;
        picked.receiver = receiver;
        picked.onSurface = true;
        if (li >= 0) oneLight(li, pick);
      }
    }
    if (!traceBsdf) break;

    BsdfSample bs;
    const glm::dvec2 u = sampler.next2D();
    const double uLobe = sampler.next1D();
    if (!mat.sample(sh, woL, u, uLobe, bs, side)) break;
    const glm::dvec3 wi = frame.toWorld(bs.wi);
    const double cosG = glm::dot(ng, wi);
    // A reflection stays above the surface, a refraction goes below (the shading normal's side
    // must agree with the true one's).
    if (transmits ? !(cosG * bs.wi.z > 0.0) : cosG <= 0.0) break;
    beta *= bs.weight;
    heroBand = bs.band;
    emissionOnly = depth >= settings_.maxBounces;
    if (!roulette(depth)) break;
    // A delta direction is found by the BSDF only: the emitter it reaches takes full weight.
    prevBsdfPdf = bs.delta ? 0.0 : bs.pdf;
    prevReceiver = receiver;
    prevOnSurface = true;
    const glm::dvec3 p = leave(cosG);
    if (media) {
      if (cosG < 0.0) medium = scene_.mediumBeyond(hit->object, hit->ng, wi);  // refracted into the other side
      rayO = p;
    }
    prevP = p;
    d = wi;
    ++counts.bounce;
    hit = scene_.intersect(p, wi, kInf, hitStore, time) ? &hitStore : nullptr;
  }
  return L;
}

void PathIntegrator::resolveShadows(DeferredPath* paths, int n, BandValues* L) const {
  // The rays grouped by key, those toward one light together, each group in path order: the keys in the order first met, then a counting sort by group.
  thread_local std::vector<int> keys, groupOf, start;
  thread_local std::vector<uint32_t> order;  // path << 28 | ray (at most 16 paths)
  keys.clear();
  groupOf.clear();
  size_t total = 0;
  for (int i = 0; i < n; ++i) {
    DeferredPath& dp = paths[i];
    dp.visible.assign(dp.rays.size(), 1);
    for (const DeferredPath::ShadowRay& r : dp.rays) {
      // The group of r's key: most packets see a few keys, found by looking back over them.
      int g = static_cast<int>(keys.size()) - 1;
      while (g >= 0 && keys[g] != r.key) --g;
      if (g < 0) {
        g = static_cast<int>(keys.size());
        keys.push_back(r.key);
      }
      groupOf.push_back(g);
    }
    total += dp.rays.size();
  }
  start.assign(keys.size() + 1, 0);
  for (int g : groupOf) ++start[g + 1];
  for (size_t g = 0; g < keys.size(); ++g) start[g + 1] += start[g];
  order.resize(total);
  {
    size_t k = 0;
    for (int i = 0; i < n; ++i)
      for (size_t j = 0; j < paths[i].rays.size(); ++j)
        order[static_cast<size_t>(start[groupOf[k++]]++)] = static_cast<uint32_t>(i) << 28 | static_cast<uint32_t>(j);
  }
  // start[g] is now where group g + 1 begins: walk the groups in key order of first meeting.
  alignas(64) RTCRay16 r;
  alignas(64) int valid[16];
  auto rayOf = [&](uint32_t e) -> const DeferredPath::ShadowRay& { return paths[e >> 28].rays[e & 0xFFFFFFFu]; };
  auto setVisible = [&](uint32_t e, bool v) { paths[e >> 28].visible[e & 0xFFFFFFFu] = v; };
  size_t a = 0;
  for (size_t g = 0; g < keys.size(); ++g) {
    const size_t end = static_cast<size_t>(start[g]);
    while (a < end) {
      const int m = static_cast<int>(std::min<size_t>(16, end - a));
      if (m < kLeastPacket) {
        for (int l = 0; l < m; ++l) {
          const DeferredPath::ShadowRay& sr = rayOf(order[a + l]);
          setVisible(order[a + l], scene_.unoccluded(sr.o, sr.d, sr.reach, sr.time));
        }
      } else {
        // The same float rays as Scene::unoccluded makes. Lanes past the group hold the group's
        // first ray, masked off: Embree's kernels may still read them.
        for (int l = 0; l < 16; ++l) {
          valid[l] = l < m ? -1 : 0;
          const DeferredPath::ShadowRay& sr = rayOf(order[a + (l < m ? l : 0)]);
          r.org_x[l] = static_cast<float>(sr.o.x);
          r.org_y[l] = static_cast<float>(sr.o.y);
          r.org_z[l] = static_cast<float>(sr.o.z);
          r.dir_x[l] = static_cast<float>(sr.d.x);
          r.dir_y[l] = static_cast<float>(sr.d.y);
          r.dir_z[l] = static_cast<float>(sr.d.z);
          r.tnear[l] = 0.0f;
          r.tfar[l] = rayTfar(sr.reach);
          r.mask[l] = 0xFFFFFFFFu;
          r.time[l] = sr.time;
          r.id[l] = static_cast<unsigned>(l);
          r.flags[l] = 0;
        }
        scene_.embree().occluded16(valid, r);
        for (int l = 0; l < m; ++l) setVisible(order[a + l], !(r.tfar[l] < 0.0f));
      }
      a += static_cast<size_t>(m);
    }
  }
  // Each path's terms in its own order: the sum radiance would have made.
  const int nb = scene_.bands();
  for (int i = 0; i < n; ++i) {
    if (paths[i].values.size() != paths[i].terms.size() * static_cast<size_t>(nb))
      throw std::logic_error("PathIntegrator::resolveShadows: a term of another band count");
    BandValues& sum = L[i];
    sum = BandValues(nb);
    const float* c = paths[i].values.data();
    for (int t : paths[i].terms) {
      if (t < 0 || paths[i].visible[static_cast<size_t>(t)])
        for (int b = 0; b < nb; ++b) sum.v[b] += c[b];
      c += nb;
    }
  }
}

}  // namespace camsim
