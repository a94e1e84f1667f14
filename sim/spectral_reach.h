// Where a scene's signal lies in wavelength: the sensor's response (QE × IR-cut × lens transmittance × λ,
// photons per watt) times each emitter's spectrum. Chooses the automatic wavelength grid's upper edge and
// tells metadata how much of the signal a grid leaves out.
#pragma once

#include <string>
#include <vector>

#include "scene/scene_desc.h"
#include "sensor/sensor.h"

namespace camsim {

/// Wavelengths searched for signal, nm: below silicon's UV cut and beyond its band gap.
inline constexpr double kReachMin_nm = 200.0, kReachMax_nm = 2500.0;

/// \brief The share of the signal a grid [lo, hi] leaves out, per sensor channel: for each
/// emitter (light or emissive material), ∫ outside R_c·S / ∫ over [200, 2500] nm R_c·S with
/// R_c = QE_c·T_IR·T_lens·λ, reflectances taken as flat (they are not known beyond their tables); the
/// largest over the emitters, and which emitter it is.
struct SignalOutside {
  std::vector<double> fraction;   ///< per channel
  std::vector<std::string> worst;  ///< per channel: the emitter's config key, "" when none
};
SignalOutside signalOutsideGrid(const SceneDesc& scene, const SensorDesc& sensor, const Spectrum& lens, double lo_nm, double hi_nm);

/// Relative signal an automatic grid may leave beyond its upper edge, per emitter and channel.
inline constexpr double kAutoGridTolerance = 1e-3;

/// \brief The automatic grid's upper edge: the smallest reference_max + k·step (k ≥ 0) that
/// leaves at most kAutoGridTolerance of every emitter's signal in every channel beyond it, at most
/// `limit_nm`.
double automaticWavelengthMax(const SceneDesc& scene, const SensorDesc& sensor, const Spectrum& lens,
                              double reference_max_nm, double step_nm, double limit_nm);

}  // namespace camsim
