// Light sources: point, spot, directional, spherical and rectangular area lights, and a uniform
// environment. Each knows how to be sampled from a surface point and its solid-angle density.
#pragma once

#include <glm/vec3.hpp>
#include <limits>
#include <memory>

#include "scene/scene_desc.h"
#include "core/spectrum.h"

namespace camsim {

/// \brief The surface receiving a light sample: its shading normal, on the side the path came
/// from, and whether light from behind it counts too (a transmitting material).
struct Receiver {
  glm::dvec3 n;
  bool twoSided = false;
};

/// \brief Incident light from one light sample at a receiving point.
struct LightSample {
  glm::dvec3 wi{0.0};          ///< unit direction toward the light
  double distance = 0.0;       ///< to the sampled point; +inf for directional and environment
  glm::dvec3 point{0.0};       ///< sampled point on the light (finite distance only)
  double pointErrorScale = 0;  ///< magnitude scale at that point, for the shadow-ray end
  /// A sphere's outward normal at the sampled point (zero for the other lights): its shadow ray
  /// ends off the surface along it, since one that ends short along itself can graze the sphere
  /// before the point when the point lies near the silhouette.
  glm::dvec3 normal{0.0};
  BandValues Li;               ///< radiance (area, env) or irradiance-at-normal (delta lights)
  double pdf = 1.0;            ///< solid-angle density; 1 for delta lights
  bool delta = false;
};

class Light {
 public:
  /// `bands` spreads the light's total over the wavelength grid.
  Light(const LightDesc& desc, const WavelengthGrid& grid);

  LightDesc::Type type() const { return type_; }
  bool isDelta() const {
    return type_ == LightDesc::Type::Point || type_ == LightDesc::Type::Spot ||
           (type_ == LightDesc::Type::Directional && !isDisc());
  }
  /// A directional light with an angular size (a sun disc): sampled over its cone, and found by
  /// rays that escape toward it.
  bool isDisc() const { return type_ == LightDesc::Type::Directional && cosDisc_ < 1.0; }
  /// A disc's radiance along an escaping ray `toward` at time t_s (0 outside the disc).
  BandValues discRadiance(const glm::dvec3& toward, double t_s) const;
  /// The density sample() draws `toward` with, for a disc at time t_s.
  double discPdf(const glm::dvec3& toward, double t_s) const;
  bool isArea() const {
    return type_ == LightDesc::Type::SphereArea || type_ == LightDesc::Type::RectArea;
  }
  /// Samples incident light at p; false when this light cannot reach p. A moving delta light is
  /// where its motion puts it at time t_s; a moving area light where `placed` puts its frame
  /// (Scene::lightPose, which follows the Embree instance the rays see).
  /// `receiver`: the surface at p, for a uniform environment's cosine-weighted samples (null: a
  /// point in a medium, sampled over the sphere).
  bool sample(const glm::dvec3& p, glm::dvec2 u, LightSample& out, double t_s = 0.0, const Pose* placed = nullptr,
              const Receiver* receiver = nullptr) const;
  /// The way a directional light travels at time t_s (turned by its motion).
  glm::dvec3 directionAt(double t_s) const { return motion_.empty() ? direction_ : motion_.at(t_s).q.rotate(direction_); }
  /// True when the light moves (a light with a motion).
  bool moves() const { return !motion_.empty(); }
  /// The light's motion: a delta light's position and turn of its direction, an area light's
  /// frame (its geometry is then given in that frame).
  const Trajectory& motion() const { return motion_; }
  /// Solid-angle density that sample() gives direction wi from p, reaching the light at q
  /// (area lights, placed as in sample(); q unused for the environment).
  double pdf(const glm::dvec3& p, const glm::dvec3& wi, const glm::dvec3& q, const Pose* placed = nullptr,
             const Receiver* receiver = nullptr) const;
  /// Radiance leaving an area light at q along -wi (0 from a rectangle's back), placed as in sample().
  BandValues radiance(const glm::dvec3& wi, const Pose* placed = nullptr) const;
  /// The environment's radiance arriving from direction `toward` (a ray escaping along it).
  BandValues environmentRadiance(const glm::dvec3& toward) const;
  /// True for an environment with a map or an analytic sky (importance sampled by its radiance).
  bool hasMap() const { return env_ != nullptr; }
  /// True for an analytic sky.
  bool isSky() const { return sky_ != nullptr; }
  /// Band radiance of an area light or environment, intensity of a point or spot light,
  /// irradiance of a directional light.
  const BandValues& bandValue() const { return value_; }

  // Geometry, for building the Embree scene of area lights: in the world, or in the light's own
  // frame when it moves (areaLightFrame).
  const glm::dvec3& centre() const { return centre_; }
  double radius() const { return radius_; }
  const glm::dvec3& corner() const { return corner_; }
  const glm::dvec3& edge0() const { return e0_; }
  const glm::dvec3& edge1() const { return e1_; }
  const glm::dvec3& normal() const { return normal_; }
  /// Radiant flux over the grid's range in W: for metadata and checks.
  double power_W() const;
  /// True for the lights a path may pick one of by its contribution (render.light_selection):
  /// still point, spot, spherical and rectangular lights. The rest are sampled at every vertex.
  bool selectable() const {
    return !moves() && (type_ == LightDesc::Type::Point || type_ == LightDesc::Type::Spot || isArea());
  }
  /// A selectable light's weight for a receiver at p (`receiver` null: a point in a medium) at
  /// time t_s: its greatest intensity toward p (summed over the bands, times its flicker) over the
  /// squared distance to its bounding sphere's centre (at least the sphere's radius), times the
  /// greatest cosine at the receiver, and at a rectangle's face, over the cone the sphere fills.
  /// 0 only where the light cannot reach p: behind a rectangle, outside a spot's cone, wholly
  /// below an opaque receiver's horizon.
  double selectionWeight(const glm::dvec3& p, const Receiver* receiver, double t_s) const;
  /// True when the light's power varies in time (LightDesc's flicker).
  bool flickers() const { return flickerOmega_ > 0.0 && flickerDepth_ > 0.0; }
  /// The power's factor at time t (s): 1 + depth·cos(ω·t + φ) ≥ 0.
  double powerScale(double t_s) const;

 private:
  LightDesc::Type type_;
  BandValues value_;
  glm::dvec3 centre_{0.0}, direction_{0.0, 0.0, -1.0};
  double cosInner_ = 1.0, cosOuter_ = 1.0;
  double radius_ = 0.0;
  double cosDisc_ = 1.0, oneMinusCosDisc_ = 0.0;  // a directional disc's half angle
  glm::dvec3 corner_{0.0}, e0_{0.0}, e1_{0.0}, normal_{0.0};
  double area_m2_ = 0.0;
  double flickerOmega_ = 0.0, flickerDepth_ = 0.0, flickerPhase_ = 0.0;
  Trajectory motion_;
  struct EnvMap;
  std::shared_ptr<const EnvMap> env_;  // a map's texels, or the sky's importance grid
  struct Sky;
  std::shared_ptr<const Sky> sky_;     // an analytic sky
  void buildSky(const SkyDesc& d, const WavelengthGrid& grid);
  bool envImportance_ = true;  // the map sampled by its radiance (else uniformly)
  bool solidAngleSampling_ = true;
  bool cosineSampling_ = true;  // a uniform environment sampled by the receiver's cosine  // a rectangle sampled by solid angle (else by area)
};

/// The transform that builds an area light's geometry: its own for a still light; for a moving
/// one its scale only, in the frame its motion places.
TransformDesc areaLightFrame(const LightDesc& desc);

/// \brief World-from-object matrix of a transform (scale, then rotations x, y, z, then translate).
struct Affine {
  glm::dvec3 col0, col1, col2, offset;  // linear part by columns, then translation
  glm::dvec3 point(const glm::dvec3& p) const { return col0 * p.x + col1 * p.y + col2 * p.z + offset; }
  glm::dvec3 vector(const glm::dvec3& v) const { return col0 * v.x + col1 * v.y + col2 * v.z; }
  /// Normals transform by the inverse transpose of the linear part.
  glm::dvec3 normal(const glm::dvec3& n) const;
  static Affine from(const TransformDesc& t);
};

}  // namespace camsim
