// preview.png: a tone-mapped sRGB picture of the focal-plane irradiance, for people.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "core/spectrum.h"
#include "core/irradiance_image.h"

namespace camsim {

/// \brief Spectral bands → CIE XYZ (1931 2°) → linear sRGB → auto-exposure (log-average
/// luminance to 0.18) → Reinhard tone curve → sRGB transfer → 8-bit PNG. A one-band (grey)
/// image is shown as grey.
void writePreviewPng(const std::string& path, const IrradianceImage& img, const WavelengthGrid& grid);
/// The same picture in memory: H×W×3 bytes, rows top to bottom, B G R (OpenCV's order).
std::vector<uint8_t> previewBgr(const IrradianceImage& img, const WavelengthGrid& grid);

}  // namespace camsim
