#include "sim/config/sweep_file.h"

#include <cctype>
#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fmt/format.h>
#include <fstream>
#include <map>
#include <sstream>

#include "core/input_file.h"
#include "core/sampler.h"
#include "sim/config.h"
#include "sim/config/reader.h"
#include "sim/default_config.h"

namespace camsim::config {

namespace fs = std::filesystem;

uint64_t fnv1a(const std::string& s) {
  uint64_t h = 1469598103934665603ull;
  for (unsigned char c : s) {
    h ^= c;
    h *= 1099511628211ull;
  }
  return h;
}

// Sensor-stage keys: changing them needs no new render (the irradiance seam).
bool sensorOnly(const std::string& key) {
  if (key.rfind("output.", 0) == 0) return true;
  // A rig camera's sensor key ("rig.1.sensor.exposure_time_ms") as the sensor section's.
  if (key.rfind("rig.", 0) == 0) {
    const size_t dot = key.find('.', 4);
    if (dot == std::string::npos || dot == 4) return false;
    for (size_t k = 4; k < dot; ++k)
      if (!std::isdigit(static_cast<unsigned char>(key[k]))) return false;
    const std::string rest = key.substr(dot + 1);
    return rest.rfind("sensor.", 0) == 0 && sensorOnly(rest);
  }
  if (key.rfind("sensor.", 0) != 0) return false;
  for (const char* geometry : {"sensor.resolution_px", "sensor.pixel_pitch_um", "sensor.sensor_size_mm",
                               "sensor.fill_factor", "sensor.roi_px", "sensor.enabled", "sensor.preset"})
    if (key == geometry || key.rfind(std::string(geometry) + ".", 0) == 0) return false;
  return true;
}

namespace {

[[noreturn]] void fail(const std::string& file, const YAML::Node& n, const std::string& path, const std::string& msg) {
  const YAML::Mark m = n.Mark();
  throw ConfigError(fmt::format("{}:{}:{}: {}: {}", file, m.line + 1, m.column + 1, path, msg));
}

// A map's child, or an undefined node when it is absent (or the node is no map). yaml-cpp's const
// operator[] returns a node that throws when asked its type (found by fuzz_sweep).
YAML::Node child(const YAML::Node& map, const std::string& key) {
  if (map.IsMap())
    for (auto it = map.begin(); it != map.end(); ++it)
      if (it->first.IsScalar() && it->first.Scalar() == key) return it->second;
  return YAML::Node(YAML::NodeType::Undefined);
}

std::string canonical(std::vector<Assignment> a) {
  std::sort(a.begin(), a.end());
  std::string s;
  for (const auto& [k, v] : a) s += k + "=" + v + ";";
  return s;
}

std::string scalarText(const YAML::Node& n) {
  YAML::Emitter e;
  e << YAML::Flow << n;
  return e.c_str();
}

double number(const std::string& file, const YAML::Node& axis, const std::string& path, const char* key) {
  const YAML::Node n = child(axis, key);
  if (!n.IsDefined()) fail(file, axis, path, fmt::format("required key '{}' is missing", key));
  try {
    const double v = n.as<double>();
    if (!std::isfinite(v)) fail(file, n, path + "." + key, "expected a finite number");
    return v;
  } catch (const YAML::Exception&) {
    fail(file, n, path + "." + key, "expected a number, got " + scalarText(n));
  }
}

std::string keyOf(const std::string& file, const YAML::Node& axis, const std::string& path) {
  const YAML::Node k = child(axis, "key");
  if (!k.IsDefined() || !k.IsScalar()) fail(file, axis, path, "required key 'key' (a dotted config path) is missing");
  return k.Scalar();
}

// One axis → the list of assignments it takes, one entry per value.
std::vector<std::vector<Assignment>> expandAxis(const std::string& file, const YAML::Node& axis, const std::string& path) {
  if (!axis.IsMap()) fail(file, axis, path, "an axis is a map with a kind");
  for (auto it = axis.begin(); it != axis.end(); ++it) {
    static const char* known[] = {"kind", "key", "keys", "values", "from", "to", "count", "seed"};
    if (std::find_if(std::begin(known), std::end(known), [&](const char* k) { return it->first.Scalar() == k; }) == std::end(known))
      fail(file, it->first, path + "." + it->first.Scalar(), "unknown key");
  }
  const std::string kind = child(axis, "kind").IsDefined() ? child(axis, "kind").Scalar() : "grid";
  if (child(axis, "kind").IsDefined() && !child(axis, "kind").IsScalar()) fail(file, axis, path + ".kind", "expected a string");
  std::vector<std::vector<Assignment>> out;
  if (kind == "grid") {
    const std::string key = keyOf(file, axis, path);
    const YAML::Node v = child(axis, "values");
    if (!v.IsSequence() || v.size() == 0) fail(file, axis, path + ".values", "expected a non-empty list");
    for (const auto& e : v) out.push_back({{key, scalarText(e)}});
  } else if (kind == "zip") {
    const YAML::Node keys = child(axis, "keys"), values = child(axis, "values");
    if (!keys.IsSequence() || keys.size() == 0) fail(file, axis, path + ".keys", "expected a list of dotted config paths");
    if (!values.IsSequence() || values.size() == 0) fail(file, axis, path + ".values", "expected a list of rows");
    for (size_t i = 0; i < values.size(); ++i) {
      const YAML::Node row = values[i];
      if (!row.IsSequence() || row.size() != keys.size())
        fail(file, row, fmt::format("{}.values[{}]", path, i), fmt::format("expected {} values in lockstep with keys", keys.size()));
      std::vector<Assignment> a;
      for (size_t k = 0; k < keys.size(); ++k) a.emplace_back(keys[k].Scalar(), scalarText(row[k]));
      out.push_back(a);
    }
  } else if (kind == "linspace" || kind == "logspace" || kind == "random") {
    const std::string key = keyOf(file, axis, path);
    const double from = number(file, axis, path, "from"), to = number(file, axis, path, "to");
    const double countD = number(file, axis, path, "count");
    if (countD < 1 || countD > 1e6 || countD != std::floor(countD)) fail(file, child(axis, "count"), path + ".count", "expected an integer in [1, 1e6]");
    const int count = static_cast<int>(countD);
    if (kind == "logspace" && !(from > 0 && to > 0)) fail(file, axis, path, "logspace needs from > 0 and to > 0");
    uint64_t seed = 1;
    if (kind == "random") seed = static_cast<uint64_t>(number(file, axis, path, "seed"));
    for (int i = 0; i < count; ++i) {
      const double t = count == 1 ? 0.0 : static_cast<double>(i) / (count - 1);
      double v;
      if (kind == "linspace") v = from + (to - from) * t;
      else if (kind == "logspace") v = std::exp(std::log(from) + (std::log(to) - std::log(from)) * t);
      else {
        Sampler s(seed, static_cast<uint64_t>(i), 0x5357u);
        v = from + (to - from) * s.next1D();
      }
      // logspace: exp(log) is off in the last bits (31.999999999999986 for 32); 12 significant
      // digits give the intended value its short name, in the point id and the summary.
      out.push_back({{key, kind == "logspace" ? fmt::format("{:.12g}", v) : fmt::format("{:.17g}", v)}});
    }
  } else {
    fail(file, child(axis, "kind"), path + ".kind", fmt::format("'{}' is not one of: grid, zip, linspace, logspace, random", kind));
  }
  return out;
}

}  // namespace

static Sweep parseSweepFileUnguarded(const std::string& path);

Sweep parseSweepFile(const std::string& path) {
  // Every YAML exception a malformed file can raise is the user's error, naming the file.
  try {
    return parseSweepFileUnguarded(path);
  } catch (const YAML::Exception& e) {
    throw ConfigError(fmt::format("{}:{}:{}: YAML error: {}", path, e.mark.line + 1, e.mark.column + 1, e.msg));
  }
}

static Sweep parseSweepFileUnguarded(const std::string& path) {
  Sweep sw;
  sw.file = path;
  // Not const: a const yaml-cpp node answers a missing key with one that throws when asked its type.
  YAML::Node root = loadYamlDocument(readConfigText(path, "sweep file"), path);
  if (!root.IsMap()) throw ConfigError(fmt::format("{}:1:1: a sweep file is a map with base, set, axes, outputs", path));
  for (auto it = root.begin(); it != root.end(); ++it) {
    const std::string k = it->first.Scalar();
    if (k != "base" && k != "set" && k != "axes" && k != "outputs") fail(path, it->first, k, "unknown key (known here: axes, base, outputs, set)");
  }
  const fs::path dir = fs::path(path).parent_path();
  if (root["base"].IsDefined()) {
    const YAML::Node b = root["base"];
    if (!b.IsScalar() || b.Scalar().empty())
      fail(path, b, "base", "expected the file name of a config, got " + (b.IsNull() ? std::string("nothing") : scalarText(b)));
    const fs::path base = dir / b.Scalar();
    try {
      sw.baseText = readInputFile(base.string(), kMaxTextFileBytes, "config file");
    } catch (const InputFileError& e) {
      fail(path, b, "base", e.what());
    }
    const YAML::Node doc = loadYamlDocument(sw.baseText, base.string());
    if (!doc.IsMap()) fail(path, b, "base", fmt::format("'{}' is not a config: its top level is not a map of sections", base.string()));
    sw.baseName = base.string();
    sw.baseDir = base.parent_path().string();
  } else {
    sw.baseText = defaultConfigYaml();
    sw.baseName = "<built-in default.yaml>";
    sw.baseDir = ".";
  }
  if (root["set"].IsDefined()) {
    if (!root["set"].IsMap()) fail(path, root["set"], "set", "expected a map from dotted config path to value");
    for (auto it = root["set"].begin(); it != root["set"].end(); ++it) {
      for (const auto& [k, v] : sw.fixed)
        if (k == it->first.Scalar()) fail(path, it->first, "set." + k, "the key is given twice in set");
      sw.fixed.emplace_back(it->first.Scalar(), scalarText(it->second));
    }
  }
  if (root["outputs"].IsDefined()) {
    const YAML::Node o = root["outputs"];
    if (!o.IsMap()) fail(path, o, "outputs", "expected a map of output switches");
    const std::pair<const char*, bool*> switches[] = {{"raw_png", &sw.rawPng},
                                                      {"preview_png", &sw.previewPng},
                                                      {"electrons_exr", &sw.electronsExr},
                                                      {"irradiance_exr", &sw.irradianceExr},
                                                      {"dng", &sw.dng}};
    for (auto it = o.begin(); it != o.end(); ++it) {
      const std::string k = it->first.Scalar();
      bool* target = nullptr;
      for (const auto& [name, ptr] : switches)
        if (k == name) target = ptr;
      if (!target) fail(path, it->first, "outputs." + k, "unknown key (known here: dng, electrons_exr, irradiance_exr, preview_png, raw_png)");
      try {
        *target = it->second.as<bool>();
      } catch (const YAML::Exception&) {
        fail(path, it->second, "outputs." + k, "expected true or false, got " + scalarText(it->second));
      }
    }
  }
  const YAML::Node axes = root["axes"];
  if (!axes.IsSequence() || axes.size() == 0) fail(path, root, "axes", "required: a non-empty list of axes");
  // Each key is set in one place: in set, or on one axis (a zip names it once).
  std::map<std::string, std::string> givenBy;
  for (const auto& [k, v] : sw.fixed) givenBy[k] = "set";
  std::vector<std::vector<Assignment>> product = {{}};
  for (size_t i = 0; i < axes.size(); ++i) {
    const auto values = expandAxis(path, axes[i], fmt::format("axes[{}]", i));
    const std::string here = fmt::format("axes[{}]", i);
    for (const auto& [k, v] : values.front()) {
      const auto [it, fresh] = givenBy.emplace(k, here);
      if (!fresh)
        fail(path, axes[i], here,
             fmt::format("the key '{}' is {}{}; a key is either fixed in set or varied on one axis", k,
                         it->second == here ? "given twice on this axis" : "also given by ", it->second == here ? "" : it->second));
    }
    if (static_cast<double>(product.size()) * static_cast<double>(values.size()) > 1e6)
      fail(path, axes[i], fmt::format("axes[{}]", i),
           fmt::format("the sweep would have {:.4g} points, more than 10⁶", static_cast<double>(product.size()) * values.size()));
    std::vector<std::vector<Assignment>> next;
    for (const auto& p : product)
      for (const auto& v : values) {
        auto q = p;
        q.insert(q.end(), v.begin(), v.end());
        next.push_back(q);
      }
    product.swap(next);
  }
  for (size_t i = 0; i < product.size(); ++i) {
    Point pt;
    pt.index = i;
    pt.params = product[i];
    std::vector<Assignment> all = sw.fixed;
    all.insert(all.end(), pt.params.begin(), pt.params.end());
    const uint64_t h = fnv1a(canonical(all));
    pt.id = fmt::format("{:016x}", h);
    pt.seed = h & 0x7FFFFFFFFFFFFFFFull;
    std::vector<Assignment> renderKeys;
    for (const auto& a : all)
      if (!sensorOnly(a.first)) renderKeys.push_back(a);
    pt.groupKey = canonical(renderKeys);
    sw.points.push_back(pt);
  }
  return sw;
}

}  // namespace camsim::config
