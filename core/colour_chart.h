// The 24-patch ColorChecker Classic as a reflectance chart: spectral reflectances measured by
// N. Ohta, "The Basis of Color Reproduction Engineering" (Corona, 1997), as transcribed in the
// colour-science library's "ColorChecker N Ohta" data set (BSD-3-Clause).
#pragma once

namespace camsim::chart {

inline constexpr int kPatches = 24;
inline constexpr int kSamples = 36;  ///< 380, 390, …, 730 nm (Ohta tabulates 380–780 nm every 5 nm)
inline constexpr double kStart_nm = 380.0, kStep_nm = 10.0;

struct Patch {
  const char* name;
  double reflectance[kSamples];
};

/// Row-major from the top-left of the chart as printed: dark skin … cyan, then the greys.
extern const Patch kColorCheckerOhta[kPatches];

}  // namespace camsim::chart
