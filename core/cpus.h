// The CPUs this process may use: its affinity mask and its cgroup's CPU quota (a container's
// limit, a Slurm job's --cpus-per-task), so that the default thread count fits the machine the job
// was given rather than the machine's cores.
#pragma once

#include <string>

namespace camsim {

/// \brief What the process may run on.
struct CpuBudget {
  int affinity = 1;    ///< CPUs in the affinity mask (sched_getaffinity)
  double quota = 0.0;  ///< the cgroup's CPU quota in CPUs (quota/period), 0 when unlimited
  int usable = 1;      ///< min(affinity, ⌈quota⌉), at least 1
};

/// The process's budget, read once (affinity from the kernel, the quota from /proc/self/cgroup and
/// the cgroup files under /sys/fs/cgroup, v1 or v2).
const CpuBudget& cpuBudget();

/// The CPU quota, in CPUs, of the cgroup that /proc/self/cgroup's text `procSelfCgroup` names,
/// with the cgroup file systems mounted under `sysfsRoot` (normally /sys/fs/cgroup): the least of
/// the quotas on its path from the group up to the root (cgroup v2 cpu.max, or v1
/// cpu.cfs_quota_us over cpu.cfs_period_us). 0 when no level sets one.
double cgroupCpuQuota(const std::string& sysfsRoot, const std::string& procSelfCgroup);

/// \brief Worker threads for a request: `requested` ≤ 0 means the default, every usable CPU;
/// more than the usable CPUs is capped to them (`capped` says so).
struct ThreadChoice {
  int threads = 1;
  int requested = 0;
  bool capped = false;
};
ThreadChoice chooseThreads(int requested);
/// chooseThreads(requested).threads: what a task arena is built with.
inline int usableThreads(int requested) { return chooseThreads(requested).threads; }

}  // namespace camsim
