// Config loading: typed values, defaults, --set overrides, and one-line errors that name
// file:line:column and the key path.
#include <fmt/format.h>
#include <gtest/gtest.h>

#include <fstream>
#include <sstream>

#include "sim/default_config.h"
#include "test_util.h"

namespace camsim {
TEST(Config, UnknownKeyNamesFileLineColumnAndPath) {
  const std::string e = test::configError("camera:\n  focal_lenght_mm: 8\n");
  EXPECT_EQ(e.rfind("test.yaml:2:3: camera.focal_lenght_mm: unknown key 'focal_lenght_mm'", 0), 0u) << e;
}

TEST(Config, WrongUnitSuffixIsCalledOut) {
  const std::string e = test::configError("camera:\n  focal_length_cm: 5\n");
  EXPECT_EQ(e.rfind("test.yaml:2:3: camera.focal_length_cm: unknown key 'focal_length_cm': wrong unit suffix?", 0), 0u) << e;
  EXPECT_NE(e.find("focal_length_mm"), std::string::npos) << e;
}

TEST(Config, OutOfRangeValueNamesRange) {
  const std::string e = test::configError("render: {spp: 4}\ncamera:\n  f_number: -2\n");
  EXPECT_EQ(e.rfind("test.yaml:3:13: camera.f_number: out of range: -2 is not in [0.05, 10000]", 0), 0u) << e;
}

TEST(Config, WrongTypeIsReported) {
  EXPECT_EQ(test::configError("render:\n  spp: many\n").rfind("test.yaml:2:8: render.spp: expected an integer, got 'many'", 0), 0u);
  EXPECT_NE(test::configError("camera: {position_m: [1, 2]}").find("camera.position_m: expected a list of 3 numbers"), std::string::npos);
}

TEST(Config, MissingReferencedFileNamesTheKey) {
  const std::string e = test::configError(R"(
materials: {m: {type: lambert}}
objects:
  - {shape: mesh, file: no_such_mesh.obj, material: m}
)");
  EXPECT_NE(e.find("test.yaml:4:25: objects.0.file: cannot open file"), std::string::npos) << e;
}

TEST(Config, MissingConfigFileIsAnError) {
  EXPECT_THROW(loadConfigFile("/nonexistent/scene.yaml", {}), ConfigError);
}

TEST(Config, PhongThatWouldCreateEnergyIsRejected) {
  const std::string e = test::configError("materials: {p: {type: phong, albedo: 0.8, specular: 0.5}}");
  EXPECT_NE(e.find("materials.p.specular: albedo + specular reaches 1.3 > 1"), std::string::npos) << e;
}

TEST(Config, OverridesAreValidatedLikeTheFile) {
  const std::string e = test::configError("camera: {focal_length_mm: 8}", {parseOverride("camera.focal_length_mm=abc")});
  EXPECT_EQ(e, "--set camera.focal_length_mm=abc: camera.focal_length_mm: expected a number, got 'abc'");
  const std::string u = test::configError("", {parseOverride("camera.focal_length_cm=3")});
  EXPECT_NE(u.find("unknown key"), std::string::npos) << u;
}

TEST(Config, OverridesReachListEntriesAndAbsentSections) {
  const Config c = test::configFrom(R"(
lights:
  - {type: point, power_W: 5}
  - {type: point, power_W: 5}
)", {parseOverride("lights.1.power_W=20"), parseOverride("render.spp=3"),
     parseOverride("camera.position_m=[1, 2, 3]")});
  EXPECT_NEAR(c.scene.lights[0].intensity_W_per_sr, 5.0 / (4.0 * 3.14159265358979), 1e-9);
  EXPECT_NEAR(c.scene.lights[1].intensity_W_per_sr, 20.0 / (4.0 * 3.14159265358979), 1e-9);
  EXPECT_EQ(c.render.spp, 3);
  EXPECT_EQ(c.camera.position_m.z, 3.0);
}

TEST(Config, UnitsAreConvertedOnceAtParseTime) {
  const Config c = test::configFrom(R"(
camera: {focal_length_mm: 35}
sensor: {resolution_px: [100, 50], sensor_size_mm: [5, 2]}
)");
  EXPECT_DOUBLE_EQ(c.camera.focalLength_m, 0.035);
  EXPECT_DOUBLE_EQ(c.pixels.pitchX_m, 5e-5);
  EXPECT_DOUBLE_EQ(c.pixels.pitchY_m, 4e-5);
}

TEST(Config, BuiltInDefaultIsTheShippedFile) {
  std::ifstream f(std::string(CAMSIM_SOURCE_DIR) + "/configs/default.yaml");
  std::stringstream ss;
  ss << f.rdbuf();
  EXPECT_EQ(ss.str(), defaultConfigYaml());
  const Config c = test::configFrom(defaultConfigYaml());
  EXPECT_GE(c.scene.shapes.size(), 4u);
  EXPECT_GE(c.scene.lights.size(), 2u);
}

}  // namespace camsim

namespace camsim {
TEST(Config, DuplicateKeyIsAnError) {
  const std::string e = test::configError("render:\n  spp: 4\n  spp: 8\n");
  EXPECT_EQ(e.rfind("test.yaml:3:3: render.spp: duplicate key", 0), 0u) << e;
}
}  // namespace camsim

namespace camsim {
// A thread keeps the YAML documents it parsed last (sim/config/reader.cpp): a config parsed
// again, after others have pushed it out or while they are kept, a rig's (whose sections are
// merged from the document's nodes) and one that failed among them, is the config it was.
TEST(Config, ParsingAgainGivesTheSameConfigWhateverWasParsedBetween) {
  auto text = [](int i) {
    return fmt::format("camera: {{focal_length_mm: {}}}\nsensor: {{resolution_px: [64, 48]}}\n", 10 + i);
  };
  const std::string rig = "sensor: {resolution_px: [32, 24]}\nrig:\n  - {name: a}\n"
                          "  - {name: b, offset_m: [0.1, 0, 0], camera: {focal_length_mm: 12}}\n";
  auto resolved = [](const std::string& t, const std::vector<Override>& ov = {}) {
    return parseConfig(t, "test.yaml", ".", ov).resolved->dump();
  };
  const std::string first = resolved(defaultConfigYaml()), rigFirst = resolved(rig);
  const std::string e = test::configError("camera:\n  focal_length_cm: 5\n");
  for (int round = 0; round < 3; ++round) {
    for (int i = 0; i < 10; ++i) {  // more texts than the cache holds: the first ones leave it
      EXPECT_NE(resolved(text(i)).find(fmt::format("\"focal_length_mm\":{}", 10 + i)), std::string::npos) << i;
      EXPECT_EQ(test::configError("camera:\n  focal_length_cm: 5\n"), e);
    }
    EXPECT_EQ(resolved(defaultConfigYaml()), first) << round;
    for (int k = 0; k < 100; ++k) EXPECT_EQ(resolved(rig), rigFirst) << k;  // beyond an entry's uses
    // An override is the parse's, not the document's.
    EXPECT_NE(resolved(defaultConfigYaml(), {parseOverride("sensor.exposure_time_ms=4")}), first);
    EXPECT_EQ(resolved(defaultConfigYaml()), first) << round;
  }
}
}  // namespace camsim
