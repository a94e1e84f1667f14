#include "render/memory_model.h"

namespace camsim {

double estimatedFrameMemoryBytes(size_t pixels, int bands) {
  const double perPixel = 2.0 * (4.0 * bands + 32.0) + 2.0 + 4.0 + 15.0;
  return static_cast<double>(pixels) * perPixel + 256.0 * 1048576.0;
}

}  // namespace camsim
