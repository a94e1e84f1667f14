// Input files: camsim opens only regular files within a size bound, so a FIFO cannot block it,
// /dev/zero cannot fill its memory, and a folder is not read as an empty file.
#pragma once

#include <cstdint>
#include <stdexcept>
#include <string>

namespace camsim {

/// \brief The file is missing, not a regular file, unreadable or too large. The message names
/// the path and the reason; callers add the key that named the file.
class InputFileError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// Size bounds by kind of file, in bytes.
constexpr uint64_t kMaxTextFileBytes = 64ull << 20;    ///< configs, sweep files, presets, MTL, JSON
constexpr uint64_t kMaxMeshFileBytes = 4ull << 30;     ///< OBJ meshes
constexpr uint64_t kMaxImageFileBytes = 4ull << 30;    ///< textures, EXR inputs

/// Checks that `path` names a readable regular file (symbolic links followed) of at most
/// `maxBytes`; returns its size. `what` ("config file", "mesh") begins the message.
uint64_t checkInputFile(const std::string& path, uint64_t maxBytes, const std::string& what);
/// checkInputFile, then the whole file as bytes (read through the descriptor opened, so the
/// file checked is the file read).
std::string readInputFile(const std::string& path, uint64_t maxBytes, const std::string& what);

}  // namespace camsim
