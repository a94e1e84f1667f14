// The config's objects: spheres, rectangles, boxes and OBJ meshes, each with a material and a transform.
#include "sim/config/sections.h"

#include <algorithm>
#include <glm/common.hpp>

#include "sim/config/values.h"

namespace camsim::config {

void parseObjectsSection(const CNode& n, json& out, SceneDesc& scene, ParseState& st) {
  out = json::array();
  if (!n.present() || n.y.IsNull()) return;
  if (!n.y.IsSequence()) n.fail("expected a list of objects");
  for (size_t i = 0; i < n.y.size(); ++i) {
    const CNode o = childOf(n, std::to_string(i), n.y[i]);
    json& oj = out.emplace_back(json::object());
    MapReader r(o, oj);
    ShapeDesc s;
    s.name = r.string("name", fmt::format("object{}", i));
    const std::string shape = r.choice("shape", "", {"sphere", "rectangle", "box", "mesh"});
    const CNode matNode = r.child("material");
    const std::string mat = r.string("material", "");
    if (mat.empty()) matNode.fail("required key is missing: the name of a material");
    // A medium inside: the closed shape bounds it (its surface a material, or `none`).
    if (const CNode med = r.child("interior_medium"); med.present()) {
      const std::string mn = r.string("interior_medium", "");
      const auto it = st.mediumIndex.find(mn);
      if (it == st.mediumIndex.end()) med.fail(fmt::format("no medium named '{}' (media)", mn));
      if (it->second == scene.sceneMedium) med.fail(fmt::format("'{}' fills the scene: an object encloses another medium", mn));
      s.interior = it->second;
    }
    const auto mi = st.materialIndex.find(mat);
    if (mat == "none" && mi == st.materialIndex.end()) {
      // No surface: only the medium's boundary (one shared interface material).
      if (s.interior < 0) matNode.fail("material none is a medium's boundary only: give interior_medium too");
      if (!st.interfaceMaterial) {
        MaterialDesc md;
        md.name = "none";
        md.type = MaterialDesc::Type::Interface;
        st.interfaceMaterial = static_cast<int>(scene.materials.size());
        scene.materials.push_back(md);
      }
      s.material = *st.interfaceMaterial;
    } else {
      if (mi == st.materialIndex.end()) matNode.fail(fmt::format("no material named '{}'", mat));
      s.material = mi->second;
    }
    s.transform = parseTransform(r.child("transform"), oj["transform"]);
    if (const CNode m = r.child("motion"); m.present()) {
      parseObjectMotion(m, oj["motion"], s);
      if (!st.objectMotionNode) st.objectMotionNode = m;
    }
    if (shape == "sphere") {
      s.type = ShapeDesc::Type::Sphere;
      s.radius_m = r.number("radius_m", kSize_m);
      if (s.transform.scale.x != s.transform.scale.y || s.transform.scale.x != s.transform.scale.z)
        r.child("transform").fail("a sphere takes a uniform scale only (an ellipsoid is a mesh)");
    } else if (shape == "rectangle") {
      s.type = ShapeDesc::Type::Rectangle;
      s.size_m = v2(r.vector<2>("size_m", a2(s.size_m), kSize_m));
    } else if (shape == "box") {
      s.type = ShapeDesc::Type::Box;
      s.boxSize_m = v3(r.vector<3>("size_m", a3(s.boxSize_m), kSize_m));
    } else {
      s.type = ShapeDesc::Type::Mesh;
      const CNode f = r.child("file");
      if (!f.present()) f.fail("required key is missing: the OBJ file");
      s.meshPath = resolvePath(f, r.string("file", ""));
    }
    // The scaled shape must stay where single precision resolves it (kCoordinate_m): a size and
    // a scale each within bounds can still multiply past it. (A mesh's vertices are checked as it loads, in scene/mesh_obj.cpp.)
    if (s.type != ShapeDesc::Type::Mesh) {
      const double size = s.type == ShapeDesc::Type::Sphere ? 2.0 * s.radius_m
                          : s.type == ShapeDesc::Type::Rectangle ? std::max(s.size_m.x, s.size_m.y)
                                                                 : std::max({s.boxSize_m.x, s.boxSize_m.y, s.boxSize_m.z});
      const glm::dvec3 t = glm::abs(s.transform.translate_m);
      const double reach = std::max({t.x, t.y, t.z}) +
                           size * std::max({s.transform.scale.x, s.transform.scale.y, s.transform.scale.z});
      if (reach > kCoordinate_m.hi)
        r.child("transform").fail(fmt::format("the scaled shape reaches {:.3g} m from the origin, beyond the {:g} m "
                                              "single precision resolves (6 cm there)",
                                              reach, kCoordinate_m.hi));
    }
    r.finish();
    scene.shapes.push_back(std::move(s));
  }
}

}  // namespace camsim::config
