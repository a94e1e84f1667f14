// The sensor's outputs for people and tools: raw.png (16-bit DN) and a colour-managed preview
// (OpenCV demosaic, white balance, a colour matrix derived from the QE curves, sRGB).
#pragma once

#include <array>
#include <cstdint>
#include <string>
#include <vector>

#include "core/spectrum.h"
#include "sensor/sensor.h"

namespace camsim {

/// \brief Writes the DN as a 16-bit single-channel PNG with the DN in the low bits (no shift),
/// with an sBIT chunk (the ADC's bits) and tEXt chunks: "CFA" (the pattern seen from the frame's
/// first pixel: mono, RGGB, ...), "BlackLevel" and "WhiteLevel" (DN), "OpenCVBayerCode" (the
/// cv::COLOR_Bayer*2BGR code that demosaics it, absent for mono).
void writeRawPng(const std::string& path, const RawFrame& raw, const Sensor& sensor);

/// \brief The cv::COLOR_Bayer??2BGR code (and its name) that demosaics a frame of pattern c
/// into BGR; -1 and "" for mono. OpenCV names a pattern by the second row's second and third
/// pixels, so RGGB is OpenCV's "BG".
int openCvBayerToBgr(Cfa c, const char** name = nullptr);

/// \brief The colour rendering a preview uses, derived from the sensor's spectral response.
struct ColourRendering {
  std::array<double, 3> whiteBalance{1.0, 1.0, 1.0};  ///< gains on R, G, B for a D65 white
  std::array<std::array<double, 3>, 3> cameraToSrgb{{{1, 0, 0}, {0, 1, 0}, {0, 0, 1}}};
};
/// White balance for a perfect white under CIE D65, and the 3×3 least-squares matrix from
/// white-balanced camera RGB to linear sRGB over a set of smooth reflectances under D65.
ColourRendering colourRendering(const Sensor& sensor, const WavelengthGrid& grid);

/// \brief Writes preview.png: (DN − black)/(white − black) as captured (no auto exposure), then
/// demosaic (bilinear, OpenCV), white balance, colour matrix, sRGB transfer; grey for mono.
void writeRawPreview(const std::string& path, const RawFrame& raw, const Sensor& sensor,
                     const ColourRendering& cr);
/// The same picture in memory: H×W×3 bytes, rows top to bottom, B G R (OpenCV's order).
std::vector<uint8_t> rawPreviewBgr(const RawFrame& raw, const Sensor& sensor, const ColourRendering& cr);

}  // namespace camsim
