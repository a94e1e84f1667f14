#include "sim/finite_json.h"

#include <cmath>
#include <nlohmann/json.hpp>

#include "core/finite_check.h"

namespace camsim {

namespace {

bool findNonFinite(const nlohmann::json& j, std::string& path) {
  if (j.is_number_float()) return !std::isfinite(j.get<double>());
  if (j.is_object()) {
    for (auto it = j.begin(); it != j.end(); ++it) {
      std::string sub = path.empty() ? it.key() : path + "." + it.key();
      if (findNonFinite(it.value(), sub)) {
        path = sub;
        return true;
      }
    }
  } else if (j.is_array()) {
    for (size_t i = 0; i < j.size(); ++i) {
      std::string sub = path + "[" + std::to_string(i) + "]";
      if (findNonFinite(j[i], sub)) {
        path = sub;
        return true;
      }
    }
  }
  return false;
}

}  // namespace

void requireFiniteJson(const nlohmann::json& j, const std::string& file) {
  std::string path;
  if (findNonFinite(j, path))
    throw NonFiniteOutputError(file + ": " + path + " is not finite (NaN or infinite): the run's numbers overflowed, "
                               "so nothing was written");
}

}  // namespace camsim
