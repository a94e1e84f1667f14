#include "render/memory_model.h"

namespace camsim {

double estimatedFrameMemoryBytes(size_t pixels, int bands) {
  const double perPixel = 2.0 * (4.0 * bands + 32.0) + 2.0 + 4.0 + 15.0;
  return static_cast<double>(pixels) * perPixel;
}

double estimatedDiffractionBytes(int width, int height, int radius) {
  const double side = 2.0 * radius + 1.0;
  return 4.0 * side * side + 6.0 * 4.0 * (static_cast<double>(width) + radius) * (static_cast<double>(height) + radius);
}

double diffractionKernelEvaluations(int radius, int bands) {
  const double side = 2.0 * radius + 1.0;
  return 16.0 * side * side * bands;
}

}  // namespace camsim
