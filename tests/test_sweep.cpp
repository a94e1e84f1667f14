// Sweeps: axes expand into points with deterministic ids and seeds; points that differ only in
// sensor keys share one render; a rerun or a shard resumes without repeating a point, and the
// summary is the same whichever way the points were run.
#include <gtest/gtest.h>

#include <algorithm>
#include <cstdio>
#include <sys/wait.h>
#include <unistd.h>
#include <fstream>
#include <set>
#include <nlohmann/json.hpp>
#include <sstream>

#include "sim/config.h"
#include "sim/config/sweep_file.h"
#include "sim/sweep.h"
#include "test_util.h"

namespace camsim {
namespace {

const char* kSweep = R"(
set: {sensor.resolution_px: [48, 36], sensor.pixel_pitch_um: 46, render.spp: 2}
axes:
  - {key: sensor.exposure_time_ms, kind: logspace, from: 0.5, to: 4, count: 4}
  - {key: sensor.analogue_gain, kind: grid, values: [1, 2, 4]}
)";

}  // namespace

TEST(Sweep, SensorAxesShareOneRenderAndTheSummaryFollowsExposure) {
  const auto d = test::tempDir("sweep", "grid");
  { std::ofstream(d / "sweep.yaml") << kSweep; }
  SweepOptions o;
  o.outDir = (d / "out").string();
  o.threads = 2;
  const SweepReport r = runSweep((d / "sweep.yaml").string(), o);
  EXPECT_EQ(r.points, 12u);
  EXPECT_EQ(r.renders, 1u) << "exposure × gain changes only the sensor stage";
  EXPECT_EQ(r.sensorPasses, 24u);  // two frames per point, for the temporal noise
  std::ifstream jl(d / "out" / "summary.jsonl");
  std::vector<nlohmann::json> rows;
  for (std::string line; std::getline(jl, line);) rows.push_back(nlohmann::json::parse(line));
  ASSERT_EQ(rows.size(), 12u);
  // At gain 1 (points 0, 3, 6, 9) the mean DN rises with exposure.
  double prev = -1;
  for (int i : {0, 3, 6, 9}) {
    const double m = rows[i]["channels"]["G"]["mean_DN"];
    EXPECT_GT(m, prev) << "point " << i;
    prev = m;
    EXPECT_GT(rows[i]["channels"]["G"]["temporal_noise_DN"].get<double>(), 0.0);
  }
  // A rerun finds every point done and repeats nothing.
  const SweepReport again = runSweep((d / "sweep.yaml").string(), o);
  EXPECT_EQ(again.pointsRun, 0u);
  EXPECT_EQ(again.renders, 0u);
  EXPECT_EQ(again.pointsSkipped, 12u);
  // A changed base config re-runs the points (same ids, a different resolved-config hash).
  { std::ofstream(d / "base.yaml") << "lights: [{type: environment, radiance_W_per_sr_m2: 1}]\n"; }
  { std::ofstream(d / "sweep.yaml") << "base: base.yaml\n" << kSweep; }
  EXPECT_EQ(runSweep((d / "sweep.yaml").string(), o).pointsRun, 12u);
  EXPECT_EQ(runSweep((d / "sweep.yaml").string(), o).pointsRun, 0u);
  { std::ofstream(d / "base.yaml") << "lights: [{type: environment, radiance_W_per_sr_m2: 2}]\n"; }
  const SweepReport changed = runSweep((d / "sweep.yaml").string(), o);
  EXPECT_EQ(changed.pointsRun, 12u);
  EXPECT_EQ(changed.pointsSkipped, 0u);
}

TEST(Sweep, ARigSweepsEachCameraAndItsOwnSensorKeysShareTheRender) {
  // A rig of a mono and a colour camera over one exposure axis and one axis of the colour
  // camera's own gain: one render of both cameras serves every point, each point writes a
  // raw frame per camera, and the rows name each camera's channels. The gain of the colour
  // camera doubles its signal above black and leaves the mono camera's mean as it was (its
  // 1728 pixels' shot noise moves the mean by ~0.05 %; bounds 1 % and 0.5 %).
  const auto d = test::tempDir("sweep", "rig");
  {
    std::ofstream(d / "base.yaml") << R"(
render: {spp: 2}
camera: {position_m: [0, -1.55, 0.55], look_at_m: [0, 0.1, 0.16], up: [0, 0, 1], focal_length_mm: 3.5}
sensor: {resolution_px: [48, 36], pixel_pitch_um: 46, cfa: mono, black_level_DN: 64}
lights: [{type: environment, radiance_W_per_sr_m2: 0.01}]
rig:
  - {name: mono}
  - {name: colour, offset_m: [0.05, 0, 0], sensor: {cfa: RGGB}}
)";
    std::ofstream(d / "sweep.yaml") << R"(
base: base.yaml
axes:
  - {key: sensor.exposure_time_ms, kind: grid, values: [1, 2]}
  - {key: rig.1.sensor.analogue_gain, kind: grid, values: [1, 2]}
)";
  }
  SweepOptions o;
  o.outDir = (d / "out").string();
  o.threads = 2;
  const SweepReport r = runSweep((d / "sweep.yaml").string(), o);
  EXPECT_EQ(r.points, 4u);
  EXPECT_EQ(r.renders, 1u) << "sensor keys of a rig camera change only its sensor stage";
  EXPECT_EQ(r.sensorPasses, 16u);  // two frames per point per camera
  std::ifstream jl(d / "out" / "summary.jsonl");
  std::vector<nlohmann::json> rows;
  for (std::string line; std::getline(jl, line);) rows.push_back(nlohmann::json::parse(line));
  ASSERT_EQ(rows.size(), 4u);
  for (const auto& row : rows) {
    EXPECT_TRUE(row["channels"].contains("mono.Y")) << row.dump();
    EXPECT_TRUE(row["channels"].contains("colour.G")) << row.dump();
    for (const char* cam : {"mono", "colour"})
      EXPECT_TRUE(std::filesystem::exists(d / "out" / "points" / row["id"].get<std::string>() / cam / "raw.png")) << cam;
  }
  // Points: (1 ms, gain 1), (1 ms, gain 2), (2 ms, gain 1), (2 ms, gain 2).
  auto signal = [&](int p, const char* ch) { return rows[p]["channels"][ch]["mean_DN"].get<double>() - 64.0; };
  EXPECT_NEAR(signal(1, "colour.G") / signal(0, "colour.G"), 2.0, 0.02);
  EXPECT_NEAR(signal(1, "mono.Y") / signal(0, "mono.Y"), 1.0, 0.005);  // only its temporal noise differs (own seeds)
  EXPECT_NEAR(signal(2, "mono.Y") / signal(0, "mono.Y"), 2.0, 0.02);
}

TEST(Sweep, ShardsRunConcurrentlyAsProcessesMergeToAByteIdenticalSummary) {
  const auto d = test::tempDir("sweep", "shards");
  { std::ofstream(d / "sweep.yaml") << kSweep; }
  const std::string sweep = (d / "sweep.yaml").string();
  SweepOptions whole;
  whole.outDir = (d / "whole").string();
  runSweep(sweep, whole);
  // Three shards at once, as separate processes sharing one output folder.
  std::vector<pid_t> kids;
  for (int i = 0; i < 3; ++i) {
    const pid_t c = ::fork();
    ASSERT_GE(c, 0);
    if (c == 0) {
      const std::string shard = std::to_string(i) + "/3", out = (d / "sharded").string();
      ::freopen("/dev/null", "w", stderr);
      ::execl(CAMSIM_EXE, CAMSIM_EXE, "sweep", sweep.c_str(), "--out", out.c_str(), "--threads", "1", "--shard",
              shard.c_str(), static_cast<char*>(nullptr));
      ::_exit(127);
    }
    kids.push_back(c);
  }
  for (pid_t c : kids) {
    int status = 0;
    ::waitpid(c, &status, 0);
    EXPECT_TRUE(WIFEXITED(status) && WEXITSTATUS(status) == 0);
  }
  SweepOptions merge;
  merge.outDir = (d / "sharded").string();
  merge.mergeOnly = true;
  const SweepReport m = runSweep(sweep, merge);
  EXPECT_EQ(m.pointsRun + m.renders + m.sensorPasses, 0u) << "--merge runs nothing";
  for (const char* f : {"summary.csv", "summary.jsonl", "snr.png", "mean_dn.png"}) {
    const std::string a = test::slurp(d / "whole" / f), b = test::slurp(d / "sharded" / f);
    EXPECT_GT(a.size(), 100u);
    EXPECT_TRUE(a == b) << f << " differs:\n" << a << "\n---\n" << b;
  }
  // Wall times sit beside the summary, one row per point.
  const std::string t = test::slurp(d / "sharded" / "timings.csv");
  EXPECT_EQ(std::count(t.begin(), t.end(), '\n'), 13);
  // The dry run lists the same ids, deterministically.
  SweepOptions dry;
  dry.dryRun = true;
  const std::string l1 = runSweep(sweep, dry).listing;
  EXPECT_EQ(l1, runSweep(sweep, dry).listing);
  EXPECT_NE(l1.find("12 points, 1 renders"), std::string::npos) << l1;
}

TEST(Sweep, ParallelJobsGiveTheSameSummary) {
  // Jobs across the points of one render, and across render groups.
  const char* renderAxis = R"(
set: {sensor.resolution_px: [40, 30], sensor.pixel_pitch_um: 55, render.spp: 2}
axes:
  - {key: lights.1.power_lm, kind: linspace, from: 200, to: 800, count: 4}
  - {key: sensor.analogue_gain, values: [1, 4]}
)";
  int n = 0;
  for (const char* text : {kSweep, renderAxis}) {
    const auto d = test::tempDir("sweep", "jobs" + std::to_string(n++));
    { std::ofstream(d / "sweep.yaml") << text; }
    SweepOptions one, three;
    one.outDir = (d / "one").string();
    three.outDir = (d / "three").string();
    three.jobs = 3;
    three.threads = 3;
    const SweepReport r1 = runSweep((d / "sweep.yaml").string(), one);
    const SweepReport r3 = runSweep((d / "sweep.yaml").string(), three);
    // Reuse: one render per distinct scene-and-optics setting (1 for exposure × gain, 4 for 4 lights × 2 gains).
    EXPECT_EQ(r1.renders, text == kSweep ? 1u : 4u);
    EXPECT_EQ(r1.renders, r3.renders);
    EXPECT_EQ(r3.pointsRun, r1.pointsRun);
    EXPECT_EQ(r1.jobs, 1);  // automatic, on one thread
    EXPECT_EQ(r3.jobs, 3);
    for (const char* f : {"summary.csv", "summary.jsonl"})
      EXPECT_TRUE(test::slurp(d / "one" / f) == test::slurp(d / "three" / f)) << f;
  }
}

TEST(Sweep, AutomaticJobsRunSmallFramesSideBySide) {
  // Without --jobs: one job per thread when every point's frames are at most 1 Mpixel (2^20),
  // else one job whose sensor passes use every thread; runs.jsonl records the choice.
  const auto d = test::tempDir("sweep", "autojobs");
  for (const auto& [res, jobs] : {std::pair{"[1024, 1024]", 2}, std::pair{"[1026, 1024]", 1}}) {
    const std::string name = std::string("s") + res[4];
    { std::ofstream(d / (name + ".yaml")) << "set: {sensor.resolution_px: " << res << ", sensor.pixel_pitch_um: 5, render.spp: 1}\n"
                                              "axes:\n  - {key: sensor.analogue_gain, values: [1, 2]}\n"; }
    SweepOptions o;
    o.outDir = (d / name).string();
    o.threads = 2;
    const SweepReport r = runSweep((d / (name + ".yaml")).string(), o);
    EXPECT_EQ(r.pointsRun, 2u);
    EXPECT_EQ(r.jobs, jobs) << res;
    std::ifstream log(d / name / "runs.jsonl");
    std::string line;
    ASSERT_TRUE(std::getline(log, line));
    EXPECT_EQ(nlohmann::json::parse(line)["jobs"], jobs) << line;
  }
}

TEST(Sweep, BadAxesNameTheFileLineAndKey) {
  const auto d = test::tempDir("sweep", "bad");
  { std::ofstream(d / "sweep.yaml") << "axes:\n  - {key: sensor.exposure_time_ms, kind: cubic, values: [1]}\n"; }
  SweepOptions o;
  o.outDir = (d / "out").string();
  try {
    runSweep((d / "sweep.yaml").string(), o);
    ADD_FAILURE() << "no error";
  } catch (const ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find("sweep.yaml:2:42: axes[0].kind: 'cubic' is not one of"), std::string::npos) << e.what();
  }
  // A point that fails is recorded with its error and does not stop the others.
  { std::ofstream(d / "sweep2.yaml") << "set: {sensor.resolution_px: [32, 24], render.spp: 1}\naxes:\n  - {key: sensor.adc_bits, values: [12, 17]}\n"; }
  const SweepReport r = runSweep((d / "sweep2.yaml").string(), o);
  EXPECT_EQ(r.pointsFailed, 1u);
  EXPECT_EQ(r.pointsRun, 1u);
  std::ifstream jl(d / "out" / "summary.jsonl");
  std::vector<nlohmann::json> rows;
  for (std::string line; std::getline(jl, line);) rows.push_back(nlohmann::json::parse(line));
  ASSERT_EQ(rows.size(), 2u);
  EXPECT_FALSE(rows[0].contains("error"));
  EXPECT_NE(rows[1]["error"].get<std::string>().find("sensor.adc_bits: out of range: 17 is not in [1, 16]"), std::string::npos);
}

}  // namespace camsim

#include <signal.h>
#include <sys/wait.h>

#include <chrono>
#include <thread>

namespace camsim {

TEST(Sweep, KilledWithSigkillResumesToTheSameSummary) {
  // A 40-point sweep whose points each render (a render-affecting axis), killed with SIGKILL
  // part-way; the rerun finishes the rest and its summary matches an uninterrupted run's.
  const auto d = test::tempDir("sweep", "kill");
  {
    std::ofstream(d / "sweep.yaml") << R"(
set: {sensor.resolution_px: [64, 48], sensor.pixel_pitch_um: 35, render.spp: 8}
axes:
  - {key: lights.1.power_lm, kind: linspace, from: 200, to: 1200, count: 40}
)";
  }
  SweepOptions whole;
  whole.outDir = (d / "whole").string();
  whole.threads = 1;
  runSweep((d / "sweep.yaml").string(), whole);

  const std::string sweep = (d / "sweep.yaml").string();
  std::string out;
  // Kill it once some points have finished. On a loaded machine the sweep could finish between
  // two looks: then try again in a fresh folder (up to three times).
  bool killed = false;
  for (int attempt = 0; attempt < 3 && !killed; ++attempt) {
    out = (d / ("killed" + std::to_string(attempt))).string();
    const pid_t child = ::fork();
    ASSERT_GE(child, 0);
    if (child == 0) {
      ::execl(CAMSIM_EXE, CAMSIM_EXE, "sweep", sweep.c_str(), "--out", out.c_str(), "--threads", "1", static_cast<char*>(nullptr));
      ::_exit(127);
    }
    const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(60);
    while (std::chrono::steady_clock::now() < deadline) {
      size_t finished = 0;
      std::error_code ec;
      for (std::filesystem::directory_iterator it(std::filesystem::path(out) / "points", ec), end; !ec && it != end;
           it.increment(ec))
        // Not the hidden staging folders (".<id>.camsim-<pid>"): their files are not done yet.
        finished += it->path().filename().string()[0] != '.' && std::filesystem::exists(it->path() / "metadata.json", ec);
      if (finished >= 5) break;
      std::this_thread::sleep_for(std::chrono::milliseconds(1));
    }
    ::kill(child, SIGKILL);
    int status = 0;
    ::waitpid(child, &status, 0);
    killed = WIFSIGNALED(status);
  }
  ASSERT_TRUE(killed) << "the sweep finished before it could be killed, three times";
  SweepOptions resume;
  resume.outDir = out;
  resume.threads = 1;
  const SweepReport r = runSweep(sweep, resume);
  EXPECT_GE(r.pointsSkipped, 5u);
  EXPECT_EQ(r.pointsSkipped + r.pointsRun, 40u);
  for (const char* f : {"summary.csv", "summary.jsonl"})
    EXPECT_TRUE(test::slurp(d / "whole" / f) == test::slurp(std::filesystem::path(out) / f)) << f;
  const std::string jl = test::slurp(std::filesystem::path(out) / "summary.jsonl");
  // The killed run's staging folder is cleaned up by the rerun.
  for (const auto& e : std::filesystem::directory_iterator(std::filesystem::path(out) / "points"))
    EXPECT_NE(e.path().filename().string()[0], '.') << e.path();
  EXPECT_EQ(std::count(jl.begin(), jl.end(), '\n'), 40);
}

}  // namespace camsim

namespace camsim {

TEST(Sweep, GridTimesZipIdsAreStableUnderReordering) {
  const auto d = test::tempDir("sweep", "ids");
  {
    std::ofstream(d / "a.yaml") << R"(
set: {render.spp: 2, sensor.resolution_px: [32, 24]}
axes:
  - {key: sensor.analogue_gain, values: [1, 2, 4]}
  - {kind: zip, keys: [sensor.exposure_time_ms, sensor.black_level_DN], values: [[1, 10], [2, 20]]}
)";
    std::ofstream(d / "b.yaml") << R"(
set: {sensor.resolution_px: [32, 24], render.spp: 2}
axes:
  - {kind: zip, keys: [sensor.black_level_DN, sensor.exposure_time_ms], values: [[10, 1], [20, 2]]}
  - {values: [1, 2, 4], key: sensor.analogue_gain}
)";
  }
  SweepOptions dry;
  dry.dryRun = true;
  auto ids = [&](const char* f) {
    const std::string l = runSweep((d / f).string(), dry).listing;
    std::vector<std::string> out;
    for (size_t at = l.find(" id "); at != std::string::npos; at = l.find(" id ", at + 1)) out.push_back(l.substr(at + 4, 16));
    std::sort(out.begin(), out.end());
    return out;
  };
  const auto a = ids("a.yaml"), b = ids("b.yaml");
  EXPECT_EQ(a.size(), 6u);  // 3 gains × 2 zipped rows
  EXPECT_EQ(a, b) << "ids depend on the point's values, not on the file's order";
  EXPECT_EQ(a, ids("a.yaml"));
  EXPECT_EQ(std::set<std::string>(a.begin(), a.end()).size(), 6u);
}

}  // namespace camsim

namespace camsim {

TEST(Sweep, APointsRawFrameIsThatOfCamsimRenderWithItsSeeds) {
  namespace fs = std::filesystem;
  // The sweep renders as `camsim render` does: diffraction applied, a noise budget honoured.
  int n = 0;
  for (const char* set : {"camera.diffraction: true, camera.f_number: 16", "render.noise_budget: 0.2, render.max_spp: 16"}) {
    const auto d = test::tempDir("sweep", "asrender" + std::to_string(n++));
    {
      std::ofstream(d / "sweep.yaml") << "set: {sensor.resolution_px: [48, 36], sensor.pixel_pitch_um: 46, render.spp: 2, "
                                      << set << "}\naxes:\n  - {key: sensor.analogue_gain, values: [2, 3]}\n";
    }
    SweepOptions o;
    o.outDir = (d / "out").string();
    o.jobs = 1;  // the second point finds the first's photo-electron means made (a shared render)
    ASSERT_EQ(runSweep((d / "sweep.yaml").string(), o).pointsRun, 2u);
    int k = 0;
    for (const auto& e : fs::directory_iterator(d / "out" / "points")) {
      const fs::path point = e.path();
      const std::string r = "r" + std::to_string(k++);
      std::ifstream mf(point / "metadata.json");
      const auto meta = nlohmann::json::parse(mf);
      const auto& rc = meta["resolved_config"];
      // The same config through `camsim render` (the row's params include the fixed `set`), with the point's seeds.
      std::string args = std::string(CAMSIM_EXE) + " render --out " + (d / r).string();
      for (auto it = meta["row"]["params"].begin(); it != meta["row"]["params"].end(); ++it)
        args += " --set '" + it.key() + "=" + it.value().get<std::string>() + "'";
      args += " --set render.seed=" + std::to_string(rc["render"]["seed"].get<uint64_t>());
      args += " --set sensor.frame_seed=" + std::to_string(rc["sensor"]["frame_seed"].get<uint64_t>());
      ASSERT_EQ(std::system((args + " >/dev/null 2>&1").c_str()), 0) << args;
      EXPECT_TRUE(test::slurp(point / "raw.png") == test::slurp(d / r / "raw.png")) << set << " " << point;
    }
  }
}

}  // namespace camsim

namespace camsim {

TEST(Sweep, OutputsAreConfigurableAndEachRunIsLogged) {
  const auto d = test::tempDir("sweep", "outputs");
  {
    std::ofstream(d / "sweep.yaml") << "set: {sensor.resolution_px: [32, 24], render.spp: 1}\n"
                                       "axes:\n  - {key: sensor.analogue_gain, values: [1, 2]}\n"
                                       "outputs: {raw_png: false, preview_png: true, electrons_exr: true, irradiance_exr: true}\n";
  }
  SweepOptions o;
  o.outDir = (d / "out").string();
  runSweep((d / "sweep.yaml").string(), o);
  size_t pts = 0;
  for (const auto& e : std::filesystem::directory_iterator(d / "out" / "points")) {
    ++pts;
    EXPECT_FALSE(std::filesystem::exists(e.path() / "raw.png"));
    EXPECT_TRUE(std::filesystem::exists(e.path() / "preview.png"));
    EXPECT_TRUE(std::filesystem::exists(e.path() / "electrons.exr"));
  }
  EXPECT_EQ(pts, 2u);
  size_t renders = 0;
  for (const auto& e : std::filesystem::directory_iterator(d / "out" / "renders"))
    renders += std::filesystem::exists(e.path() / "irradiance.exr");
  EXPECT_EQ(renders, 1u) << "one shared render, saved once";
  runSweep((d / "sweep.yaml").string(), o);  // a rerun: nothing to do, but logged
  const std::string runs = test::slurp(d / "out" / "runs.jsonl");
  ASSERT_EQ(std::count(runs.begin(), runs.end(), '\n'), 2);
  const auto last = nlohmann::json::parse(runs.substr(runs.find('\n') + 1));
  EXPECT_EQ(last["points_skipped"], 2);
  EXPECT_EQ(last["renders"], 0);
  // A bad switch names the file, line and key.
  { std::ofstream(d / "bad.yaml") << "axes:\n  - {key: sensor.analogue_gain, values: [1]}\noutputs: {raw_tiff: true}\n"; }
  try {
    runSweep((d / "bad.yaml").string(), o);
    ADD_FAILURE() << "no error";
  } catch (const ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find("bad.yaml:3:11: outputs.raw_tiff: unknown key"), std::string::npos) << e.what();
  }
}

TEST(Sweep, LogspaceValuesAreRoundedTo12SignificantDigits) {
  // exp(log(1) + (log(1024) − log(1))·5/10) is 31.999999999999986 in double precision.
  const auto d = test::tempDir("sweep", "logspace");
  { std::ofstream(d / "sweep.yaml") << "axes: [{key: sensor.analogue_gain, kind: logspace, from: 1, to: 1024, count: 11}]\n"; }
  const config::Sweep sw = config::parseSweepFile((d / "sweep.yaml").string());
  ASSERT_EQ(sw.points.size(), 11u);
  for (size_t i = 0; i < 11; ++i) {
    SCOPED_TRACE(i);
    ASSERT_EQ(sw.points[i].params.size(), 1u);
    EXPECT_EQ(sw.points[i].params[0].second, std::to_string(1 << i)) << "2^i, written as the integer it is";
  }
}

TEST(Sweep, AMergeWithMissingPointsFailsUnlessPartialIsAllowedAndCorruptResultsAreRerun) {
  const auto d = test::tempDir("sweep", "partial");
  { std::ofstream(d / "sweep.yaml") << "set: {sensor.resolution_px: [16, 12], render.spp: 1}\n"
                                       "axes: [{key: sensor.analogue_gain, values: [1, 2, 4]}]\n"; }
  const std::string sweep = (d / "sweep.yaml").string();
  SweepOptions shard;
  shard.outDir = (d / "out").string();
  shard.shardIndex = 0;
  shard.shardCount = 2;  // points 0 and 2
  const SweepReport s = runSweep(sweep, shard);
  EXPECT_EQ(s.pointsRun, 2u);
  EXPECT_EQ(s.pointsMissing, 1u) << "point 1 is the other shard's";
  SweepOptions merge = shard;
  merge.shardCount = 1;
  merge.mergeOnly = true;
  const std::string before = test::slurp(d / "out" / "summary.csv");
  try {
    runSweep(sweep, merge);
    ADD_FAILURE() << "a merge without point 1 must fail";
  } catch (const RunError& e) {
    EXPECT_NE(std::string(e.what()).find("1 of 3 points have no result (points 1 ("), std::string::npos) << e.what();
  }
  EXPECT_EQ(test::slurp(d / "out" / "summary.csv"), before) << "the failed merge wrote nothing";
  merge.allowPartial = true;
  const SweepReport partial = runSweep(sweep, merge);
  EXPECT_EQ(partial.pointsMissing, 1u);
  const std::string csv = test::slurp(d / "out" / "summary.csv");
  EXPECT_EQ(std::count(csv.begin(), csv.end(), '\n'), 3) << "a header and two rows:\n" << csv;
  // A point whose stored result is not what camsim wrote is run again, not a JSON type error.
  std::string id;
  for (const auto& e : std::filesystem::directory_iterator(d / "out" / "points")) id = e.path().filename().string();
  { std::ofstream(d / "out" / "points" / id / "metadata.json") << "{\"row\": 5}"; }
  SweepOptions all;
  all.outDir = (d / "out").string();
  const SweepReport rerun = runSweep(sweep, all);
  EXPECT_EQ(rerun.pointsRun, 2u) << "the corrupt point and the missing one";
  EXPECT_EQ(rerun.pointsSkipped, 1u);
  EXPECT_EQ(rerun.pointsMissing, 0u);
}

}  // namespace camsim
