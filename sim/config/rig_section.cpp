// The config's rig: several cameras in one frame. The camera section's pose is the rig frame;
// each rig camera sits at offset_m in it (x right, y down, z forward) rotated by rotate_deg, and
// its camera and sensor keys replace the sections' own. Each camera is parsed as the whole
// config with its sections merged, so every key is checked as a single camera's is.
#include "sim/config/sections.h"

#include <cmath>
#include <glm/geometric.hpp>
#include <glm/mat3x3.hpp>
#include <regex>
#include <set>

#include "sim/config/values.h"

namespace camsim::config {

namespace {

// The value of `key` in map m, found by iteration (operator[] would insert it).
YAML::Node find(const YAML::Node& m, const std::string& key) {
  YAML::Node v(YAML::NodeType::Undefined);
  if (m.IsDefined() && m.IsMap())
    for (auto it = m.begin(); it != m.end(); ++it)
      if (it->first.Scalar() == key) v.reset(it->second);
  return v;
}

// The section `key` of the root with the rig camera's own keys in place of the section's
// (the nodes themselves, so errors keep their file positions).
YAML::Node merged(const YAML::Node& root, const std::string& key, const YAML::Node& own) {
  YAML::Node out(YAML::NodeType::Map);
  auto has = [](const YAML::Node& m, const std::string& k) {
    if (!m.IsDefined() || !m.IsMap()) return false;
    for (auto it = m.begin(); it != m.end(); ++it)
      if (it->first.Scalar() == k) return true;
    return false;
  };
  YAML::Node base(YAML::NodeType::Undefined);
  for (auto it = root.begin(); it != root.end(); ++it)
    if (it->first.Scalar() == key) base.reset(it->second);
  if (base.IsDefined() && base.IsMap())
    for (auto it = base.begin(); it != base.end(); ++it)
      if (!has(own, it->first.Scalar())) out.force_insert(it->first, it->second);
  if (own.IsDefined() && own.IsMap())
    for (auto it = own.begin(); it != own.end(); ++it) out.force_insert(it->first, it->second);
  return out;
}

// Rotation of the rig camera's axes in the rig frame: about x, then y, then z (degrees).
glm::dmat3 rotation(const std::array<double, 3>& deg) {
  const double k = 3.14159265358979323846 / 180.0;
  const double a = deg[0] * k, b = deg[1] * k, c = deg[2] * k;
  const glm::dmat3 Rx(1, 0, 0, 0, std::cos(a), std::sin(a), 0, -std::sin(a), std::cos(a));
  const glm::dmat3 Ry(std::cos(b), 0, -std::sin(b), 0, 1, 0, std::sin(b), 0, std::cos(b));
  const glm::dmat3 Rz(std::cos(c), std::sin(c), 0, -std::sin(c), std::cos(c), 0, 0, 0, 1);
  return Rz * Ry * Rx;
}

}  // namespace

void parseRigSection(const CNode& n, json& out, const YAML::Node& root, Config& cfg, Context& ctx) {
  if (!n.y.IsSequence() || n.y.size() == 0) n.fail("expected a list of cameras (each with a name)");
  if (n.y.size() > 16) n.fail(fmt::format("{} cameras; a rig holds at most 16", n.y.size()));
  out = json::array();
  // The rig frame: the camera section's pose (x right, y down, z forward).
  const glm::dvec3 f = glm::normalize(cfg.camera.lookAt_m - cfg.camera.position_m);
  const glm::dvec3 right = glm::normalize(glm::cross(f, cfg.camera.up));
  const glm::dvec3 down = glm::cross(f, right);
  std::set<std::string> names;
  for (size_t i = 0; i < n.y.size(); ++i) {
    const CNode c = childOf(n, std::to_string(i), n.y[i]);
    json& cj = out.emplace_back(json::object());
    MapReader r(c, cj);
    RigCamera rc;
    const CNode nameNode = r.child("name");
    rc.name = r.string("name", "");
    if (!std::regex_match(rc.name, std::regex("[A-Za-z0-9_-]{1,64}")))
      nameNode.fail("a rig camera needs a name of 1 to 64 letters, digits, '-' or '_' (its output folder)");
    if (!names.insert(rc.name).second) nameNode.fail(fmt::format("two rig cameras are named '{}'", rc.name));
    rc.offset_m = r.vector<3>("offset_m", rc.offset_m, kCoordinate_m);
    rc.rotate_deg = r.vector<3>("rotate_deg", rc.rotate_deg, Range{-360.0, 360.0});
    const CNode cam = r.child("camera"), sen = r.child("sensor");
    for (const char* k : {"position_m", "look_at_m", "up", "motion"})
      if (const YAML::Node v = find(cam.y, k); v.IsDefined())
        childOf(cam, k, v).fail("a rig camera's pose is its offset_m and rotate_deg in the rig frame (the camera "
                                       "section's pose, moving with the camera section's motion)");
    r.finish();

    // The config of this camera: the root with its sections merged, without the rig, and the
    // overrides of rig.i.camera / rig.i.sensor moved onto camera / sensor.
    YAML::Node sub(YAML::NodeType::Map);
    for (auto it = root.begin(); it != root.end(); ++it) {
      const std::string k = it->first.Scalar();
      if (k == "rig" || k == "camera" || k == "sensor") continue;
      sub.force_insert(it->first, it->second);
    }
    sub["camera"] = merged(root, "camera", cam.y);
    sub["sensor"] = merged(root, "sensor", sen.y);
    Context sc = ctx;
    sc.overrides.clear();
    sc.overrideNodes.clear();
    std::vector<size_t> from;  // the main context's index of each override kept
    const std::string own = fmt::format("rig.{}.", i);
    for (size_t k = 0; k < ctx.overrides.size(); ++k) {
      Override o = ctx.overrides[k];
      if (o.path == "rig") continue;  // the rig itself (read above)
      if (o.path.rfind("rig.", 0) == 0) {
        if (o.path.rfind(own + "camera.", 0) == 0 || o.path.rfind(own + "sensor.", 0) == 0) o.path = o.path.substr(own.size());
        else continue;  // another rig camera's, or this one's rig keys (read above)
      }
      sc.overrides.push_back(o);
      sc.overrideNodes.push_back(ctx.overrideNodes[k]);
      from.push_back(k);
    }
    sc.used.assign(sc.overrides.size(), false);
    sc.bounds.clear();
    Config one;
    try {
      one = parseRoot(sub, sc);
    } catch (const ConfigError& e) {
      // A key of this camera's own camera or sensor map is named by its rig path.
      std::string msg = e.what();
      const std::smatch m = [&] {
        std::smatch s;
        std::regex_search(msg, s, std::regex(": (camera|sensor)\\.([A-Za-z0-9_]+)"));
        return s;
      }();
      if (!m.empty()) {
        const YAML::Node& mine = m[1] == "camera" ? cam.y : sen.y;
        if (find(mine, m[2].str()).IsDefined())
          msg.insert(static_cast<size_t>(m.position(0)) + 2, own);
      }
      throw ConfigError(msg);
    }
    for (size_t k = 0; k < from.size(); ++k)
      if (sc.used[k]) ctx.used[from[k]] = true;
    // Its pose in the world.
    const glm::dmat3 R = rotation(rc.rotate_deg);
    const glm::dvec3 fw = R * glm::dvec3(0, 0, 1), dw = R * glm::dvec3(0, 1, 0);
    const glm::dmat3 axes(right, down, f);  // rig → world
    Config& oc = one;
    oc.camera.position_m = cfg.camera.position_m + axes * glm::dvec3(rc.offset_m[0], rc.offset_m[1], rc.offset_m[2]);
    oc.camera.lookAt_m = oc.camera.position_m + axes * fw;
    oc.camera.up = -(axes * dw);
    oc.source = cfg.source;
    cj["camera"] = (*one.resolved)["camera"];
    cj["sensor"] = (*one.resolved)["sensor"];
    cj["position_m"] = {oc.camera.position_m.x, oc.camera.position_m.y, oc.camera.position_m.z};
    rc.config = std::make_shared<const Config>(std::move(one));
    cfg.rig.push_back(std::move(rc));
  }
  // One scene, one wavelength grid: the cameras' automatic grids must agree.
  for (const RigCamera& rc : cfg.rig)
    if (std::abs(rc.config->render.wavelengthMax_nm - cfg.rig[0].config->render.wavelengthMax_nm) > 1e-9)
      n.fail(fmt::format("the rig's cameras need one wavelength grid, but '{}' reaches {:g} nm and '{}' {:g} nm (their "
                         "sensors respond differently in the infrared): set render.wavelength_max_nm",
                         cfg.rig[0].name, cfg.rig[0].config->render.wavelengthMax_nm, rc.name,
                         rc.config->render.wavelengthMax_nm));
}

}  // namespace camsim::config
