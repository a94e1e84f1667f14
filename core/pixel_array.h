// The pixel array: one description of the pixels, shared by the optics (where rays start) and
// the sensor (what each pixel integrates): resolution, pitch per axis, fill factor and the
// region of interest's place on the full sensor.
#pragma once

#include <cstddef>
#include <cstdint>

namespace camsim {

/// \brief The sensor's pixels. The full array is `width` × `height` pixels of pitch
/// (pitchX_m, pitchY_m); a region of interest (roiWidth > 0) is the part that is read out and
/// rendered. Everything keyed by pixel (random numbers, the CFA phase, the fixed pattern)
/// follows the full array's coordinates, so the frame of a region equals the crop of the full
/// frame.
struct PixelArray {
  int width = 640;
  int height = 480;
  double pitchX_m = 3.45e-6;
  double pitchY_m = 3.45e-6;
  double fillFactor = 1.0;  ///< active (light-sensitive) fraction of the pixel, a centred square
  int roiX0 = 0, roiY0 = 0, roiWidth = 0, roiHeight = 0;  ///< 0 size: the whole array

  bool hasRoi() const { return roiWidth > 0; }
  /// Size of the image that is read out: the region of interest, or the whole array.
  int imageWidth() const { return hasRoi() ? roiWidth : width; }
  int imageHeight() const { return hasRoi() ? roiHeight : height; }
  size_t imagePixels() const { return static_cast<size_t>(imageWidth()) * imageHeight(); }
  /// Pixel area A = pitchX·pitchY (m²), as the sensor's photon count takes it.
  double pixelArea_m2() const { return pitchX_m * pitchY_m; }
  /// The full array's index of image pixel (x, y): the key of its random numbers.
  uint64_t keyOf(int x, int y) const {
    return static_cast<uint64_t>(y + roiY0) * static_cast<uint64_t>(width) + static_cast<uint64_t>(x + roiX0);
  }
};

}  // namespace camsim
