// The config's time: the sequence section (frame count, rate or start times) and the motion of
// the camera and the objects, as keyframes or as a TUM trajectory file.
#include <glm/geometric.hpp>
#include <stdexcept>

#include "scene/motion.h"
#include "sim/config/sections.h"
#include "sim/config/values.h"

namespace camsim::config {

namespace {

constexpr Range kTime_s{-1e9, 1e9, false, false, "about 30 years either side of 0"};

// The keyframes of a `motion` list: each map read by `pose` (which reads its own pose keys),
// with t_s (increasing) and hold.
template <class PoseOf>
std::vector<Keyframe> parseKeyframes(const CNode& n, json& out, PoseOf&& pose) {
  if (!n.y.IsSequence() || n.y.size() == 0)
    n.fail("expected a list of keyframes ({t_s, ...}) or a map {tum_file, time_offset_s}");
  out = json::array();
  std::vector<Keyframe> keys;
  for (size_t i = 0; i < n.y.size(); ++i) {
    const CNode k = childOf(n, std::to_string(i), n.y[i]);
    json& kj = out.emplace_back(json::object());
    MapReader r(k, kj);
    const CNode tn = r.child("t_s");
    Keyframe key;
    key.t_s = r.number("t_s", kTime_s);
    if (!keys.empty() && !(key.t_s > keys.back().t_s))
      tn.fail(fmt::format("{} s does not follow the previous keyframe's {} s: keyframe times must increase", key.t_s,
                          keys.back().t_s));
    key.pose = pose(r);
    key.hold = r.boolean("hold", false);
    r.finish();
    keys.push_back(key);
  }
  return keys;
}

// A TUM trajectory file: {tum_file, time_offset_s}.
Trajectory parseTumMotion(const CNode& n, json& out) {
  MapReader r(n, out);
  const CNode f = r.child("tum_file");
  if (!f.present()) f.fail("required key is missing: the TUM trajectory file (timestamp tx ty tz qx qy qz qw per line)");
  const std::string path = resolvePath(f, r.string("tum_file", ""));
  const double offset = r.number("time_offset_s", 0.0, kTime_s);
  r.finish();
  Trajectory tr;
  try {
    tr = readTumTrajectory(path);
  } catch (const std::exception& e) {
    f.fail(e.what());
  }
  std::vector<Keyframe> keys = tr.keys();
  for (Keyframe& k : keys) k.t_s += offset;
  return Trajectory(std::move(keys));
}

// The camera frame (x right, y down, z forward) of a camera at `pos` looking at `look` with `up`.
Pose cameraPose(const glm::dvec3& pos, const glm::dvec3& look, const glm::dvec3& up, const CNode& at) {
  const glm::dvec3 d = look - pos;
  if (!(glm::length(d) > 0.0)) at.fail("look_at_m equals position_m");
  if (!(glm::length(up) > 0.0) || glm::length(glm::cross(glm::normalize(d), glm::normalize(up))) < 1e-9)
    at.fail("up must not be zero or parallel to the viewing direction");
  return lookAtPose(pos, look, up);
}

// Every keyframe of a moving `what` within the coordinates single precision resolves.
void checkReach(const CNode& n, const Trajectory& tr, const char* what) {
  for (const Keyframe& k : tr.keys()) {
    const double reach = std::max({std::abs(k.pose.t.x), std::abs(k.pose.t.y), std::abs(k.pose.t.z)});
    if (reach > kCoordinate_m.hi)
      n.fail(fmt::format("the {} reaches {} m from the origin at {} s, beyond the {:g} m single precision resolves", what, reach,
                         k.t_s, kCoordinate_m.hi));
  }
}

// True when every keyframe gave the same values (a still motion).
template <class T>
bool allSame(const std::vector<T>& given) {
  for (const T& g : given)
    if (!(g == given.front())) return false;
  return true;
}

// A placement's motion (an object's, a rectangle light's): keyframes {t_s, translate_m,
// rotate_deg, hold} defaulting to the transform's, or a TUM file. Still keyframes place the
// transform at the first and give no motion; the transform's scale stays either way.
Trajectory parsePlacementMotion(const CNode& n, json& out, TransformDesc& xf, const char* what) {
  Trajectory tr;
  if (n.y.IsMap()) {
    tr = parseTumMotion(n, out);
  } else {
    std::vector<std::pair<glm::dvec3, glm::dvec3>> given;  // translate, rotate of each keyframe
    tr = Trajectory(parseKeyframes(n, out, [&](MapReader& r) {
      const glm::dvec3 t = v3(r.vector<3>("translate_m", a3(xf.translate_m), kCoordinate_m));
      const glm::dvec3 rot = v3(r.vector<3>("rotate_deg", a3(xf.rotate_deg), kRotation_deg));
      given.emplace_back(t, rot);
      return Pose{t, Quat::fromEulerXyz_deg(rot)};
    }));
    if (allSame(given)) {
      // Still keyframes: it stands at the first, placed as its transform places it.
      xf.translate_m = given.front().first;
      xf.rotate_deg = given.front().second;
      return {};
    }
  }
  checkReach(n, tr, what);
  return tr;
}

}  // namespace

void parseSequenceSection(const CNode& n, json& out, SequenceDesc& d) {
  d.enabled = true;
  MapReader r(n, out);
  const CNode times = r.child("frame_times_s"), fps = r.child("fps"), frames = r.child("frames");
  if (times.present() && (fps.present() || frames.present()))
    times.fail("give frame_times_s, or frames and fps, not both");
  d.start_s = r.number("start_s", 0.0, kTime_s);
  if (times.present()) {
    if (r.child("start_s").present()) times.fail("frame_times_s gives every start: start_s does not apply");
    if (!times.y.IsSequence() || times.y.size() == 0) times.fail("expected a list of frame start times (s)");
    if (times.y.size() > 1000000) times.fail("more than 10^6 frames");
    for (size_t i = 0; i < times.y.size(); ++i) {
      CNode e = times;
      e.y.reset(times.y[i]);
      e.path = fmt::format("{}[{}]", times.path, i);
      const double t = checkedNumber(e, kTime_s);
      if (!d.frameTimes_s.empty() && !(t > d.frameTimes_s.back()))
        e.fail(fmt::format("{} s does not follow the previous frame's {} s: frame times must increase", t, d.frameTimes_s.back()));
      d.frameTimes_s.push_back(t);
    }
    out["frame_times_s"] = d.frameTimes_s;
    d.frames = static_cast<int>(d.frameTimes_s.size());
    d.start_s = d.frameTimes_s.front();
  } else {
    d.frames = static_cast<int>(r.integer("frames", 1, 1, 1000000));
    d.fps = r.number("fps", d.fps, Range{0.0, 1e6, true, false, "up to a million frames per second"});
  }
  d.motionBlur = r.boolean("motion_blur", d.motionBlur);
  d.flowExr = r.boolean("flow_exr", d.flowExr);
  r.finish();
}

std::shared_ptr<const Trajectory> parseCameraMotion(const CNode& n, json& out, CameraDesc& c) {
  if (!n.present() || n.y.IsNull()) return nullptr;
  Trajectory tr;
  if (n.y.IsMap()) {
    tr = parseTumMotion(n, out);
  } else {
    std::vector<std::array<glm::dvec3, 3>> given;  // position, look-at, up of each keyframe
    tr = Trajectory(parseKeyframes(n, out, [&](MapReader& r) {
      const glm::dvec3 pos = v3(r.vector<3>("position_m", a3(c.position_m), kCoordinate_m));
      const glm::dvec3 look = v3(r.vector<3>("look_at_m", a3(c.lookAt_m), kCoordinate_m));
      const glm::dvec3 up = v3(r.vector<3>("up", a3(c.up), kDirection));
      given.push_back({pos, look, up});
      return cameraPose(pos, look, up, r.node());
    }));
    if (!tr.moves()) {
      // Still keyframes: the camera stands at the first, given as the camera section gives a pose.
      c.position_m = given.front()[0];
      c.lookAt_m = given.front()[1];
      c.up = given.front()[2];
      return nullptr;
    }
  }
  if (!tr.moves()) {
    const Pose p = tr.keys().front().pose;
    c.position_m = p.t;
    c.lookAt_m = p.t + p.q.rotate({0, 0, 1});
    c.up = -p.q.rotate({0, 1, 0});
    return nullptr;
  }
  checkReach(n, tr, "camera");
  return std::make_shared<const Trajectory>(std::move(tr));
}

void parseLightMotion(const CNode& n, json& out, LightDesc& d) {
  if (d.type == LightDesc::Type::Environment) n.fail("an environment light surrounds the scene and does not move");
  if (d.type == LightDesc::Type::RectArea) {
    // A rectangle light is placed as an object is: its transform's translation and rotation move.
    d.motion = parsePlacementMotion(n, out, d.transform, "light");
    return;
  }
  if (d.type == LightDesc::Type::SphereArea) {
    // A sphere light's centre moves (a TUM file's rotations turn a uniform sphere into itself).
    if (n.y.IsMap()) {
      d.motion = parseTumMotion(n, out);
    } else {
      std::vector<glm::dvec3> given;
      d.motion = Trajectory(parseKeyframes(n, out, [&](MapReader& r) {
        given.push_back(v3(r.vector<3>("position_m", a3(d.position_m), kCoordinate_m)));
        return Pose{given.back(), Quat{}};
      }));
      if (allSame(given)) {
        d.position_m = given.front();
        d.motion = {};
        return;
      }
    }
    checkReach(n, d.motion, "light");
    return;
  }
  if (n.y.IsMap()) {
    // A TUM trajectory: the light's position, and the rotation that turns its direction.
    d.motion = parseTumMotion(n, out);
    checkReach(n, d.motion, "light");
    return;
  }
  if (!n.y.IsSequence()) n.fail("expected a list of keyframes {t_s, position_m, direction, hold} or {tum_file, time_offset_s}");
  const glm::dvec3 base = glm::normalize(d.direction);
  std::vector<std::pair<glm::dvec3, glm::dvec3>> given;
  const Trajectory tr(parseKeyframes(n, out, [&](MapReader& r) {
    const glm::dvec3 pos = v3(r.vector<3>("position_m", a3(d.position_m), kCoordinate_m));
    const CNode dn = r.child("direction");
    const glm::dvec3 dir = v3(r.vector<3>("direction", a3(d.direction), kDirection));
    if (!(glm::length(dir) > 0.0)) dn.fail("a direction must not be zero");
    const glm::dvec3 to = glm::normalize(dir);
    given.emplace_back(pos, to);
    // The shortest arc from the light's direction to this one (half-way quaternion).
    const double c = glm::dot(base, to);
    Quat q;
    if (c < -1.0 + 1e-12) {
      const glm::dvec3 axis = glm::normalize(std::abs(base.x) < 0.9 ? glm::cross(base, {1, 0, 0}) : glm::cross(base, {0, 1, 0}));
      q = {0.0, axis.x, axis.y, axis.z};
    } else {
      const glm::dvec3 x = glm::cross(base, to);
      const double w = 1.0 + c, n2 = std::sqrt(w * w + glm::dot(x, x));
      q = {w / n2, x.x / n2, x.y / n2, x.z / n2};
    }
    return Pose{pos, q};
  }));
  if (allSame(given)) {
    d.position_m = given.front().first;
    d.direction = given.front().second;
    return;
  }
  d.motion = tr;
}

void parseObjectMotion(const CNode& n, json& out, ShapeDesc& s) {
  if (!n.present() || n.y.IsNull()) return;
  s.motion = parsePlacementMotion(n, out, s.transform, "object");
}

}  // namespace camsim::config
