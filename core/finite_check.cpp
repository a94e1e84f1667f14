#include "core/finite_check.h"

#include <cmath>
#include <cstdio>

namespace camsim {

void requireFinite(const float* v, size_t n, int width, int channels, const std::string& stage, const std::string& what,
                   const std::string& hint) {
  size_t bad = 0, first = 0;
  for (size_t i = 0; i < n; ++i)
    if (!std::isfinite(v[i]) && bad++ == 0) first = i;
  if (bad == 0) return;
  const size_t pixel = first / static_cast<size_t>(channels);
  char buf[256];
  std::snprintf(buf, sizeof buf, " is not finite in %zu value%s (first: pixel (%zu, %zu), channel %zu = %g); ", bad,
                bad == 1 ? "" : "s", pixel % static_cast<size_t>(width), pixel / static_cast<size_t>(width),
                first % static_cast<size_t>(channels), static_cast<double>(v[first]));
  throw NonFiniteOutputError(stage + ": " + what + buf + hint);
}

}  // namespace camsim
