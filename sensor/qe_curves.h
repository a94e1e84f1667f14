// The quantum-efficiency curves a sensor has when its config gives none.
#pragma once

#include <vector>

#include "core/spectrum.h"

namespace camsim {

/// A generic monochrome front-illuminated CMOS sensor: QE 0.6 over 380–730 nm, then silicon's
/// near-infrared tail to its band gap (0.27 at 850 nm, 0.036 at 1000 nm, 0 from 1150 nm); zero below 380 nm.
Spectrum genericMonoQe();
/// \brief Generic R, G, B QE curves (colour filters included), shaped like a front-illuminated
/// CMOS sensor's datasheet curves: red peaking at 610 nm (0.48), green at 530 nm (0.62), blue
/// at 460 nm (0.55), meeting on silicon's near-infrared tail above 850 nm where the dyes pass
/// light (sensors need an IR-cut filter). The presets in configs/sensors/ carry measured ones.
std::vector<Spectrum> genericColourQe();

}  // namespace camsim
