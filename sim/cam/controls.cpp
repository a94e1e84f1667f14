#include "sim/cam/controls.h"

#include "sensor/sensor.h"

#include <fmt/format.h>

#include <algorithm>
#include <type_traits>

namespace camsim::cam {

namespace controls {
const Control<int32_t> ExposureTime{{1, "ExposureTime", ControlType::Int32, 0}};
const Control<int32_t> ExposureTimeMode{{2, "ExposureTimeMode", ControlType::Int32, 0}};
const Control<float> AnalogueGain{{3, "AnalogueGain", ControlType::Float, 0}};
const Control<int32_t> AnalogueGainMode{{4, "AnalogueGainMode", ControlType::Int32, 0}};
const Control<float> DigitalGain{{5, "DigitalGain", ControlType::Float, 0}};
const Control<std::vector<float>> ColourGains{{6, "ColourGains", ControlType::FloatArray, 2}};
const Control<std::vector<int64_t>> FrameDurationLimits{{7, "FrameDurationLimits", ControlType::Int64Array, 2}};
const Control<int64_t> FrameDuration{{8, "FrameDuration", ControlType::Int64, 0}};
const Control<int64_t> SensorTimestamp{{9, "SensorTimestamp", ControlType::Int64, 0}};
const Control<std::vector<int32_t>> SensorBlackLevels{{10, "SensorBlackLevels", ControlType::Int32Array, 4}};
const Control<float> Lux{{11, "Lux", ControlType::Float, 0}};
const Control<int32_t> ColourTemperature{{12, "ColourTemperature", ControlType::Int32, 0}};
const Control<float> SensorTemperature{{13, "SensorTemperature", ControlType::Float, 0}};
const Control<bool> AeEnable{{14, "AeEnable", ControlType::Bool, 0}};
const Control<bool> AwbEnable{{15, "AwbEnable", ControlType::Bool, 0}};
}  // namespace controls

namespace properties {
const Control<std::string> Model{{101, "Model", ControlType::String, 0}};
const Control<Size> PixelArraySize{{102, "PixelArraySize", ControlType::Size, 0}};
const Control<Size> UnitCellSize{{103, "UnitCellSize", ControlType::Size, 0}};
const Control<int32_t> ColorFilterArrangement{{104, "ColorFilterArrangement", ControlType::Int32, 0}};

int32_t colorFilterArrangementOf(Cfa c) {
  switch (c) {
    case Cfa::RGGB: return RGGB;
    case Cfa::GRBG: return GRBG;
    case Cfa::GBRG: return GBRG;
    case Cfa::BGGR: return BGGR;
    case Cfa::Mono: return MONO;
  }
  return MONO;
}
}  // namespace properties

const std::vector<const ControlId*>& allControlIds() {
  using namespace controls;
  static const std::vector<const ControlId*> all = {
      &ExposureTime, &ExposureTimeMode, &AnalogueGain, &AnalogueGainMode, &DigitalGain, &ColourGains,
      &FrameDurationLimits, &FrameDuration, &SensorTimestamp, &SensorBlackLevels, &Lux, &ColourTemperature,
      &SensorTemperature, &AeEnable, &AwbEnable, &properties::Model, &properties::PixelArraySize, &properties::UnitCellSize,
      &properties::ColorFilterArrangement};
  return all;
}

const ControlId* controlIdByName(const std::string& name) {
  for (const ControlId* c : allControlIds())
    if (name == c->name) return c;
  return nullptr;
}

std::string toString(const ControlValue& v) {
  return std::visit(
      [](const auto& x) -> std::string {
        using T = std::decay_t<decltype(x)>;
        if constexpr (std::is_same_v<T, std::monostate>) return "(none)";
        else if constexpr (std::is_same_v<T, bool>) return x ? "true" : "false";
        else if constexpr (std::is_same_v<T, std::string>) return x;
        else if constexpr (std::is_same_v<T, Size>) return x.toString();
        else if constexpr (std::is_arithmetic_v<T>) return fmt::format("{}", x);
        else return fmt::format("[{}]", fmt::join(x, ", "));
      },
      v);
}

std::string ControlInfo::toString() const {
  return fmt::format("[{}..{}] default {}", cam::toString(min), cam::toString(max), cam::toString(def));
}

namespace {

bool holdsType(const ControlValue& v, ControlType t) {
  switch (t) {
    case ControlType::Bool: return std::holds_alternative<bool>(v);
    case ControlType::Int32: return std::holds_alternative<int32_t>(v);
    case ControlType::Int64: return std::holds_alternative<int64_t>(v);
    case ControlType::Float: return std::holds_alternative<float>(v);
    case ControlType::String: return std::holds_alternative<std::string>(v);
    case ControlType::Size: return std::holds_alternative<Size>(v);
    case ControlType::Int32Array: return std::holds_alternative<std::vector<int32_t>>(v);
    case ControlType::Int64Array: return std::holds_alternative<std::vector<int64_t>>(v);
    case ControlType::FloatArray: return std::holds_alternative<std::vector<float>>(v);
    case ControlType::None: return false;
  }
  return false;
}

// Clamps a scalar, or each element of an array, into [lo, hi] of the same element type.
template <typename T>
bool clampInto(ControlValue& v, const ControlInfo& info) {
  if (!std::holds_alternative<T>(info.min) || !std::holds_alternative<T>(info.max)) return false;
  const T lo = std::get<T>(info.min), hi = std::get<T>(info.max);
  bool changed = false;
  auto one = [&](T& x) {
    const T c = std::clamp(x, lo, hi);
    if (!(c == x)) changed = true;
    x = c;
  };
  if (std::holds_alternative<T>(v)) one(std::get<T>(v));
  else if (std::holds_alternative<std::vector<T>>(v))
    for (T& x : std::get<std::vector<T>>(v)) one(x);
  return changed;
}

}  // namespace

void ControlList::setValue(const ControlId& c, ControlValue v) {
  if (!holdsType(v, c.type)) {
    adjustments_.push_back({&c, v, {}, fmt::format("{}: wrong type; ignored", c.name)});
    return;
  }
  if (c.size && std::visit([&](const auto& x) {
        using T = std::decay_t<decltype(x)>;
        if constexpr (std::is_same_v<T, std::vector<int32_t>> || std::is_same_v<T, std::vector<int64_t>> ||
                      std::is_same_v<T, std::vector<float>>)
          return x.size() != c.size;
        return false;
      }, v)) {
    adjustments_.push_back({&c, v, {}, fmt::format("{}: expected {} values; ignored", c.name, c.size)});
    return;
  }
  if (info_) {
    auto it = info_->find(&c);
    if (it == info_->end()) {
      adjustments_.push_back({&c, v, {}, fmt::format("{}: not a control of this camera; ignored", c.name)});
      return;
    }
    const ControlValue requested = v;
    const bool changed = clampInto<int32_t>(v, it->second) || clampInto<int64_t>(v, it->second) ||
                         clampInto<float>(v, it->second);
    if (changed)
      adjustments_.push_back({&c, requested, v,
                              fmt::format("{}: {} is outside {}; clamped to {}", c.name, cam::toString(requested),
                                          it->second.toString(), cam::toString(v))});
  }
  values_[&c] = std::move(v);
}

const ControlValue* ControlList::find(const ControlId& c) const {
  auto it = values_.find(&c);
  return it == values_.end() ? nullptr : &it->second;
}

void ControlList::merge(const ControlList& other, MergePolicy policy) {
  for (const auto& [id, v] : other.values_)
    if (policy == MergePolicy::OverwriteExisting || !values_.count(id)) values_[id] = v;
}

void ControlList::clear() {
  values_.clear();
  adjustments_.clear();
}

}  // namespace camsim::cam
