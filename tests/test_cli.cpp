// The command line end to end: bad input exits 2 with one line and writes nothing; the same
// config and seed give a bit-identical irradiance.exr with 1 and 2 threads.
#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

#include "test_util.h"

namespace {

namespace fs = std::filesystem;

struct Result {
  int code;
  std::string out, err;
};

Result run(const std::string& args) {
  const fs::path errFile = fs::temp_directory_path() / ("camsim_cli_err_" + std::to_string(::getpid()));
  const std::string cmd = std::string(CAMSIM_EXE) + " " + args + " 2>" + errFile.string();
  FILE* p = ::popen(cmd.c_str(), "r");
  std::string out;
  char buf[4096];
  while (size_t n = std::fread(buf, 1, sizeof buf, p)) out.append(buf, n);
  const int status = ::pclose(p);
  std::ifstream ef(errFile);
  std::stringstream es;
  es << ef.rdbuf();
  fs::remove(errFile);
  return {WIFEXITED(status) ? WEXITSTATUS(status) : -1, out, es.str()};
}

fs::path scratch(const std::string& name) {
  const fs::path d = fs::temp_directory_path() / ("camsim_cli_" + std::to_string(::getpid())) / name;
  fs::remove_all(d);
  fs::create_directories(d.parent_path());
  return d;
}

void writeFile(const fs::path& p, const std::string& text) {
  std::ofstream f(p);
  f << text;
}

using camsim::test::slurp;

void expectUserError(const std::string& yaml, const std::string& expectedPrefix) {
  const fs::path dir = scratch("bad");
  const fs::path cfg = dir.parent_path() / "bad.yaml";
  writeFile(cfg, yaml);
  const Result r = run("render " + cfg.string() + " --out " + dir.string());
  EXPECT_EQ(r.code, 2) << r.err;
  EXPECT_EQ(r.err.rfind("camsim: error: " + cfg.string() + expectedPrefix, 0), 0u) << r.err;
  EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << "one line: " << r.err;
  EXPECT_FALSE(fs::exists(dir)) << "nothing may be written";
  // No staging folder left beside it either.
  for (const auto& e : fs::directory_iterator(dir.parent_path()))
    EXPECT_EQ(e.path().filename().string().find(".bad.camsim"), std::string::npos);
}

}  // namespace

TEST(Cli, VersionAndHelpSucceed) {
  const Result v = run("--version");
  EXPECT_EQ(v.code, 0);
  EXPECT_EQ(v.out.rfind("camsim ", 0), 0u);
  EXPECT_EQ(run("--help").code, 0);
  const Result h = run("render --help");
  EXPECT_EQ(h.code, 0);
  EXPECT_NE(h.out.find("--set"), std::string::npos);
}

TEST(Cli, UnknownKeyExitsTwoAndWritesNothing) {
  expectUserError("render:\n  sppp: 4\n", ":2:3: render.sppp: unknown key");
}

TEST(Cli, BadUnitSuffixExitsTwoAndWritesNothing) {
  expectUserError("camera:\n  focal_length_cm: 4\n", ":2:3: camera.focal_length_cm: unknown key 'focal_length_cm': wrong unit suffix?");
}

TEST(Cli, OutOfRangeExitsTwoAndWritesNothing) {
  expectUserError("sensor:\n  fill_factor: 1.5\n", ":2:16: sensor.fill_factor: out of range");
}

TEST(Cli, MissingConfigFileExitsTwo) {
  const fs::path dir = scratch("missing");
  const Result r = run("render /nonexistent/x.yaml --out " + dir.string());
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.err.find("/nonexistent/x.yaml:1:1: cannot open config file"), std::string::npos) << r.err;
  EXPECT_FALSE(fs::exists(dir));
}

TEST(Cli, BadOverrideExitsTwo) {
  const fs::path dir = scratch("override");
  const Result r = run("render --out " + dir.string() + " --set camera.f_number=0");
  EXPECT_EQ(r.code, 2);
  EXPECT_EQ(r.err, "camsim: error: --set camera.f_number=0: camera.f_number: out of range: 0 is not in [0.05, 10000]\n");
  EXPECT_FALSE(fs::exists(dir));
}

TEST(Cli, SameSeedGivesBitIdenticalExrAcrossThreadCounts) {
  const fs::path a = scratch("t1"), b = scratch("t2");
  const std::string small = " --set sensor.resolution_px=[96,72] --set render.spp=4 --seed 7";
  const Result r1 = run("render --out " + a.string() + " --threads 1" + small);
  const Result r2 = run("render --out " + b.string() + " --threads 2" + small);
  ASSERT_EQ(r1.code, 0) << r1.err;
  ASSERT_EQ(r2.code, 0) << r2.err;
  const std::string e1 = slurp(a / "irradiance.exr"), e2 = slurp(b / "irradiance.exr");
  EXPECT_GT(e1.size(), 1000u);
  EXPECT_TRUE(e1 == e2) << "irradiance.exr differs between 1 and 2 threads";
  EXPECT_TRUE(fs::exists(a / "preview.png"));
  EXPECT_TRUE(fs::exists(a / "metadata.json"));
  // A different seed changes the noise.
  const fs::path c = scratch("t3");
  ASSERT_EQ(run("render --out " + c.string() + " --set sensor.resolution_px=[96,72] --set render.spp=4 --seed 8").code, 0);
  EXPECT_FALSE(slurp(c / "irradiance.exr") == e1);
}

TEST(Cli, UnwritableOutputExitsTwoAndLeavesNoStaging) {
  // --out below a regular file cannot be created: one error line, exit 2, no staging folder.
  const fs::path dir = scratch("blocked");
  fs::create_directories(dir);
  writeFile(dir / "file", "x");
  const Result r = run("render --out " + (dir / "file" / "out").string() +
                       " --set sensor.resolution_px=[8,8] --set render.spp=1");
  EXPECT_EQ(r.code, 2) << r.err;
  EXPECT_EQ(r.err.rfind("camsim: error: --out ", 0), 0u) << r.err;
  size_t entries = 0;
  for (const auto& e : fs::directory_iterator(dir)) {
    (void)e;
    ++entries;
  }
  EXPECT_EQ(entries, 1u) << "only the blocking file remains";
}

TEST(Cli, ARerunReplacesTheWholeFolderSoNothingOfTheOldRunSurvives) {
  const fs::path d = scratch("replace");
  const std::string small = " --set sensor.resolution_px=[16,12] --set render.spp=1";
  ASSERT_EQ(run("render --out " + d.string() + small + " --set output.electrons_exr=true").code, 0);
  ASSERT_TRUE(fs::exists(d / "electrons.exr"));
  writeFile(d / "notes.txt", "added by hand between the runs");
  const Result r = run("render --out " + d.string() + small);
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_FALSE(fs::exists(d / "electrons.exr")) << "the first run's electrons.exr survived the second";
  EXPECT_FALSE(fs::exists(d / "notes.txt"));
  EXPECT_TRUE(fs::exists(d / "metadata.json") && fs::exists(d / "irradiance.exr") && fs::exists(d / "raw.png"));
  for (const auto& e : fs::directory_iterator(d.parent_path()))
    EXPECT_EQ(e.path().filename().string().find(".replace.camsim-"), std::string::npos) << e.path();
}

TEST(Cli, SignalsRemoveTheStagingFolderAndAKilledRunsStagingGoesWithTheNextRun) {
  const fs::path d = scratch("signals");
  fs::create_directories(d);
  const std::string slow = " --set sensor.resolution_px=[320,240] --set render.spp=256";
  auto staging = [&] {
    size_t n = 0;
    for (const auto& e : fs::directory_iterator(d)) n += e.path().filename().string().rfind(".out.camsim-", 0) == 0;
    return n;
  };
  for (const char* sig : {"TERM", "INT", "HUP", "KILL"}) {
    SCOPED_TRACE(sig);
    // Started in the background; signalled once its staging folder exists.
    const std::string cmd = "cd " + d.string() + " && (" + CAMSIM_EXE + " render --out out" + slow +
                            " 2>err.txt & p=$!; for i in $(seq 200); do ls -a | grep -q '^.out.camsim-' && break; "
                            "sleep 0.05; done; kill -" + sig + " $p; wait $p; echo $? > code.txt)";
    ASSERT_EQ(std::system(cmd.c_str()), 0);
    const int code = std::stoi(slurp(d / "code.txt"));
    EXPECT_FALSE(fs::exists(d / "out"));
    if (std::string(sig) == "KILL") {
      EXPECT_EQ(code, 137);
      EXPECT_EQ(staging(), 1u) << "SIGKILL cannot be caught: its staging folder stays";
      // The next run in the same folder removes it, as its process is gone.
      ASSERT_EQ(run("render --out " + (d / "other").string() + " --set sensor.resolution_px=[8,8] --set render.spp=1").code, 0);
      EXPECT_EQ(staging(), 0u);
    } else {
      const int number = std::string(sig) == "TERM" ? 15 : std::string(sig) == "INT" ? 2 : 1;
      EXPECT_EQ(code, 128 + number);
      EXPECT_EQ(staging(), 0u);
      EXPECT_NE(slurp(d / "err.txt").find(std::string("camsim: interrupted by SIG") + sig +
                                          "; removed 1 unfinished output folder"),
                std::string::npos)
          << slurp(d / "err.txt");
    }
  }
}
