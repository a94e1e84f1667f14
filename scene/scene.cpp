#include "scene/scene.h"

#include <algorithm>
#include <atomic>
#include <cmath>
#include <glm/geometric.hpp>
#include <glm/mat3x3.hpp>
#include <glm/matrix.hpp>
#include <limits>
#include <map>
#include <stdexcept>

#include "scene/geometry.h"

namespace camsim {

namespace {

void pushVertex(MeshData& m, const glm::dvec3& p, glm::vec2 uv01, glm::vec2 uvm) {
  m.positions.push_back(static_cast<float>(p.x));
  m.positions.push_back(static_cast<float>(p.y));
  m.positions.push_back(static_cast<float>(p.z));
  m.uv01.push_back(uv01);
  m.uv_m.push_back(uvm);
}

// A w×h rectangle in the local xy plane, normal +z, counter-clockwise seen from +z.
void appendRectangle(MeshData& m, const Affine& xf, const glm::dvec3& centre, const glm::dvec3& ex,
                     const glm::dvec3& ey) {
  const unsigned base = static_cast<unsigned>(m.uv01.size());
  const double lu = glm::length(xf.vector(ex)) * 2.0, lv = glm::length(xf.vector(ey)) * 2.0;
  const glm::dvec3 c[4] = {centre - ex - ey, centre + ex - ey, centre + ex + ey, centre - ex + ey};
  const glm::vec2 uv[4] = {{0, 0}, {1, 0}, {1, 1}, {0, 1}};
  for (int i = 0; i < 4; ++i)
    pushVertex(m, xf.point(c[i]), uv[i],
               {static_cast<float>(uv[i].x * lu), static_cast<float>(uv[i].y * lv)});
  const unsigned idx[6] = {0, 1, 2, 0, 2, 3};
  for (unsigned i : idx) m.indices.push_back(base + i);
}

// A mesh given in its own frame, placed in the world by a (normals by its inverse transpose).
MeshData placedMesh(const MeshData& local, const Affine& a) {
  MeshData m = local;
  for (size_t v = 0; v + 2 < m.positions.size(); v += 3) {
    const glm::dvec3 w = a.point({m.positions[v], m.positions[v + 1], m.positions[v + 2]});
    m.positions[v] = static_cast<float>(w.x);
    m.positions[v + 1] = static_cast<float>(w.y);
    m.positions[v + 2] = static_cast<float>(w.z);
  }
  for (glm::vec3& n : m.normals) n = glm::vec3(a.normal(glm::dvec3(n)));
  return m;
}

Affine inverseOf(const Affine& a) {
  const glm::dmat3 inv = glm::inverse(glm::dmat3(a.col0, a.col1, a.col2));
  return {inv[0], inv[1], inv[2], -(inv * a.offset)};
}

struct FlatCheck {
  double a, b;
  bool operator()(const Spectrum& s) const { return s.isFlatOver(a, b); }
};

bool textureIsFlat(const TextureDesc& t, const FlatCheck& spectrumIsFlat) {
  switch (t.kind) {
    case TextureDesc::Kind::Uniform: return spectrumIsFlat(t.value);
    case TextureDesc::Kind::Checker: return spectrumIsFlat(t.a) && spectrumIsFlat(t.b);
    case TextureDesc::Kind::Image: return false;
    case TextureDesc::Kind::SlantedEdge:
    case TextureDesc::Kind::SiemensStar: return spectrumIsFlat(t.a) && spectrumIsFlat(t.b);
    case TextureDesc::Kind::ColourChart: return false;
  }
  return false;
}

}  // namespace

bool sceneIsGrey(const SceneDesc& desc, double min_nm, double max_nm) {
  const FlatCheck spectrumIsFlat{min_nm, max_nm};
  for (const auto& m : desc.materials) {
    if (!textureIsFlat(m.albedo, spectrumIsFlat) || !spectrumIsFlat(m.specular)) return false;
    if (m.type == MaterialDesc::Type::Emissive && !spectrumIsFlat(m.emission)) return false;
    if (m.type == MaterialDesc::Type::Conductor && !(spectrumIsFlat(m.n) && spectrumIsFlat(m.k))) return false;
    if ((m.type == MaterialDesc::Type::Dielectric || m.type == MaterialDesc::Type::Plastic) && m.ior.sellmeier) return false;
  }
  for (const auto& m : desc.media)
    if (!spectrumIsFlat(m.sigmaA_per_m) || !spectrumIsFlat(m.sigmaS_per_m)) return false;
  for (const auto& l : desc.lights)
    if (!spectrumIsFlat(l.spectrum) || l.map) return false;
  return true;
}

namespace {
std::atomic<uint64_t> nextGeneration{1};
}

Scene::Scene(const SceneDesc& desc, const WavelengthGrid& grid)
    : grid_(grid), embree_(std::make_unique<EmbreeScene>()), generation_(nextGeneration++) {
  materials_.reserve(desc.materials.size());
  for (const auto& m : desc.materials) {
    try {
      materials_.emplace_back(m, grid_);
    } catch (const std::runtime_error& e) {
      // Only an image (a texture or a map) can fail here; the message starts with its key.
      throw std::runtime_error("materials." + m.name + "." + e.what());
    }
    if (m.type == MaterialDesc::Type::Emissive) hasEmissiveSurfaces_ = true;
    needsFootprints_ = needsFootprints_ || materials_.back().usesFootprint();
  }

  media_.reserve(desc.media.size());
  for (const auto& m : desc.media) media_.emplace_back(m, grid_);
  sceneMedium_ = desc.sceneMedium;

  std::vector<Object> objects;
  std::vector<Moving> moving;
  // A mesh that several shapes share (an asset's repeated mesh) is kept once and instanced.
  std::map<const MeshData*, int> uses;
  std::map<const MeshData*, size_t> sharedIndex;
  for (const auto& s : desc.shapes)
    if (s.meshData) ++uses[s.meshData.get()];
  for (const auto& s : desc.shapes) {
    Object o;
    o.name = s.name;
    o.type = s.type;
    o.material = s.material;
    o.interior = s.interior;
    if (s.interior >= 0) hasBoundedMedia_ = true;
    // A moving object is built in its own frame (scaled only); its instance places it.
    TransformDesc placed = s.transform;
    if (!s.motion.empty()) {
      placed = TransformDesc{};
      placed.scale = s.transform.scale;
      o.moving = static_cast<int>(moving.size());
      Moving m;
      m.object = static_cast<int>(objects.size());
      m.motion = s.motion;
      moving.push_back(std::move(m));
    }
    const Affine xf = Affine::from(placed);
    switch (s.type) {
      case ShapeDesc::Type::Sphere: {
        // The config guarantees a uniform scale for spheres.
        o.centre = xf.point({0, 0, 0});
        o.radius = s.radius_m * std::abs(s.transform.scale.x);
        o.sphere[0] = static_cast<float>(o.centre.x);
        o.sphere[1] = static_cast<float>(o.centre.y);
        o.sphere[2] = static_cast<float>(o.centre.z);
        o.sphere[3] = static_cast<float>(o.radius);
        TransformDesc rot;
        rot.rotate_deg = placed.rotate_deg;
        const Affine r = Affine::from(rot);
        // Rotations are orthonormal: the inverse is the transpose.
        o.objectFromWorldRotation = {{r.col0.x, r.col1.x, r.col2.x},
                                     {r.col0.y, r.col1.y, r.col2.y},
                                     {r.col0.z, r.col1.z, r.col2.z},
                                     {0, 0, 0}};
        break;
      }
      case ShapeDesc::Type::Rectangle:
        appendRectangle(o.mesh, xf, {0, 0, 0}, {0.5 * s.size_m.x, 0, 0}, {0, 0.5 * s.size_m.y, 0});
        break;
      case ShapeDesc::Type::Box: {
        const glm::dvec3 h = 0.5 * s.boxSize_m;
        // Six outward faces; each (centre, half-edge u, half-edge v) with u × v outward.
        appendRectangle(o.mesh, xf, {0, 0, h.z}, {h.x, 0, 0}, {0, h.y, 0});
        appendRectangle(o.mesh, xf, {0, 0, -h.z}, {-h.x, 0, 0}, {0, h.y, 0});
        appendRectangle(o.mesh, xf, {h.x, 0, 0}, {0, h.y, 0}, {0, 0, h.z});
        appendRectangle(o.mesh, xf, {-h.x, 0, 0}, {0, -h.y, 0}, {0, 0, h.z});
        appendRectangle(o.mesh, xf, {0, h.y, 0}, {0, 0, h.z}, {h.x, 0, 0});
        appendRectangle(o.mesh, xf, {0, -h.y, 0}, {0, 0, -h.z}, {h.x, 0, 0});
        break;
      }
      case ShapeDesc::Type::Mesh:
        if (s.meshData) {
          const double* q = s.placement;
          const Affine a{{q[0], q[1], q[2]}, {q[3], q[4], q[5]}, {q[6], q[7], q[8]}, {q[9], q[10], q[11]}};
          if (uses[s.meshData.get()] > 1) {
            auto [it, fresh] = sharedIndex.try_emplace(s.meshData.get(), sharedMeshes_.size());
            if (fresh) {
              sharedMeshes_.push_back(std::make_unique<MeshData>(*s.meshData));
              sharedMeshes_.back()->positions.push_back(0.0f);  // Embree reads vertices as 16 bytes
            }
            o.shared = sharedMeshes_[it->second].get();
            o.sharedIndex = it->second;
            o.toWorld = a;
            o.fromWorld = inverseOf(a);
            ++instanced_;
          } else {
            o.mesh = placedMesh(*s.meshData, a);
          }
          break;
        }
        try {
          o.mesh = loadObjMesh(s.meshPath, placed);
        } catch (const std::runtime_error& e) {
          // Name the config key, as every other config error does.
          throw std::runtime_error("objects." + std::to_string(objects.size()) + ".file: " + e.what());
        }
        break;
    }
    objects.push_back(std::move(o));
  }

  lights_.reserve(desc.lights.size());
  for (const auto& ld : desc.lights) {
    const int li = static_cast<int>(lights_.size());
    lights_.emplace_back(ld, grid_);
    const Light& l = lights_.back();
    if (ld.type == LightDesc::Type::Environment) environment_ = li;
    if (l.flickers()) hasFlicker_ = true;
    if (l.moves()) hasMovingLights_ = true;
    if (l.isArea() || ld.type == LightDesc::Type::Environment || l.isDisc()) hasSampledEmitters_ = true;
    if (l.isDisc()) discs_.push_back(li);
    lightObject_.push_back(l.isArea() ? static_cast<int>(objects.size()) : -1);
    if (l.isArea() && l.moves()) {
      // A moving area light: its geometry in its own frame, instanced with motion as an object's.
      Moving m;
      m.object = static_cast<int>(objects.size());
      m.motion = ld.motion;
      moving.push_back(std::move(m));
    }
    const int movingIndex = l.isArea() && l.moves() ? static_cast<int>(moving.size()) - 1 : -1;
    if (ld.type == LightDesc::Type::SphereArea) {
      Object o;
      o.moving = movingIndex;
      o.name = ld.name;
      o.type = ShapeDesc::Type::Sphere;
      o.light = li;
      o.centre = l.centre();
      o.radius = l.radius();
      o.sphere[0] = static_cast<float>(o.centre.x);
      o.sphere[1] = static_cast<float>(o.centre.y);
      o.sphere[2] = static_cast<float>(o.centre.z);
      o.sphere[3] = static_cast<float>(o.radius);
      o.objectFromWorldRotation = {{1, 0, 0}, {0, 1, 0}, {0, 0, 1}, {0, 0, 0}};
      objects.push_back(std::move(o));
    } else if (ld.type == LightDesc::Type::RectArea) {
      Object o;
      o.name = ld.name;
      o.type = ShapeDesc::Type::Rectangle;
      o.light = li;
      o.moving = movingIndex;
      const Affine xf = Affine::from(areaLightFrame(ld));
      appendRectangle(o.mesh, xf, {0, 0, 0}, {0.5 * ld.size_m.x, 0, 0}, {0, 0.5 * ld.size_m.y, 0});
      objects.push_back(std::move(o));
    }
  }

  // Attach in order, after the vectors stop moving: Embree shares these buffers.
  objects_ = std::move(objects);
  moving_ = std::move(moving);
  auto attach = [&](Object& o, EmbreeScene& to) {
    double reach = 0.0;
    unsigned id;
    if (o.shared) {
      // One child scene per shared mesh; each object that uses it is an instance of it.
      const size_t k = o.sharedIndex;
      if (sharedChildren_.size() < sharedMeshes_.size()) sharedChildren_.resize(sharedMeshes_.size());
      if (!sharedChildren_[k]) {
        sharedChildren_[k] = embree_->makeChild();
        sharedChildren_[k]->addTriangles(o.shared->positions.data(), o.shared->uv01.size(), o.shared->indices.data(),
                                         o.shared->indices.size() / 3);
        sharedChildren_[k]->commit();
      }
      const float xfm[12] = {float(o.toWorld.col0.x), float(o.toWorld.col0.y), float(o.toWorld.col0.z),
                             float(o.toWorld.col1.x), float(o.toWorld.col1.y), float(o.toWorld.col1.z),
                             float(o.toWorld.col2.x), float(o.toWorld.col2.y), float(o.toWorld.col2.z),
                             float(o.toWorld.offset.x), float(o.toWorld.offset.y), float(o.toWorld.offset.z)};
      id = to.addInstance(*sharedChildren_[k], xfm);
      const std::vector<float>& P = o.shared->positions;
      for (size_t v = 0; v + 2 < P.size(); v += 3)
        reach = std::max(reach, maxAbsComponent(o.toWorld.point({P[v], P[v + 1], P[v + 2]})));
      extent_ = std::max(extent_, reach);
      return id;
    }
    if (o.type == ShapeDesc::Type::Sphere) {
      id = to.addSphere(o.sphere);
      reach = maxAbsComponent(o.centre) + o.radius;
    } else {
      if (o.mesh.indices.empty()) throw std::runtime_error("object '" + o.name + "' has no triangles");
      o.mesh.positions.push_back(0.0f);  // Embree reads vertices as 16 bytes: pad the last
      id = to.addTriangles(o.mesh.positions.data(), o.mesh.uv01.size(), o.mesh.indices.data(), o.mesh.indices.size() / 3);
      for (float x : o.mesh.positions) reach = std::max(reach, static_cast<double>(std::abs(x)));
    }
    if (o.moving >= 0) {
      // Its reach from the origin along the whole trajectory.
      double farthest = 0.0;
      for (const Keyframe& k : moving_[o.moving].motion.keys()) farthest = std::max(farthest, maxAbsComponent(k.pose.t));
      reach = reach * std::sqrt(3.0) + farthest;
    }
    extent_ = std::max(extent_, reach);
    return id;
  };
  if (moving_.empty() && instanced_ == 0) {
    for (auto& o : objects_) {
      const unsigned id = attach(o, *embree_);
      if (id != static_cast<unsigned>(&o - objects_.data())) throw std::logic_error("embree geometry ids out of order");
    }
  } else {
    // Two levels: the still geometry in one child scene (built once, instanced as it is), each
    // moving object in its own, instanced with motion (a frame rebuilds only the top level), and
    // each shared mesh in its own, instanced once per object that uses it.
    staticChild_ = embree_->makeChild();
    for (auto& o : objects_) {
      if (o.moving >= 0 || o.shared) continue;
      if (attach(o, *staticChild_) != staticObject_.size()) throw std::logic_error("embree geometry ids out of order");
      staticObject_.push_back(static_cast<int>(&o - objects_.data()));
    }
    staticChild_->commit();
    instanceObject_.assign(1, -1);
    if (embree_->addInstance(*staticChild_) != 0) throw std::logic_error("embree instance ids out of order");
    for (auto& o : objects_) {
      if (!o.shared) continue;
      if (attach(o, *embree_) != instanceObject_.size()) throw std::logic_error("embree instance ids out of order");
      instanceObject_.push_back(static_cast<int>(&o - objects_.data()));
    }
    if (moving_.empty()) {
      embree_->commit();
      return;
    }
    for (auto& m : moving_) {
      m.child = embree_->makeChild();
      attach(objects_[m.object], *m.child);
      m.child->commit();
      m.instance = embree_->addInstance(*m.child);
      if (m.instance != instanceObject_.size()) throw std::logic_error("embree instance ids out of order");
      instanceObject_.push_back(m.object);
    }
    const double t0 = moving_.front().motion.keys().front().t_s;
    setShutter(t0, t0);
    return;
  }
  embree_->commit();
}

void Scene::setShutter(double t0, double t1) {
  generation_ = nextGeneration++;
  shutterStart_s_ = t0;
  shutterSpan_s_ = t1 - t0;
  if (moving_.empty()) return;
  for (auto& m : moving_) {
    // Two steps are exact for one linear (slerp) segment; a keyframe inside the span bends the
    // path, and 33 steps follow it (Embree needs evenly spaced steps).
    const int n = t1 > t0 ? (m.motion.bendsWithin(t0, t1) ? 33 : 2) : 1;
    m.steps.resize(n);
    std::vector<double> tq(7 * static_cast<size_t>(n));
    for (int i = 0; i < n; ++i) {
      Pose p = m.motion.at(n == 1 ? t0 : t0 + (t1 - t0) * i / (n - 1));
      // Consecutive steps on the same hemisphere, so that Embree's slerp and ours agree.
      if (i > 0 && p.q.dot(m.steps[i - 1].q) < 0.0) p.q = {-p.q.w, -p.q.x, -p.q.y, -p.q.z};
      m.steps[i] = p;
      const double v[7] = {p.t.x, p.t.y, p.t.z, p.q.w, p.q.x, p.q.y, p.q.z};
      std::copy(v, v + 7, tq.begin() + 7 * i);
    }
    embree_->setInstanceMotion(m.instance, tq.data(), n);
  }
  embree_->commit();
}

Pose Scene::objectPose(int object, float time) const {
  const int mi = objects_[object].moving;
  if (mi < 0) return {};
  const std::vector<Pose>& st = moving_[mi].steps;
  if (st.size() == 1) return st[0];
  const double f = std::clamp(static_cast<double>(time), 0.0, 1.0) * static_cast<double>(st.size() - 1);
  const size_t k = std::min(static_cast<size_t>(f), st.size() - 2);
  return interpolate(st[k], st[k + 1], f - static_cast<double>(k));
}

Pose Scene::lightPose(int light, float time) const {
  const int o = lightObject_[light];
  return o >= 0 ? objectPose(o, time) : Pose{};
}

void Scene::resolveHit(const glm::dvec3& o, const glm::dvec3& d, unsigned instId, unsigned geomId, unsigned primId,
                       float u, float v, float tfar, float time, SurfaceHit& hit) const {
  int index = static_cast<int>(geomId);
  if (instId != RTC_INVALID_GEOMETRY_ID) {
    const int m = instanceObject_[instId];
    index = m >= 0 ? m : staticObject_[geomId];
  }
  const Object& obj = objects_[index];
  hit.object = index;
  hit.material = obj.material;
  hit.light = obj.light;
  hit.t = tfar;
  if (obj.shared) {
    // An instance: the hit in the shared mesh's frame, then placed (normals by the inverse
    // transpose, ∂p/∂u and ∂p/∂v as vectors).
    resolveLocal(obj, obj.fromWorld.point(o), obj.fromWorld.vector(d), primId, u, v, tfar, hit);
    const Affine& w = obj.toWorld;
    const Affine& f = obj.fromWorld;
    auto normal = [&](const glm::dvec3& n) {
      return glm::normalize(glm::dvec3(glm::dot(f.col0, n), glm::dot(f.col1, n), glm::dot(f.col2, n)));
    };
    hit.p = w.point(hit.p);
    hit.ng = normal(hit.ng);
    hit.ns = normal(hit.ns);
    hit.dpdu = w.vector(hit.dpdu);
    hit.dpdv = w.vector(hit.dpdv);
    const double gain = std::max({maxAbsComponent(w.col0), maxAbsComponent(w.col1), maxAbsComponent(w.col2)});
    hit.errorScale = hit.errorScale * 3.0 * gain + maxAbsComponent(w.offset);
    return;
  }
  if (obj.moving < 0) {
    resolveLocal(obj, o, d, primId, u, v, tfar, hit);
    return;
  }
  // A moving object: the hit in its own frame at the ray's time, then placed in the world.
  const Pose pose = objectPose(index, time);
  resolveLocal(obj, pose.inversePoint(o), pose.q.unrotate(d), primId, u, v, tfar, hit);
  hit.p = pose.point(hit.p);
  hit.ng = pose.q.rotate(hit.ng);
  hit.ns = pose.q.rotate(hit.ns);
  hit.dpdu = pose.q.rotate(hit.dpdu);
  hit.dpdv = pose.q.rotate(hit.dpdv);
  hit.errorScale = hit.errorScale * std::sqrt(3.0) + maxAbsComponent(pose.t);
}

void Scene::resolveLocal(const Object& obj, const glm::dvec3& o, const glm::dvec3& d, unsigned primId, float u, float v,
                         float tfar, SurfaceHit& hit) const {
  if (obj.type == ShapeDesc::Type::Sphere) {
    // Re-project the hit onto the sphere in double: the error is then relative to |c| + r only.
    const glm::dvec3 p = o + d * static_cast<double>(tfar);
    const glm::dvec3 n = glm::normalize(p - obj.centre);
    hit.p = obj.centre + n * obj.radius;
    hit.ng = hit.ns = n;
    hit.errorScale = std::max(maxAbsComponent(hit.p), maxAbsComponent(obj.centre) + obj.radius);
    const glm::dvec3 l = obj.objectFromWorldRotation.vector(n);
    // u runs with φ about the sphere's local z: (−y, x, 0) locally, back to the world by the
    // transpose of the (orthonormal) rotation.
    const Affine& r = obj.objectFromWorldRotation;
    const glm::dvec3 tl(-l.y, l.x, 0.0);
    auto toWorld = [&](const glm::dvec3& v) {
      return glm::dvec3(r.col0.x * v.x + r.col0.y * v.y + r.col0.z * v.z, r.col1.x * v.x + r.col1.y * v.y + r.col1.z * v.z,
                        r.col2.x * v.x + r.col2.y * v.y + r.col2.z * v.z);
    };
    const double phi = std::atan2(l.y, l.x) + (l.y < 0 ? 2.0 * kPi : 0.0);
    const double theta = std::acos(std::clamp(l.z, -1.0, 1.0));
    // uv01 = (φ/2π, θ/π): ∂p/∂u = 2πr·∂l/∂φ, ∂p/∂v = πr·∂l/∂θ, ∂l/∂θ = (cosθ cosφ, cosθ sinφ, −sinθ).
    const double sinT = std::sqrt(l.x * l.x + l.y * l.y);
    const glm::dvec3 dTheta = sinT > 0.0 ? glm::dvec3(l.z * l.x / sinT, l.z * l.y / sinT, -sinT) : glm::dvec3(0.0);
    hit.dpdu = toWorld(tl) * (2.0 * kPi * obj.radius);
    hit.dpdv = toWorld(dTheta) * (kPi * obj.radius);
    hit.duvmDu = {2.0 * kPi * obj.radius, 0.0};
    hit.duvmDv = {0.0, kPi * obj.radius};
    hit.tc.uv01 = {phi / (2.0 * kPi), theta / kPi};
    hit.tc.uv_m = {phi * obj.radius, theta * obj.radius};
    return;
  }
  const MeshData& m = obj.shared ? *obj.shared : obj.mesh;
  const unsigned i0 = m.indices[3 * primId], i1 = m.indices[3 * primId + 1],
                 i2 = m.indices[3 * primId + 2];
  auto pos = [&](unsigned i) {
    return glm::dvec3(m.positions[3 * i], m.positions[3 * i + 1], m.positions[3 * i + 2]);
  };
  const glm::dvec3 p0 = pos(i0), p1 = pos(i1), p2 = pos(i2);
  const double b1 = u, b2 = v, b0 = 1.0 - b1 - b2;
  const glm::dvec3 cr = glm::cross(p1 - p0, p2 - p0);
  const double crLen = glm::length(cr);
  // A sliver whose area rounds to zero has no normal of its own: face the ray.
  hit.ng = crLen > 0.0 ? cr / crLen : -d;
  // The hit point along the ray in double, projected onto the triangle's plane: exact to the
  // ray's own precision, where Embree's float barycentrics would blur it by ε·|vertices|.
  const glm::dvec3 pr = o + d * static_cast<double>(tfar);
  hit.p = pr - hit.ng * glm::dot(pr - p0, hit.ng);
  if (!m.normals.empty()) {
    const glm::dvec3 ns = glm::dvec3(m.normals[i0]) * b0 + glm::dvec3(m.normals[i1]) * b1 +
                          glm::dvec3(m.normals[i2]) * b2;
    const double len = glm::length(ns);
    hit.ns = len > 0.0 ? ns / len : hit.ng;
    if (glm::dot(hit.ns, hit.ng) < 0.0) hit.ns = -hit.ns;
  } else {
    hit.ns = hit.ng;
  }
  hit.errorScale = std::max({maxAbsComponent(p0), maxAbsComponent(p1), maxAbsComponent(p2)});
  // ∂p/∂u from the triangle's texture coordinates (zero when they are degenerate).
  const glm::dvec2 d1 = glm::dvec2(m.uv01[i1]) - glm::dvec2(m.uv01[i0]), d2 = glm::dvec2(m.uv01[i2]) - glm::dvec2(m.uv01[i0]);
  const double det = d1.x * d2.y - d1.y * d2.x;
  if (std::abs(det) > 1e-12) {
    hit.dpdu = ((p1 - p0) * d2.y - (p2 - p0) * d1.y) / det;
    hit.dpdv = ((p2 - p0) * d1.x - (p1 - p0) * d2.x) / det;
    const glm::dvec2 e1 = glm::dvec2(m.uv_m[i1]) - glm::dvec2(m.uv_m[i0]), e2 = glm::dvec2(m.uv_m[i2]) - glm::dvec2(m.uv_m[i0]);
    hit.duvmDu = (e1 * d2.y - e2 * d1.y) / det;
    hit.duvmDv = (e2 * d1.x - e1 * d2.x) / det;
  } else {
    hit.dpdu = hit.dpdv = glm::dvec3(0.0);
    hit.duvmDu = hit.duvmDv = glm::dvec2(0.0);
  }
  hit.tc.uv01 = glm::dvec2(m.uv01[i0]) * b0 + glm::dvec2(m.uv01[i1]) * b1 + glm::dvec2(m.uv01[i2]) * b2;
  hit.tc.uv_m = glm::dvec2(m.uv_m[i0]) * b0 + glm::dvec2(m.uv_m[i1]) * b1 + glm::dvec2(m.uv_m[i2]) * b2;
}

namespace {
void setRay(RTCRay& r, const glm::dvec3& o, const glm::dvec3& d, double tMax, float time) {
  r.org_x = static_cast<float>(o.x);
  r.org_y = static_cast<float>(o.y);
  r.org_z = static_cast<float>(o.z);
  r.dir_x = static_cast<float>(d.x);
  r.dir_y = static_cast<float>(d.y);
  r.dir_z = static_cast<float>(d.z);
  r.tnear = 0.0f;
  r.tfar = rayTfar(tMax);
  r.mask = 0xFFFFFFFFu;
  r.time = time;
  r.id = 0;
  r.flags = 0;
}
}  // namespace

bool Scene::intersect(const glm::dvec3& o, const glm::dvec3& d, double tMax, SurfaceHit& hit, float time) const {
  RTCRayHit rh;
  setRay(rh.ray, o, d, tMax, time);
  rh.hit.geomID = RTC_INVALID_GEOMETRY_ID;
  rh.hit.instID[0] = RTC_INVALID_GEOMETRY_ID;
  embree_->intersect1(rh);
  if (rh.hit.geomID == RTC_INVALID_GEOMETRY_ID) return false;
  resolveHit(o, d, rh.hit.instID[0], rh.hit.geomID, rh.hit.primID, rh.hit.u, rh.hit.v, rh.ray.tfar, time, hit);
  return true;
}

int Scene::selectableLights() const {
  int n = 0;
  for (const Light& l : lights_) n += l.selectable();
  return n;
}

int Scene::mediumBeyond(int object, const glm::dvec3& ng, const glm::dvec3& d) const {
  const int inside = objects_[object].interior;
  if (inside < 0) return sceneMedium_;
  return glm::dot(ng, d) < 0.0 ? inside : sceneMedium_;
}

TexCoord withFootprint(const SurfaceHit& hit, const glm::dvec3& d, double width) {
  TexCoord tc = hit.tc;
  tc.fp01 = tc.fpM = Footprint{};
  if (!(width > 0.0)) return tc;
  const glm::dvec3& n = hit.ng;
  const double cosT = std::abs(glm::dot(d, n));
  // Across the plane of incidence the cone's width; along it, stretched by 1/cosθ (at grazing
  // incidence capped at 10⁴: the coarsest mip level or the board's mean long before).
  glm::dvec3 along = d - n * glm::dot(d, n);
  const double len = glm::length(along);
  if (len > 1e-12) along /= len;
  else along = Frame(n).s;
  const glm::dvec3 across = glm::cross(n, along);
  const glm::dvec3 a = along * (width / std::max(cosT, 1e-4)), b = across * width;
  // Least squares over the tangent plane: J = [∂p/∂u ∂p/∂v], Δuv = (JᵀJ)⁻¹Jᵀ·Δp.
  const double uu = glm::dot(hit.dpdu, hit.dpdu), uv = glm::dot(hit.dpdu, hit.dpdv), vv = glm::dot(hit.dpdv, hit.dpdv);
  const double det = uu * vv - uv * uv;
  if (!(det > 1e-18 * uu * vv) || !(uu > 0.0) || !(vv > 0.0)) return tc;
  auto toUv = [&](const glm::dvec3& dp) {
    const double ru = glm::dot(hit.dpdu, dp), rv = glm::dot(hit.dpdv, dp);
    return glm::dvec2(vv * ru - uv * rv, uu * rv - uv * ru) / det;
  };
  tc.fp01 = {toUv(a), toUv(b)};
  auto toM = [&](glm::dvec2 q) { return hit.duvmDu * q.x + hit.duvmDv * q.y; };
  tc.fpM = {toM(tc.fp01.a), toM(tc.fp01.b)};
  return tc;
}

glm::dvec3 pastSurface(const SurfaceHit& hit, const glm::dvec3& d) {
  const double off = rayOffset(hit.errorScale);
  return hit.p + hit.ng * (glm::dot(hit.ng, d) > 0.0 ? off : -off);
}

bool Scene::firstSolid(const glm::dvec3& d, float time, SurfaceHit& hit) const {
  for (int i = 0; i < 256; ++i) {
    if (hit.material < 0 || !materials_[hit.material].isInterface()) return true;
    const glm::dvec3 o = pastSurface(hit, d);
    const double before = hit.t;
    if (!intersect(o, d, std::numeric_limits<double>::infinity(), hit, time)) return false;
    hit.t += before;  // the distance from the first origin
  }
  return false;
}

int Scene::mediumAt(const glm::dvec3& p, float time) const {
  if (!hasBoundedMedia_) return sceneMedium_;
  // Along one fixed direction (not along an axis, so that it misses the edges of boxes and
  // rectangles placed on the axes), the first medium boundary met from its inside holds p.
  const glm::dvec3 d = glm::normalize(glm::dvec3(0.3141592, 0.2718281, 0.9113));
  glm::dvec3 o = p;
  SurfaceHit h;
  for (int i = 0; i < 256; ++i) {
    if (!intersect(o, d, std::numeric_limits<double>::infinity(), h, time)) return sceneMedium_;
    if (h.object >= 0 && objects_[h.object].interior >= 0)
      return glm::dot(h.ng, d) > 0.0 ? objects_[h.object].interior : sceneMedium_;
    o = pastSurface(h, d);
  }
  return sceneMedium_;
}

bool Scene::unoccluded(const glm::dvec3& o, const glm::dvec3& d, double tMax, float time) const {
  if (!(tMax > 0.0)) return true;
  RTCRay r;
  setRay(r, o, d, tMax, time);
  return !embree_->occluded1(r);
}

}  // namespace camsim
