#include "scene/light.h"

#include <cmath>
#include <glm/geometric.hpp>
#include <glm/mat3x3.hpp>

#include "scene/geometry.h"

namespace camsim {

Affine Affine::from(const TransformDesc& t) {
  const double rx = t.rotate_deg.x * kPi / 180.0, ry = t.rotate_deg.y * kPi / 180.0,
               rz = t.rotate_deg.z * kPi / 180.0;
  // glm matrices are column-major: m[c][r].
  const glm::dmat3 Rx(1, 0, 0, 0, std::cos(rx), std::sin(rx), 0, -std::sin(rx), std::cos(rx));
  const glm::dmat3 Ry(std::cos(ry), 0, -std::sin(ry), 0, 1, 0, std::sin(ry), 0, std::cos(ry));
  const glm::dmat3 Rz(std::cos(rz), std::sin(rz), 0, -std::sin(rz), std::cos(rz), 0, 0, 0, 1);
  const glm::dmat3 S(t.scale.x, 0, 0, 0, t.scale.y, 0, 0, 0, t.scale.z);
  const glm::dmat3 M = Rz * Ry * Rx * S;
  return {M[0], M[1], M[2], t.translate_m};
}

glm::dvec3 Affine::normal(const glm::dvec3& n) const {
  const glm::dmat3 M(col0, col1, col2);
  return glm::normalize(glm::transpose(glm::inverse(M)) * n);
}

double Light::powerScale(double t) const {
  if (!flickers()) return 1.0;
  return std::max(0.0, 1.0 + flickerDepth_ * std::cos(flickerOmega_ * t + flickerPhase_));
}

Light::Light(const LightDesc& desc, const WavelengthGrid& grid) : type_(desc.type) {
  flickerOmega_ = 2.0 * kPi * desc.flickerFrequency_Hz;
  flickerDepth_ = desc.flickerDepth;
  flickerPhase_ = desc.flickerPhase_rad;
  motion_ = desc.motion;
  value_ = desc.spectrum.bandFractions(grid) * static_cast<float>(radiometricStrength(desc));
  switch (type_) {
    case LightDesc::Type::Point:
      centre_ = desc.position_m;
      break;
    case LightDesc::Type::Spot:
      centre_ = desc.position_m;
      direction_ = glm::normalize(desc.direction);
      cosInner_ = std::cos(desc.innerAngle_rad);
      cosOuter_ = std::cos(desc.outerAngle_rad);
      break;
    case LightDesc::Type::Directional:
      direction_ = glm::normalize(desc.direction);
      break;
    case LightDesc::Type::SphereArea:
      centre_ = motion_.empty() ? desc.position_m : glm::dvec3(0.0);  // a moving one: its frame's origin
      radius_ = desc.radius_m;
      break;
    case LightDesc::Type::RectArea: {
      const Affine m = Affine::from(areaLightFrame(desc));
      const glm::dvec3 a = m.point({-0.5 * desc.size_m.x, -0.5 * desc.size_m.y, 0.0});
      e0_ = m.vector({desc.size_m.x, 0.0, 0.0});
      e1_ = m.vector({0.0, desc.size_m.y, 0.0});
      corner_ = a;
      const glm::dvec3 c = glm::cross(e0_, e1_);
      area_m2_ = glm::length(c);
      normal_ = c / area_m2_;
      centre_ = a + 0.5 * (e0_ + e1_);
      break;
    }
    case LightDesc::Type::Environment:
      break;
  }
}

TransformDesc areaLightFrame(const LightDesc& desc) {
  if (desc.motion.empty()) return desc.transform;
  TransformDesc own;
  own.scale = desc.transform.scale;
  return own;
}

namespace {
// An area light's geometry where `placed` puts its frame (as given for a still light).
struct Placed {
  glm::dvec3 centre, corner, e0, e1, normal;
  double errorScale;  // magnitude scale of the placement, for the shadow ray's end
  Placed(const glm::dvec3& c, const glm::dvec3& a, const glm::dvec3& u, const glm::dvec3& v, const glm::dvec3& n,
         const Pose* placed)
      : centre(c), corner(a), e0(u), e1(v), normal(n), errorScale(0.0) {
    if (!placed) return;
    centre = placed->point(c);
    corner = placed->point(a);
    e0 = placed->q.rotate(u);
    e1 = placed->q.rotate(v);
    normal = placed->q.rotate(n);
    // As a moving hit's: the frame's magnitudes through a rotation, plus the translation.
    errorScale = maxAbsComponent(placed->t);
  }
};
}  // namespace

double Light::power_W() const {
  const double total = value_.sum();
  switch (type_) {
    case LightDesc::Type::Point: return 4.0 * kPi * total;
    case LightDesc::Type::Spot: return 2.0 * kPi * (1.0 - 0.5 * (cosInner_ + cosOuter_)) * total;
    case LightDesc::Type::SphereArea: return kPi * 4.0 * kPi * radius_ * radius_ * total;
    case LightDesc::Type::RectArea: return kPi * area_m2_ * total;
    default: return 0.0;  // directional and environment lights have no finite power
  }
}

bool Light::sample(const glm::dvec3& p, glm::dvec2 u, LightSample& out, double t_s, const Pose* placed) const {
  constexpr double kInf = std::numeric_limits<double>::infinity();
  // A moving delta light where it is at t: its position and its direction turned.
  glm::dvec3 centre = centre_, direction = direction_;
  if (!motion_.empty() && isDelta()) {
    const Pose at = motion_.at(t_s);
    centre = at.t;
    direction = at.q.rotate(direction_);
  }
  switch (type_) {
    case LightDesc::Type::Point:
    case LightDesc::Type::Spot: {
      const glm::dvec3 d = centre - p;
      const double r2 = glm::dot(d, d);
      if (!(r2 > 0.0)) return false;
      const double r = std::sqrt(r2);
      out.wi = d / r;
      out.distance = r;
      out.point = centre;
      out.pointErrorScale = maxAbsComponent(centre);
      out.delta = true;
      out.pdf = 1.0;
      double falloff = 1.0;
      if (type_ == LightDesc::Type::Spot) {
        // Intensity falls linearly in cosθ from the inner to the outer cone, so that the flux
        // is exactly 2π·I·(1 − (cosθi + cosθo)/2).
        const double c = glm::dot(-out.wi, direction);
        if (c <= cosOuter_) return false;
        if (c < cosInner_) falloff = (c - cosOuter_) / (cosInner_ - cosOuter_);
      }
      out.Li = value_ * static_cast<float>(falloff / r2);  // inverse-square law: E = I/r²
      return true;
    }
    case LightDesc::Type::Directional:
      out.wi = -direction;
      out.distance = kInf;
      out.delta = true;
      out.pdf = 1.0;
      out.Li = value_;
      return true;
    case LightDesc::Type::Environment:
      out.wi = sampleUniformSphere(u);
      out.distance = kInf;
      out.delta = false;
      out.pdf = 1.0 / (4.0 * kPi);
      out.Li = value_;
      return true;
    case LightDesc::Type::SphereArea: {
      const Placed at(centre_, corner_, e0_, e1_, normal_, placed);
      const glm::dvec3 d = at.centre - p;
      const double dist2 = glm::dot(d, d);
      const double r2 = radius_ * radius_;
      if (dist2 <= r2) return false;  // inside the emitter: reached by BSDF rays only
      const double dist = std::sqrt(dist2);
      // Uniform over the cone the sphere subtends. 1 − cosθmax = sin²θmax/(1 + cosθmax) keeps
      // precision for a far, tiny sphere (a sun disc) where cosθmax rounds to 1.
      const double sin2Max = r2 / dist2;
      const double cosMax = std::sqrt(std::max(0.0, 1.0 - sin2Max));
      const double oneMinusCosMax = sin2Max / (1.0 + cosMax);
      const double oneMinusCos = u.x * oneMinusCosMax;
      const double cosT = 1.0 - oneMinusCos;
      const double sin2T = oneMinusCos * (2.0 - oneMinusCos);
      const double sinT = std::sqrt(std::max(0.0, sin2T));
      const double phi = 2.0 * kPi * u.y;
      const Frame f(d / dist);
      out.wi = glm::normalize(f.toWorld({sinT * std::cos(phi), sinT * std::sin(phi), cosT}));
      // Distance to the near intersection: dist·cosθ − √(r² − dist²·sin²θ).
      const double disc = std::max(0.0, r2 - dist2 * sin2T);
      out.distance = dist * cosT - std::sqrt(disc);
      out.point = p + out.wi * out.distance;
      out.pointErrorScale = placed ? (maxAbsComponent(centre_) + radius_) * std::sqrt(3.0) + at.errorScale
                                   : maxAbsComponent(centre_) + radius_;
      out.pdf = 1.0 / (2.0 * kPi * oneMinusCosMax);
      out.delta = false;
      out.Li = value_;
      return true;
    }
    case LightDesc::Type::RectArea: {
      const Placed at(centre_, corner_, e0_, e1_, normal_, placed);
      const glm::dvec3 q = at.corner + at.e0 * u.x + at.e1 * u.y;
      const glm::dvec3 d = q - p;
      const double dist2 = glm::dot(d, d);
      if (!(dist2 > 0.0)) return false;
      const double dist = std::sqrt(dist2);
      out.wi = d / dist;
      const double cosL = -glm::dot(out.wi, at.normal);
      if (cosL <= 0.0) return false;  // the back of a one-sided emitter
      out.distance = dist;
      out.point = q;
      const double own = maxAbsComponent(placed ? q - placed->t : q) + maxAbsComponent(e0_) + maxAbsComponent(e1_);
      out.pointErrorScale = placed ? own * std::sqrt(3.0) + at.errorScale : own;
      out.pdf = dist2 / (area_m2_ * cosL);  // area density → solid angle
      out.delta = false;
      out.Li = value_;
      return true;
    }
  }
  return false;
}

double Light::pdf(const glm::dvec3& p, const glm::dvec3& wi, const glm::dvec3& q, const Pose* placed) const {
  switch (type_) {
    case LightDesc::Type::Environment:
      return 1.0 / (4.0 * kPi);
    case LightDesc::Type::SphereArea: {
      const glm::dvec3 d = (placed ? placed->point(centre_) : centre_) - p;
      const double dist2 = glm::dot(d, d);
      const double r2 = radius_ * radius_;
      if (dist2 <= r2) return 0.0;
      const double sin2Max = r2 / dist2;
      const double cosMax = std::sqrt(std::max(0.0, 1.0 - sin2Max));
      return 1.0 / (2.0 * kPi * (sin2Max / (1.0 + cosMax)));
    }
    case LightDesc::Type::RectArea: {
      const double cosL = -glm::dot(wi, placed ? placed->q.rotate(normal_) : normal_);
      if (cosL <= 0.0) return 0.0;
      const glm::dvec3 d = q - p;
      return glm::dot(d, d) / (area_m2_ * cosL);
    }
    default:
      return 0.0;
  }
}

BandValues Light::radiance(const glm::dvec3& wi, const Pose* placed) const {
  if (type_ == LightDesc::Type::RectArea && glm::dot(wi, placed ? placed->q.rotate(normal_) : normal_) >= 0.0)
    return BandValues(value_.n);
  return value_;
}

}  // namespace camsim
