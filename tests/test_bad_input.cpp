// Bad input across the pipeline: malformed OBJ files, truncated and mismatched EXRs, image
// textures that are not images, and unreadable paths each get one clear error naming the file
// (and the key), exit code 2 and no output.
#include <gtest/gtest.h>
#include <sys/wait.h>

#include <filesystem>
#include <fstream>

#include <limits>
#include <nlohmann/json.hpp>

#include "core/finite_check.h"
#include "core/photometry.h"
#include "sim/exr_io.h"
#include "sim/finite_json.h"
#include "test_util.h"

namespace camsim {
namespace {

namespace fs = std::filesystem;

struct CliRun {
  int code;
  std::string err;
};

CliRun camsim(const std::string& args, const fs::path& dir) {
  const fs::path e = dir / "stderr.txt";
  const int status = std::system((std::string(CAMSIM_EXE) + " " + args + " >/dev/null 2>" + e.string()).c_str());
  return {WIFEXITED(status) ? WEXITSTATUS(status) : -1, test::slurp(e)};
}

void write(const fs::path& p, const std::string& text) { std::ofstream(p, std::ios::binary) << text; }

}  // namespace

TEST(BadInput, MalformedObjFilesNameTheFileAndTheKey) {
  const fs::path d = test::tempDir("bad", "obj");
  const std::pair<const char*, const char*> cases[] = {
      {"garbage.obj", "v a b c\nf 1 2 3\n"},                         // not numbers
      {"range.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 9\n"},         // a face past the vertices
      {"empty.obj", ""},                                             // nothing at all
      {"nofaces.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\n"},                // vertices, no faces
  };
  for (const auto& [name, text] : cases) {
    SCOPED_TRACE(name);
    write(d / name, text);
    write(d / "s.yaml", std::string("objects: [{shape: mesh, file: ") + name +
                            ", material: m}]\nmaterials: {m: {type: lambert}}\nsensor: {resolution_px: [16, 12]}\n");
    const CliRun r = camsim("render " + (d / "s.yaml").string() + " --out " + (d / "out").string(), d);
    EXPECT_EQ(r.code, 2) << r.err;
    EXPECT_NE(r.err.find("objects.0.file: mesh '"), std::string::npos) << r.err;
    EXPECT_NE(r.err.find(name), std::string::npos) << r.err;
    EXPECT_FALSE(fs::exists(d / "out"));
  }
}

TEST(BadInput, TruncatedAndForeignExrsAreRefused) {
  const fs::path d = test::tempDir("bad", "exr");
  const std::string small = " --set sensor.resolution_px=[16,12] --set render.spp=1";
  ASSERT_EQ(camsim("render --out " + (d / "r").string() + small, d).code, 0);
  const std::string exr = test::slurp(d / "r" / "irradiance.exr");
  write(d / "truncated.exr", exr.substr(0, exr.size() / 3));
  write(d / "notexr.exr", "this is not an OpenEXR file\n");
  for (const char* f : {"truncated.exr", "notexr.exr", "missing.exr"}) {
    SCOPED_TRACE(f);
    const CliRun r = camsim("expose " + (d / f).string() + " --out " + (d / "out").string() + " --set sensor.resolution_px=[16,12]", d);
    EXPECT_EQ(r.code, 2) << r.err;
    EXPECT_NE(r.err.find(f), std::string::npos) << r.err;
    EXPECT_EQ(r.err.find("internal error"), std::string::npos) << r.err;
    EXPECT_FALSE(fs::exists(d / "out"));
  }
  // An EXR of the wrong size for the sensor.
  const CliRun r = camsim("expose " + (d / "r" / "irradiance.exr").string() + " --out " + (d / "out").string(), d);
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.err.find("16"), std::string::npos) << r.err;
}

TEST(BadInput, ImageTexturesThatAreNotImagesAndUnreadablePaths) {
  const fs::path d = test::tempDir("bad", "paths");
  write(d / "noise.png", std::string("\x89PNG\r\n\x1a\n garbage garbage", 24));
  fs::create_directories(d / "folder.png");
  for (const char* img : {"noise.png", "folder.png", "missing.png"}) {
    SCOPED_TRACE(img);
    write(d / "t.yaml", std::string("objects: [{shape: rectangle, size_m: [1, 1], material: m}]\n"
                                    "materials: {m: {type: lambert, albedo: {image: {file: ") + img +
                            "}}}}\nsensor: {resolution_px: [16, 12]}\n");
    const CliRun r = camsim("render " + (d / "t.yaml").string() + " --out " + (d / "out").string(), d);
    EXPECT_EQ(r.code, 2) << r.err;
    EXPECT_NE(r.err.find("materials.m.albedo.image"), std::string::npos) << r.err;
    EXPECT_NE(r.err.find(img), std::string::npos) << r.err;
    EXPECT_FALSE(fs::exists(d / "out"));
  }
  // A config path that is a folder, or missing; an output path under a file.
  fs::create_directories(d / "dir.yaml");
  EXPECT_NE(camsim("render " + (d / "dir.yaml").string() + " --out " + (d / "out").string(), d).err.find("config file '" + (d / "dir.yaml").string() + "' is a folder, not a regular file"),
            std::string::npos);
  write(d / "file", "x");
  const CliRun r = camsim("render --out " + (d / "file" / "sub").string() + " --set sensor.resolution_px=[16,12]", d);
  EXPECT_EQ(r.code, 2) << r.err;
  EXPECT_NE(r.err.find("--out"), std::string::npos) << r.err;
}

}  // namespace camsim

namespace camsim {

TEST(BadInput, HugeFramesAreRefusedBeforeAnythingIsChecked) {
  // Past the memory limit, or past this machine's memory even with the limit raised: refused
  // when the config is read (this once spent minutes validating the distortion of 4·10⁹ pixels).
  for (const char* limit : {"", "render: {memory_limit_MiB: 1048576}\n"}) {
    const std::string yaml = std::string("sensor: {resolution_px: [65536, 65536], sensor_size_mm: [1, 1]}\n"
                                         "camera: {distortion: {model: brown_conrady, k1: 0.1}}\n") + limit;
    const std::string err = test::configError(yaml);
    EXPECT_NE(err.find("sensor.resolution_px: a 65536×65536 frame needs about"), std::string::npos) << err;
  }
}

}  // namespace camsim

namespace camsim {

TEST(BadInput, AnIrradianceExrWithANanIsRefusedNamingThePixel) {
  // An irradiance.exr from elsewhere with one NaN: expose refuses it, naming the channel and the
  // pixel, and writes nothing (the sensor stage itself also refuses non-finite irradiance, for
  // callers that do not come through a file: requireFinite, below).
  const fs::path d = test::tempDir("bad", "nan_exr");
  const char* yaml = "render: {spp: 1}\nsensor: {resolution_px: [16, 12]}\n";
  write(d / "s.yaml", yaml);
  const test::Built b = test::build(yaml);
  IrradianceImage img = test::render(b);
  ASSERT_EQ(img.bands, 1);  // a scene of flat spectra
  img.E[static_cast<size_t>(3) * img.width + 5] = std::numeric_limits<float>::quiet_NaN();
  writeIrradianceExr((d / "nan.exr").string(), img, b.grid, photopicWeights(b.grid), 1);
  const CliRun r = camsim("expose " + (d / "nan.exr").string() + " " + (d / "s.yaml").string() + " --out " +
                              (d / "out").string(),
                          d);
  EXPECT_EQ(r.code, 2) << r.err;
  EXPECT_NE(r.err.find("nan.exr: channel E.b00 holds a negative or non-finite irradiance at pixel (5, 3)"), std::string::npos)
      << r.err;
  EXPECT_FALSE(fs::exists(d / "out"));
}

TEST(BadInput, NonFiniteNumbersInMetadataAreFoundWhereTheyAre) {
  // nlohmann::json writes NaN as null: the check finds it first, with its path.
  nlohmann::json j = {{"render", {{"spp", 4}, {"error", {1.0, 2.0}}}}, {"sensor", {{"K", 0.4}}}};
  EXPECT_NO_THROW(requireFiniteJson(j, "metadata.json"));
  j["render"]["error"][1] = std::numeric_limits<double>::infinity();
  try {
    requireFiniteJson(j, "metadata.json");
    ADD_FAILURE() << "an infinity passed";
  } catch (const NonFiniteOutputError& e) {
    EXPECT_EQ(std::string(e.what()).rfind("metadata.json: render.error[1] is not finite", 0), 0u) << e.what();
  }
}

TEST(BadInput, RequireFiniteCountsAndLocatesTheFirstBadValue) {
  std::vector<float> v(4 * 3 * 2, 1.0f);  // 4×3 px, 2 channels
  EXPECT_NO_THROW(requireFinite(v, 4, 2, "render", "x", "hint"));
  v[(1 * 4 + 2) * 2 + 1] = -std::numeric_limits<float>::infinity();
  v[(2 * 4 + 3) * 2 + 0] = std::numeric_limits<float>::quiet_NaN();
  try {
    requireFinite(v, 4, 2, "render", "the focal-plane irradiance", "the hint");
    ADD_FAILURE();
  } catch (const NonFiniteOutputError& e) {
    EXPECT_EQ(std::string(e.what()),
              "render: the focal-plane irradiance is not finite in 2 values (first: pixel (2, 1), channel 1 = -inf); the hint");
  }
}

}  // namespace camsim
