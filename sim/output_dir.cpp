#include "sim/output_dir.h"

#include <fcntl.h>
#include <pthread.h>
#include <signal.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <climits>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <mutex>
#include <set>
#include <thread>

namespace camsim {

namespace fs = std::filesystem;

namespace {

// The staging folders of this process that exist now, for the signal handler thread.
std::mutex liveMutex;
std::set<std::string>& live() {
  static std::set<std::string> s;
  return s;
}

// Folders already searched for stale staging folders by this process (a sweep stages thousands
// of points in one folder).
std::set<std::string>& swept() {
  static std::set<std::string> s;
  return s;
}

constexpr const char* kTag = ".camsim-";

// Removes ".<name>.camsim-<pid>" folders in `parent` whose process no longer exists.
void removeStaleStaging(const fs::path& parent) {
  {
    std::lock_guard<std::mutex> lock(liveMutex);
    if (!swept().insert(parent.string()).second) return;
  }
  std::error_code ec;
  for (fs::directory_iterator it(parent, ec), end; !ec && it != end; it.increment(ec)) {
    const std::string name = it->path().filename().string();
    if (name.empty() || name[0] != '.') continue;
    const auto tag = name.rfind(kTag);
    if (tag == std::string::npos) continue;
    const std::string digits = name.substr(tag + std::strlen(kTag));
    if (digits.empty() || digits.find_first_not_of("0123456789") != std::string::npos || digits.size() > 9) continue;
    const long pid = std::stol(digits);
    if (pid <= 0 || pid == ::getpid()) continue;
    std::error_code rm;
    if (::kill(static_cast<pid_t>(pid), 0) != 0 && errno == ESRCH) fs::remove_all(it->path(), rm);
  }
}

// Whether an existing folder may be replaced: empty, or holding what a camsim run writes.
bool looksLikeCamsimOutput(const fs::path& d) {
  std::error_code ec;
  if (fs::is_empty(d, ec)) return true;
  for (const char* marker : {"metadata.json", "failed.json", "emva.json", "convergence.csv", "irradiance.exr"})
    if (fs::is_regular_file(d / marker, ec)) return true;
  return false;
}

dev_t deviceOf(const fs::path& p) {
  struct stat st {};
  return ::stat(p.c_str(), &st) == 0 ? st.st_dev : 0;
}

}  // namespace

OutputDir::OutputDir(std::string dir, Mode mode) : dir_(std::move(dir)), mode_(mode) {
  if (dir_.empty()) throw OutputLocationError("the output folder's name is empty");
  std::error_code ec;
  // Symbolic links in the existing part of the path are followed: the folder is replaced where
  // it really is, and the staging folder sits on that file system.
  fs::path d = fs::weakly_canonical(fs::absolute(dir_), ec);
  if (ec) d = fs::absolute(dir_).lexically_normal();
  if (d.filename().empty()) d = d.parent_path();
  if (d == d.root_path()) throw OutputLocationError("the output folder cannot be the root folder");
  if (fs::is_symlink(fs::symlink_status(d, ec)))
    throw OutputLocationError("'" + d.string() + "' is a symbolic link that leads nowhere (dangling, or a loop)");
  const std::string name = d.filename().string();
  const std::string stagingName = "." + name + kTag + std::to_string(::getpid());
  if (stagingName.size() > NAME_MAX)
    throw OutputLocationError("the folder name is too long (" + std::to_string(name.size()) +
                              " bytes; at most " + std::to_string(NAME_MAX - 20) + ")");
  if (d.string().size() + 32 > PATH_MAX) throw OutputLocationError("the path is too long");
  // The nearest folder that exists holds the staging folder, so that a failed run creates
  // nothing (not even the parents of DIR); it must be a writable folder.
  fs::path base = d.parent_path();
  while (!fs::exists(fs::symlink_status(base, ec)) && base != base.parent_path()) base = base.parent_path();
  if (!fs::is_directory(base, ec))
    throw OutputLocationError("'" + base.string() + "' is not a folder, so '" + d.string() + "' cannot be created in it");
  if (::access(base.c_str(), W_OK | X_OK) != 0)
    throw OutputLocationError("the folder '" + base.string() + "' is not writable: " + std::strerror(errno));
  const fs::file_status st = fs::status(d, ec);
  if (fs::exists(st)) {
    if (!fs::is_directory(st)) throw OutputLocationError("'" + d.string() + "' exists and is not a folder");
    if (mode_ == Mode::ReplaceFolder && !looksLikeCamsimOutput(d))
      throw OutputLocationError("the folder '" + d.string() +
                                "' exists and holds no camsim output (no metadata.json); refusing to replace it");
    if (mode_ == Mode::AddFiles && ::access(d.c_str(), W_OK | X_OK) != 0)
      throw OutputLocationError("the folder '" + d.string() + "' is not writable: " + std::strerror(errno));
  }
  removeStaleStaging(base);
  staging_ = (base / stagingName).string();
  fs::remove_all(staging_, ec);
  if (!fs::create_directory(staging_, ec) || ec)
    throw OutputLocationError("cannot create a staging folder in '" + base.string() + "': " + ec.message());
  {
    std::lock_guard<std::mutex> lock(liveMutex);
    live().insert(staging_);
  }
  if (fs::exists(st) && deviceOf(d) != deviceOf(staging_)) {
    fs::remove_all(staging_, ec);
    throw OutputLocationError("'" + d.string() + "' is on another file system than its parent (a mount point?), "
                              "so it cannot be replaced in one rename");
  }
  dir_ = d.string();
}

OutputDir::~OutputDir() {
  std::error_code ec;
  if (!committed_) fs::remove_all(staging_, ec);
  std::lock_guard<std::mutex> lock(liveMutex);
  live().erase(staging_);
}

std::string OutputDir::stage(const std::string& name) {
  names_.push_back(name);
  const fs::path p = fs::path(staging_) / name;
  // A name in a subfolder (a rig camera's "left/raw.png"): the subfolder is staged too.
  if (name.find('/') != std::string::npos) {
    std::error_code ec;
    fs::create_directories(p.parent_path(), ec);
    if (ec) throw OutputWriteError("cannot create '" + p.parent_path().string() + "': " + ec.message());
  }
  return p.string();
}

void OutputDir::commit() {
  std::error_code ec;
  const fs::path d(dir_);
  fs::create_directories(mode_ == Mode::AddFiles ? d : d.parent_path(), ec);
  if (ec) throw OutputWriteError("cannot create '" + dir_ + "': " + ec.message());
  if (mode_ == Mode::AddFiles) {
    for (const auto& n : names_) {
      fs::rename(fs::path(staging_) / n, d / n, ec);
      if (ec) throw OutputWriteError("cannot move '" + n + "' into '" + dir_ + "': " + ec.message());
    }
  } else if (::rename(staging_.c_str(), dir_.c_str()) != 0) {
    // DIR exists (ENOTEMPTY/EEXIST; an empty one is replaced by rename itself): swap the two
    // folders in one step, then remove the old one, now under the staging name.
    if (errno != ENOTEMPTY && errno != EEXIST)
      throw OutputWriteError("cannot rename the staging folder to '" + dir_ + "': " + std::strerror(errno));
    if (::renameat2(AT_FDCWD, staging_.c_str(), AT_FDCWD, dir_.c_str(), RENAME_EXCHANGE) != 0)
      throw OutputWriteError("cannot replace '" + dir_ + "' (renameat2 RENAME_EXCHANGE): " + std::strerror(errno));
  }
  committed_ = true;
  fs::remove_all(staging_, ec);  // the old folder, after an exchange; nothing otherwise
}

std::unique_ptr<OutputDir> openOutputFolder(const std::string& dir) {
  try {
    return std::make_unique<OutputDir>(dir);
  } catch (const OutputLocationError& e) {
    throw OutputLocationError("--out " + dir + ": " + e.what());
  }
}

void commitOutputFolder(OutputDir& out, const std::string& dir) {
  try {
    out.commit();
  } catch (const OutputWriteError& e) {
    throw OutputWriteError("--out " + dir + ": " + e.what());
  }
}

void removeStagingOnSignals() {
  sigset_t set;
  sigemptyset(&set);
  sigaddset(&set, SIGINT);
  sigaddset(&set, SIGTERM);
  sigaddset(&set, SIGHUP);
  // Blocked here, so in every thread started later; one thread takes them with sigwait and
  // cleans up outside signal context, where removing folders is safe.
  pthread_sigmask(SIG_BLOCK, &set, nullptr);
  std::thread([set] {
    int sig = 0;
    while (sigwait(&set, &sig) != 0) {
    }
    size_t removed = 0;
    {
      std::lock_guard<std::mutex> lock(liveMutex);
      for (const auto& s : live()) {
        std::error_code ec;
        for (int attempt = 0; attempt < 3 && fs::exists(s, ec); ++attempt) fs::remove_all(s, ec);
        ++removed;
      }
    }
    std::fprintf(stderr, "camsim: interrupted by %s; removed %zu unfinished output folder%s\n",
                 sig == SIGINT ? "SIGINT" : sig == SIGTERM ? "SIGTERM" : "SIGHUP", removed, removed == 1 ? "" : "s");
    std::fflush(stderr);
    ::_exit(128 + sig);
  }).detach();
}

}  // namespace camsim
