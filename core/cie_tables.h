// CIE tables sampled every 5 nm from 380 nm to 780 nm (81 entries), from CIE 015:2018.
#pragma once

namespace camsim::cie {
inline constexpr int kTableSize = 81;
inline constexpr double kTableStart_nm = 380.0;
inline constexpr double kTableStep_nm = 5.0;
extern const double kX[kTableSize];
extern const double kY[kTableSize];
extern const double kZ[kTableSize];
extern const double kD65[kTableSize];
}  // namespace camsim::cie
