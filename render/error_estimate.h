// The render's own error estimate, from the per-pixel variance of the mean.
#pragma once

#include "core/irradiance_image.h"
#include "render/sampling.h"

namespace camsim {

/// Fills stats' mean and 95th-percentile relative standard error over the pixels with signal,
/// and that of the frame's total irradiance. The sample variance of the mean is conservative
/// for stratified samples, which vary less than independent ones.
void summariseError(const IrradianceImage& img, RenderStats& stats);

}  // namespace camsim
