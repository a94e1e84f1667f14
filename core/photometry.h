// Photometric ↔ radiometric conversion with the CIE photopic curve V(λ) and 683 lm/W.
#pragma once

#include "core/spectrum.h"

namespace camsim {

/// \brief Luminous efficacy of radiation with spectral shape S over [min, max] nm, in lm/W:
/// K = 683·∫V(λ)S(λ)dλ / ∫S(λ)dλ. A line at 555 nm gives 683 lm/W.
double luminousEfficacy_lmPerW(const Spectrum& s, double min_nm, double max_nm);

/// \brief Per-band weights w_b = 683·V̄_b (band average of V): Y = Σ_b w_b·E_b turns band
/// irradiance (W/m²) into illuminance (lx), assuming a flat spectrum within each band.
BandValues photopicWeights(const WavelengthGrid& grid);

}  // namespace camsim
