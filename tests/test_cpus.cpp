// The CPUs a job may use: cgroup quotas read from file trees the tests write (v2, v1, the hybrid
// layout, a container's namespaced path), and the command line under `taskset -c 0`: --threads 2
// is capped to 1 without TBB's warning, and metadata says so.
#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>

#include "core/cpus.h"
#include "test_util.h"

namespace camsim {
namespace {

namespace fs = std::filesystem;

void put(const fs::path& p, const std::string& text) {
  fs::create_directories(p.parent_path());
  std::ofstream(p) << text;
}

}  // namespace

TEST(Cpus, CgroupV2QuotaIsTheLeastOnThePathToTheRoot) {
  const fs::path root = test::tempDir("cpus", "v2");
  put(root / "cgroup.controllers", "cpu memory\n");
  put(root / "cpu.max", "max 100000\n");  // the root sets none
  put(root / "slurm/job_7/cpu.max", "150000 100000\n");
  put(root / "slurm/job_7/step_0/cpu.max", "max 100000\n");
  EXPECT_DOUBLE_EQ(cgroupCpuQuota(root.string(), "0::/slurm/job_7/step_0\n"), 1.5);
  // A tighter child wins over its parent.
  put(root / "slurm/job_7/step_0/cpu.max", "50000 100000\n");
  EXPECT_DOUBLE_EQ(cgroupCpuQuota(root.string(), "0::/slurm/job_7/step_0\n"), 0.5);
  // No quota anywhere: 0 (unlimited).
  EXPECT_DOUBLE_EQ(cgroupCpuQuota(root.string(), "0::/\n"), 0.0);
  // A malformed file is no quota, not a crash.
  put(root / "odd/cpu.max", "lots\n");
  EXPECT_DOUBLE_EQ(cgroupCpuQuota(root.string(), "0::/odd\n"), 0.0);
}

TEST(Cpus, CgroupV1AndTheHybridLayout) {
  const fs::path root = test::tempDir("cpus", "v1");
  put(root / "cpu,cpuacct/cpu.cfs_quota_us", "-1\n");
  put(root / "cpu,cpuacct/cpu.cfs_period_us", "100000\n");
  put(root / "cpu,cpuacct/docker/abc/cpu.cfs_quota_us", "200000\n");
  put(root / "cpu,cpuacct/docker/abc/cpu.cfs_period_us", "100000\n");
  const std::string self = "12:memory:/docker/abc\n4:cpu,cpuacct:/docker/abc\n0::/\n";
  EXPECT_DOUBLE_EQ(cgroupCpuQuota(root.string(), self), 2.0);
  // Inside the container the mount shows its own group as the root: the path is not there.
  const fs::path inside = test::tempDir("cpus", "v1_inside");
  put(inside / "cpu/cpu.cfs_quota_us", "300000\n");
  put(inside / "cpu/cpu.cfs_period_us", "100000\n");
  EXPECT_DOUBLE_EQ(cgroupCpuQuota(inside.string(), "3:cpu:/docker/abc\n"), 3.0);
  // The hybrid layout: v1 controllers and the v2 hierarchy under unified/.
  put(root / "unified/job/cpu.max", "100000 100000\n");
  EXPECT_DOUBLE_EQ(cgroupCpuQuota(root.string(), "4:cpu,cpuacct:/\n0::/job\n"), 1.0);
}

TEST(Cpus, TheDefaultIsEveryUsableCpuAndMoreIsCapped) {
  const CpuBudget& b = cpuBudget();
  EXPECT_GE(b.usable, 1);
  EXPECT_LE(b.usable, b.affinity);
  EXPECT_EQ(chooseThreads(0).threads, b.usable);
  EXPECT_FALSE(chooseThreads(0).capped);
  EXPECT_EQ(chooseThreads(1).threads, 1);
  const ThreadChoice many = chooseThreads(b.usable + 7);
  EXPECT_EQ(many.threads, b.usable);
  EXPECT_TRUE(many.capped);
}

TEST(Cpus, UnderTasksetOneCpuThreadsAreCappedSilentlyAndReported) {
  // taskset (util-linux) pins the child to CPU 0: `--threads 2` runs 1 thread, stderr stays
  // empty (TBB warned "The number of workers is currently limited to 0" before), and metadata
  // gives the request, the cap and the budget.
  if (std::system("taskset -c 0 true >/dev/null 2>&1") != 0) GTEST_SKIP() << "no taskset";
  const fs::path out = test::tempDir("cpus", "taskset") / "out";
  const fs::path err = out.parent_path() / "stderr.txt";
  const std::string cmd = "taskset -c 0 " + std::string(CAMSIM_EXE) + " render --out " + out.string() +
                          " --threads 2 --set sensor.resolution_px=[32,24] --set render.spp=2 >/dev/null 2>" + err.string();
  const int status = std::system(cmd.c_str());
  ASSERT_TRUE(WIFEXITED(status));
  EXPECT_EQ(WEXITSTATUS(status), 0);
  EXPECT_EQ(test::slurp(err), "");
  const nlohmann::json m = nlohmann::json::parse(test::slurp(out / "metadata.json"));
  const nlohmann::json& s = m.at("sampling");
  EXPECT_EQ(s.at("threads"), 1);
  EXPECT_EQ(s.at("threads_requested"), 2);
  EXPECT_EQ(s.at("threads_capped"), true);
  EXPECT_EQ(s.at("cpus").at("affinity"), 1);
  EXPECT_EQ(s.at("cpus").at("usable"), 1);
}

}  // namespace camsim
