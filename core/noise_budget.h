// The noise budget as data: what the render stage needs of the sensor to sample until its own
// error is a small fraction of the sensor's temporal noise, without knowing the sensor.
#pragma once

#include <array>
#include <vector>

#include "core/spectrum.h"

namespace camsim {

/// \brief Per pixel and channel, the expected electrons per unit band irradiance and the noise
/// floor, computed by the sensor (Sensor::noiseBudget). A pixel has converged when the
/// render's standard error in electrons is at most `fraction`·√(μe + μd + σr²).
struct NoiseBudget {
  double fraction = 0.0;  ///< render std. error / temporal noise; 0: no budget
  /// Channel of image pixel (x, y): channelTile[(y & 1)·2 + (x & 1)] (the CFA as the image sees it).
  std::array<int, 4> channelTile{0, 0, 0, 0};
  std::vector<BandValues> electronsPerIrradiance;  ///< per channel: e⁻ per (W/m²) in each band
  double darkElectrons = 0.0;    ///< mean dark electrons per pixel in the exposure
  double readVariance_e2 = 0.0;  ///< σr², 0 when read noise is off

  bool enabled() const { return fraction > 0.0; }
  const BandValues& weightsAt(int x, int y) const { return electronsPerIrradiance[channelTile[(y & 1) * 2 + (x & 1)]]; }
};

}  // namespace camsim
