// Small vector helpers: orthonormal frames, direction sampling and ray-origin offsets.
#pragma once

#include <cmath>
#include <glm/geometric.hpp>
#include <glm/vec2.hpp>
#include <glm/vec3.hpp>
#include <limits>

namespace camsim {

inline constexpr double kPi = 3.14159265358979323846;
inline constexpr double kInvPi = 1.0 / kPi;

/// \brief Right-handed orthonormal frame around a unit normal (Duff et al. 2017, "Building an
/// Orthonormal Basis, Revisited": no branch on the normal but its sign, no precision loss).
struct Frame {
  glm::dvec3 s, t, n;
  explicit Frame(const glm::dvec3& normal) : n(normal) {
    const double sign = std::copysign(1.0, n.z);
    const double a = -1.0 / (sign + n.z);
    const double b = n.x * n.y * a;
    s = {1.0 + sign * n.x * n.x * a, sign * b, -sign * n.x};
    t = {b, sign + n.y * n.y * a, -n.y};
  }
  /// The frame whose x axis is `tangent` projected onto the plane of `normal` (a surface's u
  /// direction, for anisotropic roughness); the normal-only frame when the tangent is (nearly)
  /// parallel to the normal or zero.
  Frame(const glm::dvec3& normal, const glm::dvec3& tangent) : Frame(normal) {
    const glm::dvec3 p = tangent - normal * glm::dot(normal, tangent);
    const double len = glm::length(p);
    if (!(len > 1e-9 * glm::length(tangent))) return;
    s = p / len;
    t = glm::cross(n, s);
  }
  glm::dvec3 toWorld(const glm::dvec3& v) const { return s * v.x + t * v.y + n * v.z; }
  glm::dvec3 toLocal(const glm::dvec3& v) const {
    return {glm::dot(v, s), glm::dot(v, t), glm::dot(v, n)};
  }
};

/// Cosine-weighted direction about +z; pdf = cosθ/π.
inline glm::dvec3 sampleCosineHemisphere(glm::dvec2 u) {
  const double r = std::sqrt(u.x);
  const double phi = 2.0 * kPi * u.y;
  return {r * std::cos(phi), r * std::sin(phi), std::sqrt(std::max(0.0, 1.0 - u.x))};
}

/// Uniform direction on the unit sphere; pdf = 1/(4π).
inline glm::dvec3 sampleUniformSphere(glm::dvec2 u) {
  const double z = 1.0 - 2.0 * u.x;
  const double r = std::sqrt(std::max(0.0, 1.0 - z * z));
  const double phi = 2.0 * kPi * u.y;
  return {r * std::cos(phi), r * std::sin(phi), z};
}

inline double maxAbsComponent(const glm::dvec3& v) {
  return std::max(std::abs(v.x), std::max(std::abs(v.y), std::abs(v.z)));
}

/// \brief Distance to move a ray origin off a surface so that Embree's single-precision
/// traversal cannot find the surface it starts on. Embree's hit distances carry a relative error
/// of a few float ulps of the magnitudes involved (the hit point and the primitive's vertices), so
/// the offset is a fixed number of ulps of that scale: scale-invariant from millimetres to
/// kilometres. 16 ulps (≈1.9·10⁻⁶ relative) covers the
/// rounding of Embree's float ray-triangle and ray-sphere tests with margin.
inline double rayOffset(double errorScale_m) {
  constexpr double kUlps = 16.0;
  return kUlps * std::numeric_limits<float>::epsilon() * errorScale_m;
}

}  // namespace camsim
