#include "scene/light_units.h"

#include <cmath>

namespace camsim::light_units {

namespace {
constexpr double kPi = 3.14159265358979323846;
}

double pointSolidAngle_sr() { return 4.0 * kPi; }

double spotSolidAngle_sr(double innerAngle_rad, double outerAngle_rad) {
  return 2.0 * kPi * (1.0 - 0.5 * (std::cos(innerAngle_rad) + std::cos(outerAngle_rad)));
}

// Divisions are written as products with the reciprocal: the config has always converted so,
// and outputs stay bit-identical.
double intensityFromFlux(double flux, double solidAngle_sr) { return flux * (1.0 / solidAngle_sr); }

double intensityFromIlluminance(double illuminance, double distance_m) { return illuminance * (distance_m * distance_m); }

double radianceFromFlux(double flux, double area_m2) { return flux * (1.0 / (kPi * area_m2)); }

double sphereArea_m2(double radius_m) { return 4.0 * kPi * radius_m * radius_m; }

double rectangleArea_m2(const glm::dvec2& size_m, const glm::dvec3& scale) {
  return size_m.x * scale.x * size_m.y * scale.y;
}

}  // namespace camsim::light_units
