// raw.dng: the raw frame as Adobe DNG 1.4 (libtiff), for raw converters (dcraw, LibRaw,
// Lightroom, RawTherapee) and pipelines that read camera raw files.
#pragma once

#include <array>
#include <string>

#include "sensor/sensor.h"
#include "sim/raw_preview.h"

namespace camsim {

/// \brief What a DNG says about its raw frame besides the DN.
struct DngDescription {
  Cfa cfa = Cfa::Mono;   ///< the pattern as seen from the frame's first pixel
  double blackLevel_DN = 0.0;
  std::array<double, 3> asShotNeutral{1.0, 1.0, 1.0};  ///< camera-space neutral (1/white-balance gains)
  /// ColorMatrix1: CIE XYZ (D65, Y = 1) → camera channels, scaled so the D65 white's largest
  /// camera value is 1 (Adobe's convention); CalibrationIlluminant1 is D65.
  std::array<std::array<double, 3>, 3> xyzToCamera{{{1, 0, 0}, {0, 1, 0}, {0, 0, 1}}};
  double exposureTime_s = 0.0;
  double analogueGain = 1.0;
  double isoSpeed = 0.0;  ///< EXIF ISOSpeedRatings and ISOSpeed (0: not written)
  std::string model;      ///< Model and UniqueCameraModel ("camsim " + model)
  std::string description;  ///< ImageDescription: the exposure and gain in words
};

/// \brief Writes `raw` as an uncompressed 16-bit DNG 1.4: a CFA (or, for mono, BlackIsZero)
/// image with BlackLevel, WhiteLevel (the ADC's top code), AsShotNeutral, ColorMatrix1 and its
/// CalibrationIlluminant1, and an EXIF directory with ExposureTime and the ISO speed.
/// Throws RunError when the file cannot be written.
void writeDng(const std::string& path, const RawFrame& raw, const DngDescription& d);

/// \brief The description of a frame of `sensor` with the colour rendering's white balance and
/// matrix (white balance gains g: AsShotNeutral = 1/g; ColorMatrix1 = diag(1/g)·M⁻¹·XYZ→sRGB).
DngDescription dngDescription(const Sensor& sensor, const WavelengthGrid& grid, const ColourRendering& cr);

/// \brief ISO 12232's saturation-based speed S_sat = 78 / H_sat of the sensor's most sensitive
/// channel under CIE D65: H_sat (lx·s at the focal plane) is the exposure whose mean
/// photo-charge reaches the smaller of the full well and the charge of the ADC's top code.
double saturationIsoSpeed(const Sensor& sensor, const WavelengthGrid& grid);

}  // namespace camsim
