#include "scene/motion.h"

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstdlib>
#include <fmt/format.h>
#include <glm/geometric.hpp>
#include <sstream>
#include <stdexcept>

#include "core/input_file.h"

namespace camsim {

namespace {
constexpr double kDegToRad = 3.14159265358979323846 / 180.0;

Quat normalised(const Quat& q) {
  const double n = std::sqrt(q.dot(q));
  return {q.w / n, q.x / n, q.y / n, q.z / n};
}
}  // namespace

glm::dvec3 Quat::rotate(const glm::dvec3& v) const {
  // v + 2w(u×v) + 2u×(u×v), u the vector part.
  const glm::dvec3 u{x, y, z};
  const glm::dvec3 c = glm::dvec3(u.y * v.z - u.z * v.y, u.z * v.x - u.x * v.z, u.x * v.y - u.y * v.x);
  const glm::dvec3 cc = glm::dvec3(u.y * c.z - u.z * c.y, u.z * c.x - u.x * c.z, u.x * c.y - u.y * c.x);
  return v + 2.0 * (w * c + cc);
}

glm::dvec3 Quat::unrotate(const glm::dvec3& v) const { return conj().rotate(v); }

Quat operator*(const Quat& a, const Quat& b) {
  return {a.w * b.w - a.x * b.x - a.y * b.y - a.z * b.z, a.w * b.x + a.x * b.w + a.y * b.z - a.z * b.y,
          a.w * b.y - a.x * b.z + a.y * b.w + a.z * b.x, a.w * b.z + a.x * b.y - a.y * b.x + a.z * b.w};
}

Quat Quat::fromColumns(const glm::dvec3& c0, const glm::dvec3& c1, const glm::dvec3& c2) {
  // m[r][c] with columns c0, c1, c2; the largest of w, x, y, z is found first (Shepperd 1978).
  const double m00 = c0.x, m10 = c0.y, m20 = c0.z, m01 = c1.x, m11 = c1.y, m21 = c1.z, m02 = c2.x, m12 = c2.y,
               m22 = c2.z;
  const double tr = m00 + m11 + m22;
  Quat q;
  if (tr >= m00 && tr >= m11 && tr >= m22) {
    const double s = 2.0 * std::sqrt(1.0 + tr);
    q = {0.25 * s, (m21 - m12) / s, (m02 - m20) / s, (m10 - m01) / s};
  } else if (m00 >= m11 && m00 >= m22) {
    const double s = 2.0 * std::sqrt(1.0 + m00 - m11 - m22);
    q = {(m21 - m12) / s, 0.25 * s, (m01 + m10) / s, (m02 + m20) / s};
  } else if (m11 >= m22) {
    const double s = 2.0 * std::sqrt(1.0 + m11 - m00 - m22);
    q = {(m02 - m20) / s, (m01 + m10) / s, 0.25 * s, (m12 + m21) / s};
  } else {
    const double s = 2.0 * std::sqrt(1.0 + m22 - m00 - m11);
    q = {(m10 - m01) / s, (m02 + m20) / s, (m12 + m21) / s, 0.25 * s};
  }
  q = normalised(q);
  if (q.w < 0.0) q = {-q.w, -q.x, -q.y, -q.z};
  return q;
}

Quat Quat::fromEulerXyz_deg(const glm::dvec3& deg) {
  auto axis = [](double a, int i) {
    Quat q{std::cos(0.5 * a), 0, 0, 0};
    const double s = std::sin(0.5 * a);
    (i == 0 ? q.x : i == 1 ? q.y : q.z) = s;
    return q;
  };
  return normalised(axis(deg.z * kDegToRad, 2) * axis(deg.y * kDegToRad, 1) * axis(deg.x * kDegToRad, 0));
}

Quat slerp(const Quat& a, const Quat& b0, double u) {
  Quat b = b0;
  double c = a.dot(b);
  if (c < 0.0) {
    b = {-b.w, -b.x, -b.y, -b.z};
    c = -c;
  }
  if (c > 1.0 - 1e-12) {
    // Nearly equal (θ < 1.5·10⁻⁶ rad): the normalised chord is the arc to ~θ³ ≈ 10⁻¹⁸.
    return normalised({a.w + u * (b.w - a.w), a.x + u * (b.x - a.x), a.y + u * (b.y - a.y), a.z + u * (b.z - a.z)});
  }
  const double theta = std::acos(std::min(1.0, c)), s = std::sin(theta);
  const double wa = std::sin((1.0 - u) * theta) / s, wb = std::sin(u * theta) / s;
  return normalised({wa * a.w + wb * b.w, wa * a.x + wb * b.x, wa * a.y + wb * b.y, wa * a.z + wb * b.z});
}

Pose lookAtPose(const glm::dvec3& position, const glm::dvec3& lookAt, const glm::dvec3& up) {
  const glm::dvec3 axis = glm::normalize(lookAt - position);
  const glm::dvec3 right = glm::normalize(glm::cross(axis, up));
  return {position, Quat::fromColumns(right, glm::cross(axis, right), axis)};
}

Pose interpolate(const Pose& a, const Pose& b, double u) {
  if (u <= 0.0) return a;
  if (u >= 1.0) return b;
  return {a.t + (b.t - a.t) * u, slerp(a.q, b.q, u)};
}

Trajectory::Trajectory(std::vector<Keyframe> keys) : keys_(std::move(keys)) {
  for (size_t i = 0; i < keys_.size(); ++i) {
    if (!std::isfinite(keys_[i].t_s)) throw std::invalid_argument(fmt::format("keyframe {}: time is not finite", i));
    if (i > 0 && !(keys_[i].t_s > keys_[i - 1].t_s))
      throw std::invalid_argument(fmt::format("keyframe {} at {} s does not follow keyframe {} at {} s: times must increase",
                                              i, keys_[i].t_s, i - 1, keys_[i - 1].t_s));
  }
}

Pose Trajectory::at(double t) const {
  if (keys_.empty()) return {};
  if (t <= keys_.front().t_s) return keys_.front().pose;
  if (t >= keys_.back().t_s) return keys_.back().pose;
  const auto it = std::upper_bound(keys_.begin(), keys_.end(), t, [](double v, const Keyframe& k) { return v < k.t_s; });
  const Keyframe& b = *it;
  const Keyframe& a = *(it - 1);
  if (a.hold) return a.pose;
  return interpolate(a.pose, b.pose, (t - a.t_s) / (b.t_s - a.t_s));
}

bool Trajectory::moves() const {
  for (size_t i = 1; i < keys_.size(); ++i)
    if (!(keys_[i].pose == keys_[0].pose)) return true;
  return false;
}

bool Trajectory::movesDuring(double a, double b) const {
  if (!moves()) return false;
  // The pose changes within [a, b] unless [a, b] lies in a stretch between keyframes (or beyond
  // the ends) over which it is constant.
  const Pose pa = at(a);
  for (const Keyframe& k : keys_)
    if (k.t_s > a && k.t_s < b && !(k.pose == pa)) return true;
  if (!(at(b) == pa)) return true;
  // Equal at both ends with no differing keyframe inside: a hold, or a segment that returns
  // (impossible for a linear segment between equal poses).
  return false;
}

bool Trajectory::bendsWithin(double a, double b) const {
  for (const Keyframe& k : keys_)
    if (k.t_s > a && k.t_s < b) return true;
  return false;
}

Trajectory parseTumTrajectory(const std::string& text, const std::string& name) {
  std::vector<Keyframe> keys;
  std::istringstream in(text);
  std::string line;
  int lineNo = 0;
  while (std::getline(in, line)) {
    ++lineNo;
    if (!line.empty() && line.back() == '\r') line.pop_back();
    const size_t first = line.find_first_not_of(" \t");
    if (first == std::string::npos || line[first] == '#') continue;
    std::istringstream ls(line);
    std::string tok;
    double v[8];
    int n = 0;
    static const char* kColumns[8] = {"timestamp", "tx", "ty", "tz", "qx", "qy", "qz", "qw"};
    while (ls >> tok) {
      if (n == 8)
        throw std::invalid_argument(fmt::format("{}:{}: more than 8 columns (timestamp tx ty tz qx qy qz qw)", name, lineNo));
      errno = 0;
      char* end = nullptr;
      const double x = std::strtod(tok.c_str(), &end);
      if (end == tok.c_str() || *end != '\0')
        throw std::invalid_argument(fmt::format("{}:{}: column {} ({}): '{}' is not a number", name, lineNo, n + 1, kColumns[n], tok));
      if (!std::isfinite(x) || errno == ERANGE)
        throw std::invalid_argument(fmt::format("{}:{}: column {} ({}): '{}' is not finite", name, lineNo, n + 1, kColumns[n], tok));
      v[n++] = x;
    }
    if (n < 8)
      throw std::invalid_argument(fmt::format("{}:{}: {} columns, expected 8 (timestamp tx ty tz qx qy qz qw); '{}' is missing",
                                              name, lineNo, n, kColumns[n]));
    const Quat q{v[7], v[4], v[5], v[6]};
    const double norm = std::sqrt(q.dot(q));
    if (!(norm > 1e-6))
      throw std::invalid_argument(fmt::format("{}:{}: the quaternion (qx qy qz qw) has norm {:g}: not a rotation", name, lineNo, norm));
    if (!keys.empty() && !(v[0] > keys.back().t_s))
      throw std::invalid_argument(fmt::format("{}:{}: timestamp {} does not follow {}: timestamps must increase", name, lineNo,
                                              tok.empty() ? 0.0 : v[0], keys.back().t_s));
    Keyframe k;
    k.t_s = v[0];
    k.pose.t = {v[1], v[2], v[3]};
    k.pose.q = normalised(q);
    keys.push_back(k);
  }
  if (keys.empty()) throw std::invalid_argument(fmt::format("{}:1: no poses (timestamp tx ty tz qx qy qz qw per line)", name));
  return Trajectory(std::move(keys));
}

Trajectory readTumTrajectory(const std::string& path) {
  return parseTumTrajectory(readInputFile(path, kMaxTextFileBytes, "trajectory file"), path);
}

std::string tumLine(double t_s, const Pose& p) {
  return fmt::format("{:.9f} {:.12g} {:.12g} {:.12g} {:.12g} {:.12g} {:.12g} {:.12g}", t_s, p.t.x, p.t.y, p.t.z, p.q.x, p.q.y,
                     p.q.z, p.q.w);
}

}  // namespace camsim
