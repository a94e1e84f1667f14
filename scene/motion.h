// Rigid motion over time: poses (a rotation as a unit quaternion and a translation), keyframed
// trajectories interpolated linearly and by slerp (with optional holds), and the TUM trajectory
// format (timestamp tx ty tz qx qy qz qw) read and written.
#pragma once

#include <glm/vec3.hpp>
#include <string>
#include <vector>

namespace camsim {

/// \brief A unit quaternion w + xi + yj + zk.
struct Quat {
  double w = 1.0, x = 0.0, y = 0.0, z = 0.0;
  /// The rotation of a vector: q·v·q*.
  glm::dvec3 rotate(const glm::dvec3& v) const;
  /// The inverse rotation: q*·v·q.
  glm::dvec3 unrotate(const glm::dvec3& v) const;
  Quat conj() const { return {w, -x, -y, -z}; }
  double dot(const Quat& o) const { return w * o.w + x * o.x + y * o.y + z * o.z; }
  /// From an orthonormal right-handed matrix given by its columns (Shepperd's method).
  static Quat fromColumns(const glm::dvec3& c0, const glm::dvec3& c1, const glm::dvec3& c2);
  /// The rotation of TransformDesc::rotate_deg: about x, then y, then z (Rz·Ry·Rx).
  static Quat fromEulerXyz_deg(const glm::dvec3& deg);
};
Quat operator*(const Quat& a, const Quat& b);
/// Spherical linear interpolation along the shorter arc, constant angular speed.
Quat slerp(const Quat& a, const Quat& b, double u);

/// \brief A rigid placement: x_world = q·x_local + t.
struct Pose {
  glm::dvec3 t{0.0};
  Quat q;
  glm::dvec3 point(const glm::dvec3& p) const { return q.rotate(p) + t; }
  glm::dvec3 inversePoint(const glm::dvec3& p) const { return q.unrotate(p - t); }
  bool operator==(const Pose& o) const {
    return t == o.t && q.w == o.q.w && q.x == o.q.x && q.y == o.q.y && q.z == o.q.z;
  }
};
/// The composition a·b: b's placement, then a's (x ↦ a(b(x))).
inline Pose operator*(const Pose& a, const Pose& b) { return {a.t + a.q.rotate(b.t), a.q * b.q}; }
/// The camera frame (x right, y down, z forward, OpenCV's) of a camera at `position` looking at
/// `lookAt` with `up` appearing up: its centre and the rotation whose columns are its axes, computed
/// as the Camera computes them (up must not be parallel to the view).
Pose lookAtPose(const glm::dvec3& position, const glm::dvec3& lookAt, const glm::dvec3& up);
/// Linear in translation, slerp in rotation.
Pose interpolate(const Pose& a, const Pose& b, double u);

/// \brief A keyframe: the pose at time t_s; with `hold`, the pose stays until the next keyframe
/// and then jumps (a step), else it moves linearly (slerp) to the next.
struct Keyframe {
  double t_s = 0.0;
  Pose pose;
  bool hold = false;
};

/// \brief A pose as a function of time: keyframes in strictly increasing time; before the first
/// and after the last the pose is held.
class Trajectory {
 public:
  Trajectory() = default;
  /// Throws std::invalid_argument unless the times increase strictly and are finite.
  explicit Trajectory(std::vector<Keyframe> keys);
  bool empty() const { return keys_.empty(); }
  const std::vector<Keyframe>& keys() const { return keys_; }
  Pose at(double t_s) const;
  /// True when the pose changes anywhere within [a, b].
  bool movesDuring(double a, double b) const;
  /// True when some keyframe changes the pose's law within (a, b): then a linear (slerp) step
  /// from a to b is not exact.
  bool bendsWithin(double a, double b) const;
  /// True when any two keyframes differ.
  bool moves() const;

 private:
  std::vector<Keyframe> keys_;
};

/// \brief Reads a TUM trajectory (one "timestamp tx ty tz qx qy qz qw" per line, '#' comments):
/// a std::invalid_argument "path:line: reason" for a missing column, a non-finite number, a
/// zero-norm quaternion or a timestamp that does not increase. Quaternions are normalised.
Trajectory readTumTrajectory(const std::string& path);
/// The same from text (`name` labels errors).
Trajectory parseTumTrajectory(const std::string& text, const std::string& name);
/// One TUM line for a pose at time t (seconds, 9 decimals; positions and quaternion to 1e-12).
std::string tumLine(double t_s, const Pose& p);

}  // namespace camsim
