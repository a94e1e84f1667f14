// Tabulated complex refractive indices of metals (scene/metals.cpp cites the sources).
#pragma once

#include <optional>
#include <string>

#include "core/spectrum.h"

namespace camsim {

/// \brief A metal's n(λ) and k(λ), linear between the table's wavelengths (nm).
struct MetalIndex {
  Spectrum n, k;
  const char* source;
};

/// The metal called `name` (Ag, Al, Au, Cu), or nothing.
std::optional<MetalIndex> tabulatedMetal(const std::string& name);
/// The names tabulatedMetal knows, for messages.
const char* tabulatedMetalNames();

}  // namespace camsim
