// glTF 2.0 import on files the tests write themselves: one triangle placed by its node, glTF's
// +Y up turned to +Z and the config's transform; a textured quad whose texels land where glTF's
// top-left texture origin puts them, scaled by its base colour factor; a forest of 10⁴ copies of
// one mesh whose memory stays near one copy's; KHR_lights_punctual lights against the inverse-
// square law (point, spot on its axis) and a directional light's illuminance; and malformed files
// and missing buffers as errors naming the file and the JSON pointer.
#include <gtest/gtest.h>
#include <unistd.h>

#include <cmath>
#include <cstring>
#include <fstream>
#include <nlohmann/json.hpp>
#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>
#include <string>

#include "scene/geometry.h"
#include "scene/texture.h"
#include "test_util.h"

namespace camsim {
namespace {

using nlohmann::json;

// A glTF document under construction: one binary buffer (written beside it as <name>.bin),
// accessors appended to it.
struct Doc {
  json j = {{"asset", {{"version", "2.0"}}}, {"buffers", json::array()}, {"bufferViews", json::array()},
            {"accessors", json::array()}, {"meshes", json::array()}, {"nodes", json::array()},
            {"scenes", json::array({{{"nodes", json::array()}}})}, {"scene", 0}};
  std::string bin;
  int accessor(const void* data, size_t bytes, int componentType, size_t count, const char* type) {
    while (bin.size() % 4) bin.push_back('\0');
    const size_t offset = bin.size();
    bin.append(static_cast<const char*>(data), bytes);
    j["bufferViews"].push_back({{"buffer", 0}, {"byteOffset", offset}, {"byteLength", bytes}});
    j["accessors"].push_back({{"bufferView", j["bufferViews"].size() - 1}, {"componentType", componentType}, {"count", count}, {"type", type}});
    if (std::string(type) == "VEC3" && componentType == 5126) {
      // POSITION accessors need their bounds.
      const float* f = static_cast<const float*>(data);
      std::vector<float> lo(3, 1e30f), hi(3, -1e30f);
      for (size_t i = 0; i < count; ++i)
        for (int c = 0; c < 3; ++c) lo[c] = std::min(lo[c], f[3 * i + c]), hi[c] = std::max(hi[c], f[3 * i + c]);
      j["accessors"].back()["min"] = lo;
      j["accessors"].back()["max"] = hi;
    }
    return static_cast<int>(j["accessors"].size() - 1);
  }
  // A mesh of one primitive; returns its index.
  int mesh(const std::vector<float>& P, const std::vector<uint32_t>& I, const std::vector<float>& uv = {}, int material = -1) {
    json prim = {{"attributes", {{"POSITION", accessor(P.data(), P.size() * 4, 5126, P.size() / 3, "VEC3")}}},
                 {"indices", accessor(I.data(), I.size() * 4, 5125, I.size(), "SCALAR")}};
    if (!uv.empty()) prim["attributes"]["TEXCOORD_0"] = accessor(uv.data(), uv.size() * 4, 5126, uv.size() / 2, "VEC2");
    if (material >= 0) prim["material"] = material;
    j["meshes"].push_back({{"primitives", json::array({prim})}});
    return static_cast<int>(j["meshes"].size() - 1);
  }
  int node(json n, bool root = true) {
    j["nodes"].push_back(std::move(n));
    const int i = static_cast<int>(j["nodes"].size() - 1);
    if (root) j["scenes"][0]["nodes"].push_back(i);
    return i;
  }
  std::string write(const std::filesystem::path& dir, const std::string& name) {
    if (!bin.empty()) {
      j["buffers"] = json::array({{{"uri", name + ".bin"}, {"byteLength", bin.size()}}});
      std::ofstream(dir / (name + ".bin"), std::ios::binary) << bin;
    }
    const std::string path = (dir / (name + ".gltf")).string();
    std::ofstream(path) << j.dump();
    return path;
  }
};

// The process's resident memory (bytes), from /proc/self/statm.
double residentBytes() {
  std::ifstream f("/proc/self/statm");
  double pages = 0, resident = 0;
  f >> pages >> resident;
  return resident * static_cast<double>(sysconf(_SC_PAGESIZE));
}

// A 200 mm pinhole 1 m above the origin looking down (32 × 32 px of 10 µm: ±1.6 mm there).
std::string narrowDown(int bands = 0) {
  return std::string(R"(
camera: {model: pinhole, position_m: [0, 0, 1], look_at_m: [0, 0, 0], up: [0, 1, 0], focal_length_mm: 200}
sensor: {enabled: false, resolution_px: [32, 32], pixel_pitch_um: 10}
render: {spp: 1, max_bounces: 0)") + (bands ? ", bands: " + std::to_string(bands) : "") + "}\n";
}

}  // namespace

TEST(Gltf, OneTrianglePlacedByItsNodeUpAxisAndTransform) {
  // A triangle in glTF's ground plane (y = 0, +Y up) under a node translated 0.2 along its +Y:
  // camsim turns +Y up to +Z ((x, y, z) → (x, −z, y)) and then applies the config's translation
  // of 0.3 along z: the triangle lies at z = 0.5, its glTF vertex (0, 0, −1) at camsim (0, 1, 0.5).
  const auto dir = test::tempDir("gltf", "triangle");
  Doc d;
  const int m = d.mesh({-1, 0, 1, 1, 0, 1, 0, 0, -1}, {0, 1, 2}, {0, 0, 1, 0, 0.5f, 1});
  d.node({{"mesh", m}, {"translation", {0, 0.2, 0}}});
  const std::string file = d.write(dir, "tri");
  const test::Built b = test::build(narrowDown() + "objects: [{gltf: " + file + ", name: t, transform: {translate_m: [0, 0, 0.3]}}]\n"
                                    "lights: [{type: environment, radiance_W_per_sr_m2: 1}]\n");
  ASSERT_EQ(b.scene->objectCount(), 1u);
  EXPECT_EQ(b.scene->objectName(0), "t/node0");
  SurfaceHit hit;
  ASSERT_TRUE(b.scene->intersect({0.0, 0.99, 5.0}, {0, 0, -1}, 1e9, hit));
  EXPECT_NEAR(hit.p.z, 0.5, 1e-6);
  EXPECT_NEAR(std::abs(hit.ng.z), 1.0, 1e-9);
  // Near the apex: glTF's texture coordinate (0.5, 1) there, camsim's v = 1 − 1 = 0.
  EXPECT_NEAR(hit.tc.uv01.x, 0.5, 1e-2);
  EXPECT_NEAR(hit.tc.uv01.y, 0.0, 1e-2);
  // The apex itself lies at camsim (0, 1, 0.5): a ray just past it misses.
  EXPECT_FALSE(b.scene->intersect({0.0, 1.01, 5.0}, {0, 0, -1}, 1e9, hit));
  EXPECT_TRUE(b.scene->intersect({0.0, -0.99, 5.0}, {0, 0, -1}, 1e9, hit));
  EXPECT_FALSE(b.scene->intersect({0.0, -1.01, 5.0}, {0, 0, -1}, 1e9, hit));
}

TEST(Gltf, ATexturedQuadsTexelsLandWhereGltfsTopLeftOriginPutsThem) {
  // A 2 × 2 PNG (top row red, green; bottom row blue, white) on a unit quad whose glTF texture
  // coordinates run (0, 0) at the image's top left. The quad lies in glTF's xy plane (facing +z),
  // camsim's xz plane: its top left corner (x −½, glTF y +½) is camsim's (−½, 0, ½). Each quarter
  // reads its texel (sRGB 255 → linear 1), times the base colour factor (0.5, 1, 1), lifted to a
  // spectrum by camsim's RGB basis.
  const auto dir = test::tempDir("gltf", "quad");
  cv::Mat img(2, 2, CV_8UC3);
  img.at<cv::Vec3b>(0, 0) = {0, 0, 255};      // red (BGR)
  img.at<cv::Vec3b>(0, 1) = {0, 255, 0};      // green
  img.at<cv::Vec3b>(1, 0) = {255, 0, 0};      // blue
  img.at<cv::Vec3b>(1, 1) = {255, 255, 255};  // white
  cv::imwrite((dir / "quad.png").string(), img);
  Doc d;
  d.j["images"] = json::array({{{"uri", "quad.png"}}});
  d.j["textures"] = json::array({{{"source", 0}}});
  d.j["materials"] = json::array({{{"name", "paint"},
                                    {"pbrMetallicRoughness",
                                     {{"baseColorTexture", {{"index", 0}}}, {"baseColorFactor", {0.5, 1, 1, 1}}, {"metallicFactor", 0}}}}});
  const int m = d.mesh({-0.5f, -0.5f, 0, 0.5f, -0.5f, 0, 0.5f, 0.5f, 0, -0.5f, 0.5f, 0}, {0, 1, 2, 0, 2, 3}, {0, 1, 1, 1, 1, 0, 0, 0}, 0);
  d.node({{"mesh", m}});
  const std::string file = d.write(dir, "quad");
  const test::Built b = test::build(narrowDown(8) + "objects: [{gltf: " + file + "}]\n"
                                    "lights: [{type: environment, radiance_W_per_sr_m2: 1}]\n");
  BandValues R, G, B;
  rgbBasis(b.grid, R, G, B);
  struct Q {
    double x, z;
    glm::dvec3 rgb;
  };
  const Q quarters[] = {{-0.25, 0.25, {1, 0, 0}}, {0.25, 0.25, {0, 1, 0}}, {-0.25, -0.25, {0, 0, 1}}, {0.25, -0.25, {1, 1, 1}}};
  for (const Q& q : quarters) {
    SurfaceHit hit;
    ASSERT_TRUE(b.scene->intersect({q.x, -3.0, q.z}, {0, 1, 0}, 1e9, hit));
    ASSERT_GE(hit.material, 0);
    const BandValues kd = b.scene->materials()[hit.material].albedo(hit.tc);
    for (int k = 0; k < kd.n; ++k)
      EXPECT_NEAR(kd[k], 0.5 * q.rgb.x * R[k] + q.rgb.y * G[k] + q.rgb.z * B[k], 1e-5) << "quarter at " << q.x << ", " << q.z << " band " << k;
  }
  EXPECT_EQ(b.scene->materials()[0].name(), "object0/paint");
}

TEST(Gltf, AForestOfTenThousandCopiesCostsAboutOneCopy) {
  // One mesh of 20 000 triangles (a 100 × 100 grid of quads, 10 201 vertices) used by 10⁴ nodes
  // on a 100 × 100 lattice. Flattened, the copies would hold 10⁴ × (10 201 vertices × 32 bytes +
  // 20 000 triangles × 12 bytes) = 5.7 GB before Embree's BVH; instanced, the mesh is stored
  // once and each copy is an Embree instance and one object record. Asserted: the scene grows
  // resident memory by less than 2 % of the flattened copies' bytes (a copy's worth is 0.01 %),
  // one shared mesh serves all 10⁴ objects, and a ray finds a tree where the lattice puts one.
  const auto dir = test::tempDir("gltf", "forest");
  std::vector<float> P;
  std::vector<uint32_t> I;
  const int n = 100;
  for (int y = 0; y <= n; ++y)
    for (int x = 0; x <= n; ++x) P.insert(P.end(), {0.5f * x / n - 0.25f, 0.5f * y / n, 0.001f * std::sin(0.3f * x)});
  for (int y = 0; y < n; ++y)
    for (int x = 0; x < n; ++x) {
      const uint32_t a = y * (n + 1) + x, b = a + 1, c = a + n + 1, e = c + 1;
      I.insert(I.end(), {a, b, e, a, e, c});
    }
  Doc d;
  const int m = d.mesh(P, I);
  for (int i = 0; i < 10000; ++i) d.node({{"mesh", m}, {"translation", {(i % 100) * 2.0, 0.0, -(i / 100) * 2.0}}});
  const std::string file = d.write(dir, "forest");
  const double copyBytes = 10201.0 * 32.0 + 20000.0 * 12.0;
  const double before = residentBytes();
  const test::Built b = test::build(narrowDown() + "objects: [{gltf: " + file + ", name: forest}]\n"
                                    "lights: [{type: environment, radiance_W_per_sr_m2: 1}]\n");
  const double grown = residentBytes() - before;
  std::printf("forest of 10^4 instances: resident memory grew %.1f MB; flattened copies would hold %.0f MB (one copy %.2f MB)\n",
              grown / 1e6, 1e4 * copyBytes / 1e6, copyBytes / 1e6);
  EXPECT_EQ(b.scene->objectCount(), 10000u);
  EXPECT_EQ(b.scene->instancedObjects(), 10000u);
  EXPECT_EQ(b.scene->sharedMeshes(), 1u);
  EXPECT_LT(grown, 0.02 * 1e4 * copyBytes);
  // Tree (37, 41): translated (74, 0, −82) in glTF, camsim (74, 82, 0); its sheet spans x ±0.25
  // and glTF y 0–0.5 (camsim z), at camsim y = 82 − 0.001·sin(…) (glTF z → camsim −y): the first
  // a ray from y = 80 along +y meets.
  SurfaceHit hit;
  ASSERT_TRUE(b.scene->intersect({74.0, 80.0, 0.25}, {0, 1, 0}, 1e9, hit));
  EXPECT_EQ(b.scene->objectName(hit.object), "forest/node" + std::to_string(41 * 100 + 37));
  EXPECT_NEAR(hit.p.y, 82.0, 0.0011);
  EXPECT_NEAR(std::abs(hit.ng.y), 1.0, 0.01);
}

namespace {

// The luminous efficacy of a flat spectrum over the reference range 380–730 nm (lm/W):
// 683·∫V(λ)dλ/(730 − 380), V being CIE 1931's photopic curve (as core/spectrum.h tabulates it),
// by the midpoint rule at 0.1 nm.
double flatEfficacy() {
  double v = 0.0;
  for (double nm = 380.05; nm < 730.0; nm += 0.1) v += cieY(nm) * 0.1;
  return 683.0 * v / 350.0;
}

}  // namespace

TEST(Gltf, PunctualLightsFollowTheInverseSquareLaw) {
  // A white light of I cd (glTF's point and spot unit) 2 m above a Lambert plane of ρ = 0.8
  // (camsim's own rectangle, beside the glTF file's light): on the point below it E = I/(K·d²) W/m²
  // with K the white spectrum's luminous efficacy, so the plane's radiance is ρE/π. A directional
  // light of E lx gives E/K W/m². Each frame against an emitter of that radiance filling the same
  // view: ratio 1 (deterministic: one delta light, no bounces; the view spans ±1.5 mm at 1 m, so
  // the distance and the cosine vary by < 10⁻⁶). A spot seen on its axis is a point light.
  const auto dir = test::tempDir("gltf", "lights");
  const double K = flatEfficacy();
  struct Case {
    const char* type;
    double intensity, want_W_per_m2;
  };
  const Case cases[] = {{"point", 1000.0, 1000.0 / (K * 4.0)}, {"spot", 500.0, 500.0 / (K * 4.0)}, {"directional", 2000.0, 2000.0 / K}};
  for (const Case& c : cases) {
    Doc d;
    json light = {{"type", c.type}, {"intensity", c.intensity}, {"color", {1, 1, 1}}};
    if (std::string(c.type) == "spot") light["spot"] = {{"innerConeAngle", 0.3}, {"outerConeAngle", 0.6}};
    d.j["extensionsUsed"] = json::array({"KHR_lights_punctual"});
    d.j["extensions"] = {{"KHR_lights_punctual", {{"lights", json::array({light})}}}};
    // The light 2 m up (glTF +Y), shining down: its −z turned to glTF −Y by −90° about x.
    const double s = std::sqrt(0.5);
    d.node({{"translation", {0, 2, 0}}, {"rotation", {-s, 0, 0, s}}, {"extensions", {{"KHR_lights_punctual", {{"light", 0}}}}}});
    const std::string file = d.write(dir, c.type);
    const std::string plane = "  - {shape: rectangle, size_m: [1, 1], material: m}\n";
    const test::Built lit = test::build(narrowDown() + "materials: {m: {type: lambert, albedo: 0.8}}\nobjects:\n  - {gltf: " + file + "}\n" + plane);
    ASSERT_EQ(lit.scene->lights().size(), 1u) << c.type;
    const double L = 0.8 / kPi * c.want_W_per_m2;
    const test::Built ref = test::build(narrowDown() + "materials: {m: {type: emissive, radiance_W_per_sr_m2: " + std::to_string(L) +
                                        "}}\nobjects:\n" + plane);
    const double got = test::bandStats(test::render(lit, 2)).mean[0], want = test::bandStats(test::render(ref, 2)).mean[0];
    std::printf("glTF %s light: %.6g against the inverse-square %.6g (ratio %.6f)\n", c.type, got, want, got / want);
    EXPECT_NEAR(got / want, 1.0, 1e-4) << c.type;
  }
}

TEST(Gltf, APerspectiveCameraBecomesTheConfigsPinhole) {
  // A camera node 5 m along glTF's +z from the origin, turned 30° about its +Y (to look at the
  // origin's left), its yfov 0.5 rad. glTF cameras look along their −z with +y up: in camsim's
  // +Z-up world the camera sits at (0, −5, 0) turned 30° about +z. Its field of view spans the
  // image's height: fy = (h/2)/tan(yfov/2) pixels (glTF 2.0 §3.10.3's projection matrix), the
  // focal length (h·pitch/2)/tan(yfov/2).
  const auto dir = test::tempDir("gltf", "camera");
  Doc d;
  d.j["cameras"] = json::array({{{"type", "perspective"}, {"name", "hero"}, {"perspective", {{"yfov", 0.5}, {"znear", 0.01}}}}});
  const double h = 15.0 * kPi / 180.0;  // half of 30°
  d.node({{"camera", 0}, {"translation", {0, 0, 5}}, {"rotation", {0, std::sin(h), 0, std::cos(h)}}});
  const std::string file = d.write(dir, "cam");
  const std::string yaml = "sensor: {enabled: false, resolution_px: [64, 48], pixel_pitch_um: 5}\n"
                           "objects: [{gltf: " + file + ", camera: hero}, {shape: sphere, radius_m: 0.5, material: m}]\n"
                           "materials: {m: {type: lambert}}\nlights: [{type: environment, radiance_W_per_sr_m2: 1}]\n";
  const test::Built b = test::build(yaml);
  const CameraDesc& c = b.cfg.camera;
  EXPECT_NEAR(c.position_m.x, 0.0, 1e-12);
  EXPECT_NEAR(c.position_m.y, -5.0, 1e-12);
  EXPECT_NEAR(c.position_m.z, 0.0, 1e-12);
  // −z turned 30° about +Y in glTF is (−sin 30°, 0, −cos 30°): camsim (−sin 30°, cos 30°, 0).
  const glm::dvec3 view = glm::normalize(c.lookAt_m - c.position_m);
  EXPECT_NEAR(view.x, -0.5, 1e-12);
  EXPECT_NEAR(view.y, std::sqrt(3.0) / 2.0, 1e-12);
  EXPECT_NEAR(view.z, 0.0, 1e-12);
  EXPECT_NEAR(c.up.z, 1.0, 1e-12);
  EXPECT_NEAR(c.focalLength_m, 0.5 * 48 * 5e-6 / std::tan(0.25), 1e-15);
  EXPECT_NEAR(b.camera->intrinsics().fy, 24.0 / std::tan(0.25), 1e-9);
  EXPECT_EQ((*b.cfg.resolved)["camera"]["from_gltf"], "objects.0: " + file + ": camera hero");
  // The camera's pose is the asset's: giving it too is an error, as is a camera the asset lacks.
  EXPECT_NE(test::configError(yaml + "camera: {position_m: [0, 0, 1]}").find("the camera comes from objects.0"), std::string::npos);
  std::string other = yaml;
  other.replace(other.find("camera: hero"), 12, "camera: nobody");
  EXPECT_NE(test::configError(other).find("objects.0.camera: the asset has no camera 'nobody' (it has hero)"), std::string::npos);
}

TEST(Gltf, BadFilesAreErrorsNamingTheFileAndTheJsonPointer) {
  const auto dir = test::tempDir("gltf", "bad");
  auto write = [&](const std::string& name, const std::string& text) {
    const std::string p = (dir / name).string();
    std::ofstream(p) << text;
    return p;
  };
  Doc good;
  good.node({{"mesh", good.mesh({0, 0, 0, 1, 0, 0, 0, 1, 0}, {0, 1, 2})}});
  const std::string goodFile = good.write(dir, "good");
  json missingBuffer = good.j;
  missingBuffer["buffers"][0]["uri"] = "nowhere.bin";
  json badAccessor = good.j;
  badAccessor["meshes"][0]["primitives"][0]["attributes"]["POSITION"] = 7;
  json badIndex = good.j;
  badIndex["accessors"][1]["count"] = 40;  // past its buffer view
  json cycle = good.j;
  cycle["nodes"].push_back({{"children", {2}}});
  cycle["nodes"].push_back({{"children", {1}}});
  cycle["scenes"][0]["nodes"].push_back(1);
  json texCoord = good.j;
  texCoord["images"] = json::array({{{"uri", "good.bin"}}});
  texCoord["textures"] = json::array({{{"source", 0}}});
  texCoord["materials"] = json::array({{{"pbrMetallicRoughness", {{"baseColorTexture", {{"index", 0}, {"texCoord", 1}}}}}}});
  struct Case {
    std::string file, message;
  };
  const Case cases[] = {
      {write("junk.gltf", "{ not json"), "junk.gltf: "},
      {write("missing.gltf", missingBuffer.dump()), "/buffers/0"},
      {write("accessor.gltf", badAccessor.dump()), "/meshes/0/primitives/0/attributes/POSITION: accessor 7 does not exist"},
      {write("index.gltf", badIndex.dump()), "/accessors/1: 40 elements"},
      {write("cycle.gltf", cycle.dump()), "the hierarchy is not a tree"},
      {write("texcoord.gltf", texCoord.dump()), "/materials/0/pbrMetallicRoughness/baseColorTexture/texCoord: "},
      {(dir / "absent.gltf").string(), "absent.gltf"},
  };
  for (const Case& c : cases) {
    const std::string e = test::configError("objects: [{gltf: " + c.file + "}]");
    EXPECT_EQ(e.rfind("test.yaml:1:", 0), 0u) << e;
    EXPECT_NE(e.find("objects.0.gltf: "), std::string::npos) << e;
    EXPECT_NE(e.find(c.message), std::string::npos) << c.file << "\n -> " << e;
  }
  EXPECT_NE(test::configError("objects: [{gltf: " + goodFile + ", material: m}]").find("takes gltf, name, transform and camera only"),
            std::string::npos);
  EXPECT_EQ(test::configError("objects: [{gltf: " + goodFile + "}]"), "(no error)");
}

}  // namespace camsim
