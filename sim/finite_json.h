// Metadata is checked before it is written: nlohmann::json writes NaN and infinities as null,
// which would hide a broken number in a file that looks fine.
#pragma once

#include <nlohmann/json_fwd.hpp>
#include <string>

namespace camsim {

/// Throws NonFiniteOutputError naming `file` and the first non-finite number's path in `j`.
void requireFiniteJson(const nlohmann::json& j, const std::string& file);

}  // namespace camsim
