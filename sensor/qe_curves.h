// The quantum-efficiency curves a sensor has when its config gives none.
#pragma once

#include <vector>

#include "core/spectrum.h"

namespace camsim {

/// A flat QE of 0.6: a generic monochrome CMOS sensor.
Spectrum genericMonoQe();
/// \brief Generic R, G, B QE curves (colour filters included), shaped like a front-illuminated
/// CMOS sensor's datasheet curves: red peaking at 610 nm (0.48), green at 530 nm (0.62), blue
/// at 460 nm (0.55). The presets in configs/sensors/ carry measured ones.
std::vector<Spectrum> genericColourQe();

}  // namespace camsim
