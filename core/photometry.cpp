#include "core/photometry.h"

#include "core/units.h"

namespace camsim {

double luminousEfficacy_lmPerW(const Spectrum& s, double min_nm, double max_nm) {
  const double radiant = s.integral(min_nm, max_nm);
  if (!(radiant > 0.0)) return 0.0;
  return units::kMaxLuminousEfficacy_lmPerW * s.weightedIntegral(min_nm, max_nm, cieY) / radiant;
}

BandValues photopicWeights(const WavelengthGrid& grid) {
  const Spectrum flat = Spectrum::constant(1.0);
  BandValues w(grid.bands());
  for (int b = 0; b < grid.bands(); ++b) {
    const double width = grid.upper_nm(b) - grid.lower_nm(b);
    w[b] = static_cast<float>(units::kMaxLuminousEfficacy_lmPerW *
                              flat.weightedIntegral(grid.lower_nm(b), grid.upper_nm(b), cieY) / width);
  }
  return w;
}

}  // namespace camsim
