#include "render/accumulator.h"

namespace camsim {

Accumulator::Accumulator(size_t pixels, int bands, bool trackElectrons)
    : sum(pixels * bands, 0.0), welford(pixels), active(pixels, 1) {
  if (trackElectrons) electrons.assign(pixels, Welford{});
}

void Accumulator::resolve(IrradianceImage& img) const {
  const int nb = img.bands;
  for (size_t p = 0; p < img.pixels(); ++p) {
    const int k = welford[p].n;
    for (int b = 0; b < nb; ++b) img.E[p * nb + b] = k > 0 ? static_cast<float>(sum[p * nb + b] / k) : 0.0f;
    img.variance[p] = k > 1 ? static_cast<float>(welford[p].m2 / (k - 1.0) / k) : 0.0f;
  }
}

}  // namespace camsim
