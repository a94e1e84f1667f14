// Each stage checks what it produces: a NaN or an infinity in an image is an error naming the
// stage and the probable key, never a value written to a file.
#pragma once

#include <cstddef>
#include <stdexcept>
#include <string>
#include <vector>

namespace camsim {

/// \brief A stage produced a value that is not finite. Extreme input causes it (the config's
/// bounds catch the rest), so camsim reports it as bad input (exit 2).
class NonFiniteOutputError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// Throws NonFiniteOutputError if any of `n` values (pixel-major, `channels` per pixel, rows of
/// `width` pixels) is NaN or infinite: "<stage>: <what> is not finite in N values (first: pixel
/// (x, y), channel c = v); <hint>".
void requireFinite(const float* v, size_t n, int width, int channels, const std::string& stage, const std::string& what,
                   const std::string& hint);
inline void requireFinite(const std::vector<float>& v, int width, int channels, const std::string& stage,
                          const std::string& what, const std::string& hint) {
  requireFinite(v.data(), v.size(), width, channels, stage, what, hint);
}

}  // namespace camsim
