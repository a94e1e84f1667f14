// Meshes, image textures and the written outputs: OBJ geometry renders like the analytic
// shape it describes, image texels become reflectances, and irradiance.exr / metadata.json
// hold what README promises.
#include <gtest/gtest.h>
#include <fmt/format.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <opencv2/calib3d.hpp>
#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>

#include "scene/geometry.h"
#include "core/photometry.h"
#include "scene/texture.h"
#include "sim/exr_io.h"
#include "render/memory_model.h"
#include "sim/pipeline.h"
#include "test_util.h"

namespace camsim {
namespace {

namespace fs = std::filesystem;

fs::path tempDir(const std::string& name) { return test::tempDir("out", name); }

void writeText(const fs::path& p, const std::string& s) {
  std::ofstream f(p);
  f << s;
}

}  // namespace

TEST(Mesh, ObjQuadRendersLikeTheAnalyticPlane) {
  // A 4×4 m quad as two OBJ triangles (with and without vertex normals), lifted 0.1 m by its
  // transform, under a point light: L = ρ/π·I·cosθ/r² exactly as for a rectangle.
  const fs::path d = tempDir("mesh");
  writeText(d / "quad.obj", "v -2 -2 0\nv 2 -2 0\nv 2 2 0\nv -2 2 0\nf 1 2 3\nf 1 3 4\n");
  writeText(d / "quad_n.obj", "v -2 -2 0\nv 2 -2 0\nv 2 2 0\nv -2 2 0\nvn 0 0 1\nf 1//1 2//1 3//1\nf 1//1 3//1 4//1\n");
  for (const char* file : {"quad.obj", "quad_n.obj"}) {
    const std::string yaml = fmt::format(R"(
materials: {{m: {{type: lambert, albedo: 0.4}}}}
objects: [{{shape: mesh, file: {}, material: m, transform: {{translate_m: [0, 0, 0.1]}}}}]
lights: [{{type: point, position_m: [0, 0, 1.1], intensity_W_per_sr: 3}}]
)", (d / file).string());
    const test::Built b = test::build(yaml);
    const PathIntegrator integ(*b.scene, {0, 3});
    RayCounts c;
    for (double x : {0.0, 0.5, 1.5}) {
      const glm::dvec3 q(x, 0.3, 0.1), eye = q + glm::dvec3(0.01, 0.02, 0.05);
      Sampler s(1, 2, 3);
      const double L = integ.radiance(eye, glm::normalize(q - eye), s, c)[0];
      const double r2 = x * x + 0.09 + 1.0;
      EXPECT_NEAR(L, 0.4 / kPi * 3.0 / r2 / std::sqrt(r2), 1e-5) << file << " x " << x;
    }
  }
}

TEST(Mesh, MalformedObjIsAUserError) {
  const fs::path d = tempDir("badmesh");
  writeText(d / "bad.obj", "v 0 0 0\nf 1 2 3\n");
  const Config cfg = test::configFrom(fmt::format(R"(
materials: {{m: {{type: lambert}}}}
objects: [{{shape: mesh, file: {}, material: m}}]
)", (d / "bad.obj").string()));
  RunOptions opts;
  opts.outDir = (d / "out").string();
  EXPECT_THROW(runRender(cfg, opts), ConfigError);
  EXPECT_FALSE(fs::exists(d / "out"));
}

TEST(ImageTexture, TexelsBecomeLinearReflectances) {
  // sRGB 128 decodes to 0.2158605 (IEC 61966-2-1); white stays a flat 1; red lands in the long
  // wavelengths only.
  const fs::path d = tempDir("tex");
  cv::Mat img(1, 3, CV_8UC3);
  img.at<cv::Vec3b>(0, 0) = {128, 128, 128};
  img.at<cv::Vec3b>(0, 1) = {255, 255, 255};
  img.at<cv::Vec3b>(0, 2) = {0, 0, 255};  // BGR: red
  ASSERT_TRUE(cv::imwrite((d / "t.png").string(), img));
  TextureDesc td;
  td.kind = TextureDesc::Kind::Image;
  td.imagePath = (d / "t.png").string();
  const WavelengthGrid g(380.0, 730.0, 16);
  const Texture t(td, g);
  auto at = [&](double u) { return t.eval({{u, 0.5}, {0, 0}}); };
  const BandValues grey = at(1.0 / 6), white = at(0.5), red = at(5.0 / 6);
  for (int b = 0; b < 16; ++b) {
    EXPECT_NEAR(grey[b], 0.2158605, 1e-5);
    EXPECT_NEAR(white[b], 1.0, 1e-5);
  }
  EXPECT_LT(red[0], 0.01);   // 380–402 nm
  EXPECT_GT(red[15], 0.99);  // 708–730 nm
  // Through the config, with a file relative to the config's folder.
  writeText(d / "scene.yaml", "materials: {m: {type: lambert, albedo: {image: {file: t.png}}}}\n");
  const Config cfg = loadConfigFile((d / "scene.yaml").string(), {});
  EXPECT_EQ(cfg.scene.materials[0].albedo.kind, TextureDesc::Kind::Image);
}

TEST(Photometry, AreaLightLuminanceConverts) {
  const Config c = test::configFrom(R"(
lights: [{type: rectangle, size_m: [1, 1], spectrum: {monochromatic_nm: 555}, luminance_cd_per_m2: 683}]
)");
  EXPECT_NEAR(c.scene.lights[0].radiance_W_per_sr_m2, 1.0, 1e-9);
}

TEST(Outputs, ExrAndMetadataHoldWhatReadmePromises) {
  const fs::path d = tempDir("run");
  Config cfg = test::configFrom(R"(
render: {spp: 4, wavelength_max_nm: 730}
camera: {position_m: [0, -2, 1], look_at_m: [0, 0, 0]}
sensor: {resolution_px: [24, 16], pixel_pitch_um: 40}
materials: {m: {type: lambert, albedo: {tabulated: [[380, 0.2], [730, 0.8]]}}}
objects: [{shape: sphere, radius_m: 0.1, material: m}]
lights:
  - {type: point, position_m: [1, -1, 2], power_W: 10, spectrum: {cie: A}}
  - {type: environment, radiance_W_per_sr_m2: 0.1}
)");
  RunOptions opts;
  opts.outDir = (d / "out").string();
  opts.threads = 2;
  runRender(cfg, opts);
  const ExrChannels exr = readExr((d / "out" / "irradiance.exr").string());
  EXPECT_EQ(exr.width, 24);
  EXPECT_EQ(exr.height, 16);
  for (const char* ch : {"E.b00", "E.b15", "Y", "var.E", "depth.Z", "N.X", "N.Y", "N.Z", "id.object", "id.material"})
    EXPECT_EQ(exr.channels.count(ch), 1u) << ch;
  EXPECT_EQ(exr.channels.count("E.b16"), 0u);
  // Y = Σ 683·V̄_b·E_b (lx).
  const BandValues w = photopicWeights(WavelengthGrid(380.0, 730.0, 16));
  const size_t centre = 8 * 24 + 12;
  double y = 0.0;
  for (int b = 0; b < 16; ++b) y += w[b] * exr.channels.at(fmt::format("E.b{:02d}", b))[centre];
  EXPECT_NEAR(exr.channels.at("Y")[centre], y, 1e-5 * y);
  EXPECT_GT(y, 0.0);
  EXPECT_EQ(exr.channels.at("id.object")[centre], 1.0f);
  EXPECT_TRUE(std::isinf(exr.channels.at("depth.Z")[0]));  // a corner sees the sky

  std::ifstream mf(d / "out" / "metadata.json");
  const nlohmann::json m = nlohmann::json::parse(mf);
  EXPECT_EQ(m["wavelength_grid"]["bands"], 16);
  EXPECT_EQ(m["sampling"]["spp"], 4);
  EXPECT_EQ(m["resolved_config"]["render"]["spp"], 4);
  EXPECT_EQ(m["resolved_config"]["camera"]["f_number"], 2.8);  // a default, resolved
  EXPECT_NEAR(m["intrinsics"]["fx"].get<double>(), 8e-3 / 40e-6, 1e-9);
  EXPECT_EQ(m["intrinsics"]["cx"], 11.5);
  std::vector<std::string> stages;
  for (const auto& s : m["stages"]) stages.push_back(s["stage"]);
  EXPECT_EQ(stages, (std::vector<std::string>{"config", "scene_build", "render", "write_exr", "sensor_setup",
                                               "sensor_expose", "write_raw", "preview"}));
  const auto& r = m["rays"];
  EXPECT_EQ(r["camera"].get<uint64_t>(), 24u * 16u * 4u);
  EXPECT_EQ(r["total"].get<uint64_t>(), r["camera"].get<uint64_t>() + r["shadow"].get<uint64_t>() +
                                            r["bounce"].get<uint64_t>() + r["aov"].get<uint64_t>());
  const double rse = m["error"]["mean_relative_std_error"];
  EXPECT_GT(rse, 0.0);
  EXPECT_LT(rse, 1.0);
  EXPECT_TRUE(fs::exists(d / "out" / "preview.png"));
}

TEST(Outputs, IdsTableNamesTheObjectAndMaterialEachPixelSees) {
  // Materials in non-alphabetical file order ("zinc" before "alpha"), so a table sorted by name
  // would swap them. The camera looks down at a sphere on a floor, an area light above out of
  // view: the centre pixel sees the sphere, a corner the floor.
  const fs::path d = tempDir("ids");
  Config cfg = test::configFrom(R"(
render: {spp: 1}
camera: {position_m: [0, 0, 3], look_at_m: [0, 0, 0], up: [0, 1, 0]}
sensor: {resolution_px: [16, 12], pixel_pitch_um: 40}
materials:
  zinc: {type: lambert, albedo: 0.3}
  alpha: {type: lambert, albedo: 0.7}
objects:
  - {name: floor, shape: rectangle, size_m: [20, 20], material: alpha}
  - {name: ball, shape: sphere, radius_m: 0.05, material: zinc, transform: {translate_m: [0, 0, 0.05]}}
lights: [{name: panel, type: rectangle, size_m: [0.2, 0.2], power_W: 10, transform: {translate_m: [3, 0, 2.5]}}]
)");
  RunOptions opts;
  opts.outDir = (d / "out").string();
  runRender(cfg, opts);
  const ExrChannels exr = readExr((d / "out" / "irradiance.exr").string());
  std::ifstream mf(d / "out" / "metadata.json");
  const nlohmann::json ids = nlohmann::json::parse(mf)["ids"];
  auto objectName = [&](float id) -> std::string {
    for (const auto& o : ids["object"]) if (o["id"] == static_cast<int>(id)) return o["name"];
    return "?";
  };
  auto materialName = [&](float id) -> std::string {
    for (const auto& o : ids["material"]) if (o["id"] == static_cast<int>(id)) return o["name"];
    return "?";
  };
  const size_t centre = 6 * 16 + 8, corner = 0;
  EXPECT_EQ(objectName(exr.channels.at("id.object")[centre]), "ball");
  EXPECT_EQ(materialName(exr.channels.at("id.material")[centre]), "zinc");
  EXPECT_EQ(objectName(exr.channels.at("id.object")[corner]), "floor");
  EXPECT_EQ(materialName(exr.channels.at("id.material")[corner]), "alpha");
  EXPECT_EQ(ids["none"], 0);
  // Every object is listed, the light's geometry as an area light without a material.
  ASSERT_EQ(ids["object"].size(), 3u);
  EXPECT_EQ(ids["object"][2]["name"], "panel");
  EXPECT_EQ(ids["object"][2]["kind"], "area light");
  EXPECT_FALSE(ids["object"][2].contains("material_id"));
  EXPECT_EQ(ids["object"][1]["material_id"], ids["material"][0]["id"]);  // ball → zinc, first in the file
}

TEST(Outputs, SwitchedOffOutputsAreNotComputed) {
  const fs::path d = tempDir("off");
  const Config cfg = test::configFrom(R"(
render: {spp: 1}
sensor: {resolution_px: [8, 8]}
lights: [{type: environment, radiance_W_per_sr_m2: 1}]
output: {irradiance_exr: false, preview_png: false}
)");
  RunOptions opts;
  opts.outDir = (d / "out").string();
  runRender(cfg, opts);
  EXPECT_FALSE(fs::exists(d / "out" / "irradiance.exr"));
  EXPECT_FALSE(fs::exists(d / "out" / "preview.png"));
  std::ifstream mf(d / "out" / "metadata.json");
  const nlohmann::json m = nlohmann::json::parse(mf);
  for (const auto& s : m["stages"]) {
    EXPECT_NE(s["stage"], "write_exr");
    EXPECT_NE(s["stage"], "preview");
  }
}

}  // namespace camsim

namespace camsim {

TEST(Targets, SlantedEdgeAndSiemensStarFollowTheirGeometry) {
  const Config c = test::configFrom(R"(
materials:
  edge: {type: lambert, albedo: {slanted_edge: {a: 0.1, b: 0.7, angle_deg: 5}}}
  star: {type: lambert, albedo: {siemens_star: {a: 0.1, b: 0.7, spokes: 12}}}
)");
  const WavelengthGrid g;
  const Texture edge(c.scene.materials[0].albedo, g), star(c.scene.materials[1].albedo, g);
  auto at = [](const Texture& t, double u, double v) { return t.eval({{u, v}, {0, 0}})[0]; };
  // The edge passes the centre tilted 5° from the v axis: at v = 0.5 ± 0.4 it sits at
  // u = 0.5 ± 0.4·tan 5°.
  const double shift = 0.4 * std::tan(5.0 * kPi / 180.0);
  EXPECT_NEAR(at(edge, 0.5 + shift - 0.005, 0.9), 0.1, 1e-6);
  EXPECT_NEAR(at(edge, 0.5 + shift + 0.005, 0.9), 0.7, 1e-6);
  EXPECT_NEAR(at(edge, 0.5 - shift - 0.005, 0.1), 0.1, 1e-6);
  EXPECT_NEAR(at(edge, 0.5 - shift + 0.005, 0.1), 0.7, 1e-6);
  // Around a circle of radius 0.3 the star alternates 2·12 times; outside the circle it is `b`.
  int transitions = 0;
  float prev = at(star, 0.8, 0.5);
  for (int i = 1; i <= 3600; ++i) {
    const double a = 2 * kPi * i / 3600.0;
    const float v = at(star, 0.5 + 0.3 * std::cos(a), 0.5 + 0.3 * std::sin(a));
    transitions += v != prev;
    prev = v;
  }
  EXPECT_EQ(transitions, 24);
  EXPECT_NEAR(at(star, 0.02, 0.02), 0.7, 1e-6);
}

}  // namespace camsim

#include "core/colour_chart.h"
#include "core/spectrum.h"

namespace camsim {

TEST(Targets, ColourChartPatchesHaveTheirPublishedColours) {
  // Under D65, each patch's reflectance (Ohta 1997) converted to sRGB must land near the chart's
  // published sRGB values (X-Rite / BabelColor, D65): a check on the transcribed spectra and
  // the layout (the chart rendered through a camera is the next test). Chart-to-chart and measurement differences allow ±20 of 255.
  const int published[24][3] = {{115, 82, 68},   {194, 150, 130}, {98, 122, 157},  {87, 108, 67},   {133, 128, 177},
                                {103, 189, 170}, {214, 126, 44},  {80, 91, 166},   {193, 90, 99},   {94, 60, 108},
                                {157, 188, 64},  {224, 163, 46},  {56, 61, 150},   {70, 148, 73},   {175, 54, 60},
                                {231, 199, 31},  {187, 86, 149},  {8, 133, 161},   {243, 243, 242}, {200, 200, 200},
                                {160, 160, 160}, {122, 122, 121}, {85, 85, 85},    {52, 52, 52}};
  auto encode = [](double v) {
    v = std::clamp(v, 0.0, 1.0);
    return 255.0 * (v <= 0.0031308 ? 12.92 * v : 1.055 * std::pow(v, 1 / 2.4) - 0.055);
  };
  for (int p = 0; p < 24; ++p) {
    const auto [X, Y, Z] = test::xyzUnderD65(test::chartPatch(p));
    const double rgb[3] = {encode(3.2406 * X - 1.5372 * Y - 0.4986 * Z), encode(-0.9689 * X + 1.8758 * Y + 0.0415 * Z),
                           encode(0.0557 * X - 0.2040 * Y + 1.0570 * Z)};
    for (int c = 0; c < 3; ++c)
      EXPECT_NEAR(rgb[c], published[p][c], 20.0) << chart::kColorCheckerOhta[p].name << " channel " << c;
  }
  // The texture lays the patches out 6 × 4 from the top left, on the surround.
  const Config cfg = test::configFrom("materials: {c: {type: lambert, albedo: {colour_chart: {surround: 0.03}}}}");
  const WavelengthGrid g(380.0, 730.0, 16);
  const Texture tex(cfg.scene.materials[0].albedo, g);
  auto at = [&](double u, double v) { return tex.eval({{u, v}, {0, 0}}); };
  const BandValues red = at((2 + 0.5) / 6, 1.0 - (2 + 0.5) / 4);     // row 3, column 3: red
  EXPECT_GT(red[15], 5 * red[3]);
  const BandValues white = at(0.5 / 6, 1.0 - 3.5 / 4);                // bottom left: white
  EXPECT_NEAR(white[8], 0.887, 0.002);
  EXPECT_NEAR(at(0.5 / 6, 0.999)[8], 0.03, 1e-6);                      // the surround
}

TEST(Targets, ARenderedColourChartThroughTheSensorAndPreviewKeepsItsColours) {
  // The ColorChecker filling the view of a long lens (cos⁴ falloff < 0.02 %), under a uniform
  // D65 sky, through a Bayer sensor with the built-in R, G, B curves and the default scene's
  // IR-cut, with its noise, demosaiced and colour-corrected into preview.png. Each patch's
  // central half (20×20 px, 400 samples of the noise) decoded from sRGB (IEC 61966-2-1) to XYZ
  // and CIE L*a*b*, the exposure normalised once on the white patch's Y, against the patch's
  // own Lab from Ohta's reflectance under D65. The bound: the mean ΔE*ab of the 3×3 matrix's
  // analytic fit (RawPreview.ColourMatrixFromTheQeCurvesReproducesTheColourChecker: 3.39 for
  // these curves, worst 9.67), plus what rendering adds (demosaicing near the patches' edges is
  // outside the measured centres; noise and 8-bit sRGB, ~0.2–0.3 ΔE): mean < 4.0 (measured 3.60),
  // each patch < 12, and the greys neutral (chroma < 3) since the white balance comes from D65.
  const fs::path d = tempDir("chart");
  const Config cfg = test::configFrom(test::kColourChartScene);
  RunOptions opts;
  opts.outDir = (d / "out").string();
  opts.threads = 2;
  runRender(cfg, opts);
  const cv::Mat img = cv::imread((d / "out" / "preview.png").string());
  ASSERT_EQ(img.cols, 240);
  auto decode = [](double v) { return v <= 0.04045 ? v / 12.92 : std::pow((v + 0.055) / 1.055, 2.4); };
  const test::ChartScore s = test::scoreColourChart([&](int x, int y) {
    const cv::Vec3b v = img.at<cv::Vec3b>(y, x);
    return std::array<double, 3>{decode(v[2] / 255.0), decode(v[1] / 255.0), decode(v[0] / 255.0)};
  });
  for (int p = 0; p < 24; ++p) {
    EXPECT_LT(s.deltaE[p], 12.0) << chart::kColorCheckerOhta[p].name;
    if (p >= 18) {
      EXPECT_LT(s.chroma[p], 3.0) << chart::kColorCheckerOhta[p].name;
    }
  }
  std::printf("[ colour  ] rendered chart: mean ΔE*ab %.2f (exposure factor %.3f)\n", s.mean, s.exposure);
  EXPECT_LT(s.mean, 4.0);
  EXPECT_NEAR(s.exposure, 1.0, 0.3);  // the exposure chosen puts white near its own level
}

TEST(Outputs, PoseInMetadataProjectsWorldPointsOntoTheRenderedObjects) {
  // Three small emissive spheres at known world points, seen off-axis through Brown–Conrady
  // distortion from a camera away from the origin. From metadata.json alone (pose.R, pose.t,
  // intrinsics.camera_matrix, intrinsics.distortion) cv::projectPoints must land on each
  // sphere's image: its irradiance-weighted centroid, within 0.1 px. (A sphere's centroid sits
  // off its centre's projection by ~f·tanθ·(r/d)² < 0.02 px here, and the rim's sampling noise
  // moves it ~0.015 px.)
  const fs::path d = tempDir("pose");
  const std::vector<cv::Point3d> world = {{0.0, 0.0, 0.3}, {0.25, 0.1, 0.45}, {-0.3, -0.05, 0.1}};
  std::string objects;
  for (const auto& w : world)
    objects += fmt::format("  - {{shape: sphere, radius_m: 0.015, material: lamp, transform: {{translate_m: [{}, {}, {}]}}}}\n",
                           w.x, w.y, w.z);
  const Config cfg = test::configFrom(R"(
render: {spp: 64}
camera: {position_m: [0.4, -2, 0.9], look_at_m: [0, 0, 0.25], up: [0, 0, 1], focal_length_mm: 4,
         distortion: {model: brown_conrady, k1: -0.12, k2: 0.02, p1: 0.001, p2: -0.0005}}
sensor: {resolution_px: [640, 480], pixel_pitch_um: 3.45, cfa: mono}
materials: {lamp: {type: emissive, radiance_W_per_sr_m2: 10}}
objects:
)" + objects);
  RunOptions opts;
  opts.outDir = (d / "out").string();
  opts.threads = 2;
  runRender(cfg, opts);
  std::ifstream mf(d / "out" / "metadata.json");
  const auto meta = nlohmann::json::parse(mf);
  cv::Mat R(3, 3, CV_64F), t(3, 1, CV_64F), K(3, 3, CV_64F), rvec;
  for (int i = 0; i < 3; ++i) {
    t.at<double>(i) = meta["pose"]["t_world_to_camera_m"][i].get<double>();
    for (int j = 0; j < 3; ++j) {
      R.at<double>(i, j) = meta["pose"]["R_world_to_camera"][i][j].get<double>();
      K.at<double>(i, j) = meta["intrinsics"]["camera_matrix"][i][j].get<double>();
      EXPECT_NEAR(meta["pose"]["world_to_camera"][i][j].get<double>(), R.at<double>(i, j), 0.0);
    }
  }
  std::vector<double> dist;
  for (const auto& k : meta["intrinsics"]["distortion"]) dist.push_back(k.get<double>());
  cv::Rodrigues(R, rvec);
  std::vector<cv::Point2d> uv;
  cv::projectPoints(world, rvec, t, K, dist, uv);
  // The camera-to-world matrix inverts the world-to-camera one, and holds the position.
  for (int i = 0; i < 3; ++i)
    EXPECT_NEAR(meta["pose"]["camera_to_world"][i][3].get<double>(), meta["pose"]["position_m"][i].get<double>(), 1e-12);
  const ExrChannels exr = readExr((d / "out" / "irradiance.exr").string());
  const std::vector<float>& Y = exr.channels.at("Y");
  // The EXR's standard worldToCamera and worldToNDC (OpenEXR: row vectors, camera x right, y up,
  // z forward; NDC (0, 0) the display window's top-left corner, (1, 1) its bottom-right) put the
  // points where the undistorted pinhole of the same K does, to float precision (10⁻³ px).
  ASSERT_EQ(exr.matrixAttributes.count("worldToCamera"), 1u);
  ASSERT_EQ(exr.matrixAttributes.count("worldToNDC"), 1u);
  std::vector<cv::Point2d> pinhole;
  cv::projectPoints(world, rvec, t, K, std::vector<double>{}, pinhole);
  for (size_t k = 0; k < world.size(); ++k) {
    const std::vector<float>& m = exr.matrixAttributes.at("worldToNDC");
    const std::vector<float>& c = exr.matrixAttributes.at("worldToCamera");
    const double p[4] = {world[k].x, world[k].y, world[k].z, 1.0};
    double q[4] = {0, 0, 0, 0}, cam[4] = {0, 0, 0, 0};
    for (int j = 0; j < 4; ++j)
      for (int i = 0; i < 4; ++i) q[j] += p[i] * m[4 * i + j], cam[j] += p[i] * c[4 * i + j];
    EXPECT_NEAR(q[0] / q[3] * exr.width - 0.5, pinhole[k].x, 1e-3) << "sphere " << k;
    EXPECT_NEAR(q[1] / q[3] * exr.height - 0.5, pinhole[k].y, 1e-3) << "sphere " << k;
    // Camera space: OpenCV's with y flipped.
    const cv::Mat Xc = R * (cv::Mat_<double>(3, 1) << world[k].x, world[k].y, world[k].z) + t;
    EXPECT_NEAR(cam[0], Xc.at<double>(0), 1e-5);
    EXPECT_NEAR(cam[1], -Xc.at<double>(1), 1e-5);
    EXPECT_NEAR(cam[2], Xc.at<double>(2), 1e-5);
  }
  for (size_t k = 0; k < world.size(); ++k) {
    double sw = 0, sx = 0, sy = 0;
    const int x0 = static_cast<int>(uv[k].x), y0 = static_cast<int>(uv[k].y);
    ASSERT_TRUE(x0 > 20 && x0 < exr.width - 20 && y0 > 20 && y0 < exr.height - 20) << "sphere " << k << " off the frame";
    for (int y = y0 - 20; y <= y0 + 20; ++y)
      for (int x = x0 - 20; x <= x0 + 20; ++x) {
        const double w = Y[static_cast<size_t>(y) * exr.width + x];
        sw += w, sx += w * x, sy += w * y;
      }
    ASSERT_GT(sw, 0.0) << "sphere " << k << " not where the pose puts it";
    if (std::getenv("CAMSIM_VERBOSE")) std::printf("sphere %zu: centroid - projection (%+.4f, %+.4f) px\n", k, sx / sw - uv[k].x, sy / sw - uv[k].y);
    EXPECT_NEAR(sx / sw, uv[k].x, 0.1) << "sphere " << k;
    EXPECT_NEAR(sy / sw, uv[k].y, 0.1) << "sphere " << k;
  }
}

}  // namespace camsim

namespace camsim {

TEST(MemoryModel, EstimateCoversWhatAFrameAllocates) {
  // render/memory_model.h against the buffers a 16-band frame really holds: the irradiance
  // image with its AOVs, the raw frame and the expected electrons, counted here from their
  // sizes. The model's per-pixel term covers them (it also counts the replicates' variance
  // terms, the EXR writer's illuminance plane and the preview) and is within 3× of them.
  const test::Built b = test::build(R"(
render: {spp: 1, bands: 16}
sensor: {resolution_px: [64, 48], pixel_pitch_um: 20, cfa: RGGB}
lights: [{type: environment, radiance_W_per_sr_m2: 1}]
)");
  const RenderedFrame f = renderFrame(b.job, 2);
  const Sensor s(b.cfg.sensor, b.cfg.pixels, b.grid);
  const ExposedFrame x = exposeFrame(s, f.image, 1, 2, true);
  const IrradianceImage& img = f.image;
  auto bytes = [](const auto& v) { return static_cast<double>(v.size() * sizeof(v[0])); };
  const double held = bytes(img.E) + bytes(img.variance) + bytes(img.depth_m) + bytes(img.normal) + bytes(img.objectId) +
                      bytes(img.materialId) + bytes(x.raw.dn) + bytes(x.electrons);
  const double n = static_cast<double>(img.pixels());
  const double perPixelModel = estimatedFrameMemoryBytes(img.pixels(), 16) / n;
  EXPECT_GE(perPixelModel, held / n);
  EXPECT_LE(perPixelModel, 3.0 * held / n);
  EXPECT_DOUBLE_EQ(estimatedMemoryBytes(b.cfg), estimatedFrameMemoryBytes(64 * 48, 16));
}

}  // namespace camsim
