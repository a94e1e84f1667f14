#include "core/cpus.h"

#include <sched.h>

#include <algorithm>
#include <cmath>
#include <fstream>
#include <sstream>
#include <vector>

namespace camsim {

namespace {

std::string slurp(const std::string& path) {
  std::ifstream f(path);
  if (!f) return {};
  std::stringstream ss;
  ss << f.rdbuf();
  return ss.str();
}

bool exists(const std::string& path) { return static_cast<bool>(std::ifstream(path)); }

// A group's quota in CPUs, 0 when it sets none: v2's "quota period" or "max period", v1's pair.
double levelQuota(const std::string& dir, bool v2) {
  if (v2) {
    std::istringstream in(slurp(dir + "/cpu.max"));
    std::string quota;
    double period = 0.0;
    if (!(in >> quota >> period) || quota == "max" || !(period > 0.0)) return 0.0;
    try {
      const double q = std::stod(quota);
      return q > 0.0 ? q / period : 0.0;
    } catch (...) {
      return 0.0;
    }
  }
  std::istringstream qs(slurp(dir + "/cpu.cfs_quota_us")), ps(slurp(dir + "/cpu.cfs_period_us"));
  double q = 0.0, p = 0.0;
  if (!(qs >> q) || !(ps >> p) || !(q > 0.0) || !(p > 0.0)) return 0.0;
  return q / p;
}

// The least quota from `dir` up to `root` (each ancestor may limit the group).
double pathQuota(const std::string& root, std::string path, bool v2) {
  double least = 0.0;
  for (;;) {
    const double q = levelQuota(root + path, v2);
    if (q > 0.0) least = least > 0.0 ? std::min(least, q) : q;
    if (path.empty() || path == "/") break;
    const size_t slash = path.find_last_of('/');
    path = slash == std::string::npos || slash == 0 ? std::string() : path.substr(0, slash);
  }
  return least;
}

}  // namespace

double cgroupCpuQuota(const std::string& sysfsRoot, const std::string& procSelfCgroup) {
  std::istringstream lines(procSelfCgroup);
  std::string line;
  double least = 0.0;
  const auto take = [&](double q) {
    if (q > 0.0) least = least > 0.0 ? std::min(least, q) : q;
  };
  while (std::getline(lines, line)) {
    // "hierarchy-ID:controller-list:path"
    const size_t a = line.find(':'), b = a == std::string::npos ? a : line.find(':', a + 1);
    if (b == std::string::npos) continue;
    const std::string controllers = line.substr(a + 1, b - a - 1), path = line.substr(b + 1);
    if (controllers.empty()) {
      // v2: the unified hierarchy, mounted at the root or (hybrid) under unified/.
      const std::string root = exists(sysfsRoot + "/cgroup.controllers") ? sysfsRoot : sysfsRoot + "/unified";
      take(pathQuota(root, path == "/" ? "" : path, true));
      continue;
    }
    std::vector<std::string> names;
    std::istringstream cs(controllers);
    for (std::string c; std::getline(cs, c, ',');) names.push_back(c);
    if (std::find(names.begin(), names.end(), "cpu") == names.end()) continue;
    // v1: the cpu controller's mount (cpu, or a joint cpu,cpuacct); inside a container the path
    // may name the host's group while the mount shows the container's as its root.
    for (const std::string& mount : {sysfsRoot + "/cpu", sysfsRoot + "/cpu,cpuacct", sysfsRoot + "/" + controllers}) {
      if (!exists(mount + "/cpu.cfs_quota_us")) continue;
      const std::string p = path == "/" ? "" : path;
      take(exists(mount + p + "/cpu.cfs_quota_us") ? pathQuota(mount, p, false) : levelQuota(mount, false));
      break;
    }
  }
  return least;
}

const CpuBudget& cpuBudget() {
  static const CpuBudget budget = [] {
    CpuBudget b;
    cpu_set_t set;
    CPU_ZERO(&set);
    b.affinity = sched_getaffinity(0, sizeof(set), &set) == 0 ? std::max(1, CPU_COUNT(&set)) : 1;
    b.quota = cgroupCpuQuota("/sys/fs/cgroup", slurp("/proc/self/cgroup"));
    b.usable = b.affinity;
    if (b.quota > 0.0) b.usable = std::clamp(static_cast<int>(std::ceil(b.quota - 1e-9)), 1, b.affinity);
    return b;
  }();
  return budget;
}

ThreadChoice chooseThreads(int requested) {
  ThreadChoice c;
  c.requested = requested;
  const int usable = cpuBudget().usable;
  c.threads = requested > 0 ? std::min(requested, usable) : usable;
  c.capped = requested > usable;
  return c;
}

}  // namespace camsim
