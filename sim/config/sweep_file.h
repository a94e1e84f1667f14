// Internal to camsim sweep: the sweep file (base, set, axes, outputs) → its points, each with a
// deterministic id and seed and the render group it shares a render with.
#pragma once

#include <cstdint>
#include <string>
#include <utility>
#include <vector>

namespace camsim::config {

using Assignment = std::pair<std::string, std::string>;  ///< key path, YAML value

struct Point {
  size_t index = 0;
  std::vector<Assignment> params;  ///< the axes' values (the fixed `set` entries come first)
  std::string id, groupKey;
  uint64_t seed = 0;
};

struct Sweep {
  std::string file, baseText, baseName, baseDir;
  std::vector<Assignment> fixed;
  std::vector<Point> points;
  bool rawPng = true, previewPng = false, electronsExr = false, irradianceExr = false, dng = false;
};

/// Reads and expands a sweep file; ConfigError (file:line:column: key: message) on bad input.
Sweep parseSweepFile(const std::string& path);
/// FNV-1a, the hash of point ids, render groups and config hashes.
uint64_t fnv1a(const std::string& s);
/// Whether changing `key` needs no new render (sensor and output keys: the irradiance seam).
bool sensorOnly(const std::string& key);

}  // namespace camsim::config
