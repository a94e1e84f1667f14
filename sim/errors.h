// The two kinds of failure main() reports, each in one line: the user's input (exit 2) and the
// run itself (exit 1: a full disk, a failed write). Anything else is an internal error.
#pragma once

#include <stdexcept>

namespace camsim {

/// \brief A user error in the config or the command line: the message is one line that names
/// file:line:column and the key path. main() prints it and exits with code 2.
class ConfigError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// \brief A failure of the run that the input did not cause (writing to a full disk, say).
/// main() prints it and exits with code 1.
class RunError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

}  // namespace camsim
