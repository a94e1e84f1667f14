#include "sensor/qe_curves.h"

namespace camsim {

Spectrum genericMonoQe() { return Spectrum::constant(0.6); }

std::vector<Spectrum> genericColourQe() {
  return {Spectrum(Spectrum::Tabulated{{380, 450, 520, 560, 590, 610, 650, 700, 730}, {0.02, 0.03, 0.05, 0.10, 0.35, 0.48, 0.45, 0.30, 0.20}}),
          Spectrum(Spectrum::Tabulated{{380, 440, 480, 530, 570, 600, 650, 730}, {0.03, 0.10, 0.35, 0.62, 0.50, 0.20, 0.06, 0.08}}),
          Spectrum(Spectrum::Tabulated{{380, 420, 460, 490, 520, 560, 650, 730}, {0.15, 0.45, 0.55, 0.42, 0.18, 0.04, 0.02, 0.06}})};
}

}  // namespace camsim
