// The irradiance image: the seam between the render stage, which makes it, and the sensor,
// which exposes it.
#pragma once

#include <cstddef>
#include <cstdint>
#include <vector>

namespace camsim {

/// \brief Focal-plane irradiance per band (W/m²) with per-pixel error and AOVs.
struct IrradianceImage {
  int width = 0, height = 0, bands = 0;
  std::vector<float> E;         ///< [(y·W + x)·bands + b], W/m² per band
  std::vector<float> variance;  ///< variance of the pixel's mean total irradiance, (W/m²)²
  std::vector<float> depth_m;   ///< along the optical axis, +inf where the ray escaped
  std::vector<float> normal;    ///< world normal xyz per pixel, 0 where the ray escaped
  std::vector<uint32_t> objectId, materialId;  ///< 0 = none, else index + 1
  std::vector<uint32_t> spp;    ///< samples per pixel, with adaptive sampling (else empty)

  size_t pixels() const { return static_cast<size_t>(width) * height; }
  float totalIrradiance(size_t pixel) const {
    float s = 0.0f;
    for (int b = 0; b < bands; ++b) s += E[pixel * bands + b];
    return s;
  }
};

}  // namespace camsim
