// Physical constants (CODATA 2018, exact SI values) and the unit conversions used at parse time.
#pragma once

namespace camsim::units {

inline constexpr double kPlanck_Js = 6.62607015e-34;
inline constexpr double kSpeedOfLight_mps = 299792458.0;
inline constexpr double kBoltzmann_JpK = 1.380649e-23;
/// Luminous efficacy of 540 THz radiation (the SI definition of the candela), lm/W.
inline constexpr double kMaxLuminousEfficacy_lmPerW = 683.0;
inline constexpr double kPi = 3.14159265358979323846;

inline constexpr double mmToM(double mm) { return mm * 1e-3; }
inline constexpr double umToM(double um) { return um * 1e-6; }
inline constexpr double degToRad(double deg) { return deg * kPi / 180.0; }

}  // namespace camsim::units
