#include "render/memory_model.h"

#include <algorithm>

namespace camsim {

double estimatedFrameMemoryBytes(size_t pixels, int bands, bool adaptive) {
  double perPixel = (4.0 * bands + 32.0) + 24.0 + 4.0 + 2.0 + 4.0 + 15.0;
  if (adaptive) perPixel += 2.0 * (8.0 * bands + 49.0) + 8.0 + 4.0;
  return static_cast<double>(pixels) * perPixel;
}

double estimatedDiffractionBytes(int width, int height, int radius) {
  const double side = 2.0 * radius + 1.0;
  const double w = width + std::min(radius, width), h = height + std::min(radius, height);
  return 4.0 * side * side + 6.0 * 4.0 * w * h;
}

double diffractionKernelEvaluations(int nearCore, int core, int radius, bool polygon, int tailSub, int bands) {
  auto square = [](double r) { return (2.0 * r + 1.0) * (2.0 * r + 1.0); };
  const double R = radius, c = std::min<double>(core + 1, R), n = std::min<double>(nearCore, c);
  const double tail = polygon ? std::max(0.0, square(R) - square(c)) * tailSub * tailSub : 0.0;
  return (256.0 * square(n) + 16.0 * std::max(0.0, square(c) - square(n)) + tail) * bands;
}

}  // namespace camsim
