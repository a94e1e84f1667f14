// Internal to the config parser: values several sections share — vectors, spectra,
// transforms, unit directions, file paths, and "exactly one of these quantities".
#pragma once

#include <glm/vec2.hpp>
#include <glm/vec3.hpp>
#include <string>
#include <vector>

#include "core/spectrum.h"
#include "scene/scene_desc.h"
#include "sim/config/reader.h"

namespace camsim::config {

inline glm::dvec3 v3(const std::array<double, 3>& a) { return {a[0], a[1], a[2]}; }
inline glm::dvec2 v2(const std::array<double, 2>& a) { return {a[0], a[1]}; }
inline std::array<double, 3> a3(const glm::dvec3& v) { return {v.x, v.y, v.z}; }
inline std::array<double, 2> a2(const glm::dvec2& v) { return {v.x, v.y}; }

/// Reflectance: a surface's (a table must cover the render's grid); Response: a sensor's QE or
/// filter transmittance (zero beyond its table); Emission: a relative emitted spectrum (zero beyond
/// its table; a constant is equal energy over the radiometric reference range only).
/// What a spectrum is: a reflectance (0–1), a response (0–1), an emission (relative shape), or an
/// optical constant (a conductor's n or k, 0–100). Reflectance and index tables must cover the grid.
enum class SpectrumUse { Reflectance, Response, Emission, Index, Coefficient };

/// The resolved-config form of a spectrum (for defaults, which have no YAML of their own).
json spectrumJson(const Spectrum& s);
/// number | {constant} | {blackbody_K} | {cie: D65|A} | {tabulated: [[nm, v], ...]} | {monochromatic_nm}
Spectrum parseSpectrum(const CNode& n, json& out, SpectrumUse use);
/// A spectrum-valued key: parsed when present, else the default `value` kept and recorded.
void spectrumKey(const CNode& n, json& out, SpectrumUse use, Spectrum& value);
/// A readable file named by node c, relative to the config's folder.
std::string resolvePath(const CNode& c, const std::string& file);
/// {translate_m, rotate_deg, scale}.
TransformDesc parseTransform(const CNode& n, json& out);
/// A non-zero 3-vector, normalised.
glm::dvec3 unitVector(MapReader& r, const std::string& key, const glm::dvec3& def);

/// \brief The one quantity given of several alternatives (power_W or power_lm, say).
struct Quantity {
  std::string key;
  double value = 0.0;
  CNode node;
};
/// Exactly one of `keys` (non-negative numbers), or a ConfigError naming the clash or the lack.
Quantity exactlyOneOf(MapReader& r, const CNode& parent, const std::vector<std::string>& keys);
/// The quantity in watts: a photometric one (lm, cd, lx, cd/m²) is divided by the luminous
/// efficacy of `shape` over the render's range; a radiometric one is returned as it is.
double inWatts(const Quantity& q, bool photometric, const Spectrum& shape);

}  // namespace camsim::config
