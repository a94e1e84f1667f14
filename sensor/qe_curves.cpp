#include "sensor/qe_curves.h"

namespace camsim {

// Beyond 730 nm every curve follows silicon's collection efficiency 1 − exp(−α(λ)·d) for a
// d = 5 µm collection depth, with α(λ) from Green & Keevers, "Optical properties of intrinsic
// silicon at 300 K", Prog. Photovolt. 3, 189 (1995) (e.g. 1.50·10³ cm⁻¹ at 730 nm, 850 at 800,
// 306 at 900, 64 at 1000, 3.5 at 1100): 0.528 at 730 nm, 0.346 at 800, 0.142 at 900, 0.0315 at
// 1000, 0.0018 at 1100, nothing past the band gap (1150 nm). The mono curve is that shape scaled
// to its 0.6 at 730 nm. In the colour curves the dyes turn transparent above ~800 nm, so the
// three channels meet on 0.45 of it, the share a Bayer pixel's filter and microlens pass there.
Spectrum genericMonoQe() {
  return Spectrum(Spectrum::Tabulated{{380, 730, 760, 800, 850, 900, 950, 1000, 1050, 1100, 1150},
                                      {0.6, 0.6, 0.509, 0.393, 0.267, 0.161, 0.0858, 0.0358, 0.0092, 0.0020, 0.0}});
}

std::vector<Spectrum> genericColourQe() {
  return {Spectrum(Spectrum::Tabulated{{380, 450, 520, 560, 590, 610, 650, 700, 730, 800, 850, 900, 950, 1000, 1050, 1100, 1150},
                                       {0.02, 0.03, 0.05, 0.10, 0.35, 0.48, 0.45, 0.30, 0.20, 0.15, 0.120, 0.0725, 0.0386, 0.0161, 0.0041, 0.0009, 0.0}}),
          Spectrum(Spectrum::Tabulated{{380, 440, 480, 530, 570, 600, 650, 730, 800, 850, 900, 950, 1000, 1050, 1100, 1150},
                                       {0.03, 0.10, 0.35, 0.62, 0.50, 0.20, 0.06, 0.08, 0.10, 0.120, 0.0725, 0.0386, 0.0161, 0.0041, 0.0009, 0.0}}),
          Spectrum(Spectrum::Tabulated{{380, 420, 460, 490, 520, 560, 650, 730, 800, 850, 900, 950, 1000, 1050, 1100, 1150},
                                       {0.15, 0.45, 0.55, 0.42, 0.18, 0.04, 0.02, 0.06, 0.09, 0.120, 0.0725, 0.0386, 0.0161, 0.0041, 0.0009, 0.0}})};
}

}  // namespace camsim
