// Atomic output: files are written into a private staging folder beside the output folder, and
// the staging folder becomes the output folder in one rename when every file succeeded. A
// failed, interrupted or killed run leaves nothing behind; an existing folder is replaced as a
// whole (renameat2 RENAME_EXCHANGE), so nothing of a previous run survives into the new one.
#pragma once

#include <memory>
#include <string>
#include <vector>

#include "sim/errors.h"

namespace camsim {

/// \brief The output location cannot be used (a file in the way, not writable, another file
/// system, a name too long): a user error, found before any work is done.
class OutputLocationError : public ConfigError {
 public:
  using ConfigError::ConfigError;
};

/// \brief Writing or committing the outputs failed at run time (a full disk, say).
class OutputWriteError : public RunError {
 public:
  using RunError::RunError;
};

class OutputDir {
 public:
  enum class Mode {
    ReplaceFolder,  ///< the folder appears whole, replacing any earlier one, in one rename
    AddFiles,       ///< each file is renamed into an existing folder (a sweep's summary beside its points)
  };
  /// Checks the location and creates the staging folder; removes staging folders of processes
  /// that no longer exist. Throws OutputLocationError.
  explicit OutputDir(std::string dir, Mode mode = Mode::ReplaceFolder);
  ~OutputDir();  ///< removes the staging folder if commit() was not reached
  OutputDir(const OutputDir&) = delete;
  OutputDir& operator=(const OutputDir&) = delete;

  /// Path to write `name` to while staging.
  std::string stage(const std::string& name);
  /// Puts the staged outputs in place. Throws OutputWriteError.
  void commit();
  const std::string& dir() const { return dir_; }

 private:
  std::string dir_, staging_;
  Mode mode_;
  std::vector<std::string> names_;
  bool committed_ = false;
};

/// The output folder named by --out: errors are prefixed with "--out DIR: ".
std::unique_ptr<OutputDir> openOutputFolder(const std::string& dir);
void commitOutputFolder(OutputDir& out, const std::string& dir);

/// For the command line, called before any thread starts: SIGINT, SIGTERM and SIGHUP remove
/// every live staging folder, then the process exits with 128 + the signal's number.
void removeStagingOnSignals();

}  // namespace camsim
