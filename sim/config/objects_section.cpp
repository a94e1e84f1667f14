// The config's objects: spheres, rectangles, boxes and OBJ meshes, each with a material and a transform.
#include "sim/config/sections.h"

#include <algorithm>
#include <glm/common.hpp>

#include "core/photometry.h"
#include "scene/gltf.h"
#include "scene/light.h"
#include "scene/texture.h"
#include "sim/config/values.h"

namespace camsim::config {

namespace {

// An asset from a glTF file (`gltf:`): its meshes as shapes with its materials, placed by the
// object's transform, and its punctual lights with their photometric intensities in SI.
void importGltf(MapReader& r, const CNode& o, json& oj, size_t i, SceneDesc& scene, ParseState& st) {
  const CNode f = r.child("gltf");
  const std::string path = resolvePath(f, r.string("gltf", ""));
  const std::string name = r.string("name", fmt::format("object{}", i));
  const TransformDesc t = parseTransform(r.child("transform"), oj["transform"]);
  const Affine a = Affine::from(t);
  const double placement[12] = {a.col0.x, a.col0.y, a.col0.z, a.col1.x, a.col1.y, a.col1.z,
                                a.col2.x, a.col2.y, a.col2.z, a.offset.x, a.offset.y, a.offset.z};
  if (r.has("material") || r.has("shape") || r.has("motion") || r.has("interior_medium"))
    o.fail("an imported glTF object takes gltf, name, transform and camera only (its materials are the file's)");
  GltfAsset asset;
  try {
    asset = loadGltf(path, name, placement);
  } catch (const GltfError& e) {
    f.fail(e.what());
  }
  // `camera`: one of the asset's perspective cameras (by name or by its index in the order
  // found) becomes the config's camera.
  if (const CNode c = r.child("camera"); c.present()) {
    if (st.importedCamera) c.fail("another object's camera is the config's already: " + st.importedCamera->source);
    const std::string want = r.string("camera", "");
    const GltfCamera* chosen = nullptr;
    for (const GltfCamera& g : asset.cameras)
      if (g.name == want) chosen = &g;
    if (!chosen && !want.empty() && std::all_of(want.begin(), want.end(), ::isdigit) && std::stoul(want) < asset.cameras.size())
      chosen = &asset.cameras[std::stoul(want)];
    if (!chosen) {
      std::string names;
      for (const GltfCamera& g : asset.cameras) names += (names.empty() ? "" : ", ") + g.name;
      c.fail(fmt::format("the asset has no camera '{}' ({})", want, names.empty() ? "it has none" : "it has " + names));
    }
    st.importedCamera = ParseState::ImportedCamera{chosen->position_m, chosen->forward, chosen->up, chosen->yfov_rad,
                                                   chosen->aspectRatio, fmt::format("objects.{}: {}: camera {}", i, path, chosen->name), c};
  }
  const int base = static_cast<int>(scene.materials.size());
  for (MaterialDesc& m : asset.materials) scene.materials.push_back(std::move(m));
  for (ShapeDesc& s : asset.shapes) {
    s.material += base;
    scene.shapes.push_back(std::move(s));
  }
  // KHR_lights_punctual: intensity in cd (point, spot) or lx (directional), colour the spectral
  // shape (camsim's RGB partition of unity): watts by that shape's luminous efficacy.
  for (const GltfLight& g : asset.lights) {
    LightDesc d;
    d.name = g.name;
    d.spectrum = rgbSpectrum(g.colour);
    const double K = luminousEfficacy_lmPerW(d.spectrum, st.ctx.minNm, st.ctx.maxNm);
    if (!(K > 0.0)) f.fail(fmt::format("light '{}': its colour has no luminous efficacy over the range", g.name));
    d.position_m = g.position_m;
    d.direction = g.direction;
    switch (g.type) {
      case GltfLight::Type::Point:
        d.type = LightDesc::Type::Point;
        d.intensity_W_per_sr = g.intensity / K;
        break;
      case GltfLight::Type::Spot:
        d.type = LightDesc::Type::Spot;
        d.intensity_W_per_sr = g.intensity / K;
        d.innerAngle_rad = g.innerCone_rad;
        d.outerAngle_rad = g.outerCone_rad;
        break;
      case GltfLight::Type::Directional:
        d.type = LightDesc::Type::Directional;
        d.irradiance_W_per_m2 = g.intensity / K;
        break;
    }
    scene.lights.push_back(std::move(d));
  }
  oj["imported"] = {{"meshes", asset.meshes},
                    {"triangles", asset.triangles},
                    {"shapes", asset.shapes.size()},
                    {"materials", asset.materials.size()},
                    {"lights", asset.lights.size()},
                    {"cameras", asset.cameras.size()}};
}

}  // namespace

void parseObjectsSection(const CNode& n, json& out, SceneDesc& scene, ParseState& st) {
  out = json::array();
  if (!n.present() || n.y.IsNull()) return;
  if (!n.y.IsSequence()) n.fail("expected a list of objects");
  for (size_t i = 0; i < n.y.size(); ++i) {
    const CNode o = childOf(n, std::to_string(i), n.y[i]);
    json& oj = out.emplace_back(json::object());
    MapReader r(o, oj);
    if (o.y.IsMap() && o.y["gltf"].IsDefined()) {
      importGltf(r, o, oj, i, scene, st);
      r.finish();
      continue;
    }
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
