// Controls and properties of the frame interface, under libcamera's names and units
// (ExposureTime µs, AnalogueGain ≥ 1, SensorTimestamp ns, SensorBlackLevels on a 16-bit scale,
// ...), with a ControlList that enforces a camera's ControlInfoMap: out-of-range values are
// clamped and the adjustment is reported, which libcamera's own ControlList does not do.
#pragma once

#include <cstdint>
#include <map>
#include <optional>
#include <string>
#include <variant>
#include <vector>

#include "sim/cam/formats.h"

namespace camsim {
enum class Cfa;  // sensor/sensor.h
}

namespace camsim::cam {

enum class ControlType { None, Bool, Int32, Int64, Float, String, Size, Int32Array, Int64Array, FloatArray };

using ControlValue = std::variant<std::monostate, bool, int32_t, int64_t, float, std::string, Size, std::vector<int32_t>,
                                  std::vector<int64_t>, std::vector<float>>;
std::string toString(const ControlValue& v);

/// \brief A control's identity: numeric id (ours), libcamera's name, type and array size.
struct ControlId {
  unsigned id = 0;
  const char* name = "";
  ControlType type = ControlType::None;
  size_t size = 0;  ///< elements of an array control (0: scalar)
};

/// \brief A typed control, as libcamera::Control<T>; arrays (libcamera's Span) are vectors.
template <typename T>
struct Control : ControlId {
  using type = T;
};

namespace controls {
enum ExposureTimeModeEnum : int32_t { ExposureTimeModeAuto = 0, ExposureTimeModeManual = 1 };
enum AnalogueGainModeEnum : int32_t { AnalogueGainModeAuto = 0, AnalogueGainModeManual = 1 };
extern const Control<int32_t> ExposureTime;       ///< µs
extern const Control<int32_t> ExposureTimeMode;   ///< ExposureTimeModeEnum
extern const Control<float> AnalogueGain;         ///< ≥ 1
extern const Control<int32_t> AnalogueGainMode;   ///< AnalogueGainModeEnum
extern const Control<float> DigitalGain;
extern const Control<std::vector<float>> ColourGains;           ///< [red, blue]
extern const Control<std::vector<int64_t>> FrameDurationLimits; ///< [min, max] µs
extern const Control<int64_t> FrameDuration;                    ///< µs
extern const Control<int64_t> SensorTimestamp;                  ///< ns, start of exposure of the first row
extern const Control<std::vector<int32_t>> SensorBlackLevels;   ///< 4 values (CFA order), 16-bit scale
extern const Control<float> Lux;
extern const Control<int32_t> ColourTemperature;                ///< K
extern const Control<float> SensorTemperature;                  ///< °C
extern const Control<bool> AeEnable;   ///< auto-exposure on processed and raw frames (off: the manual exposure holds)
extern const Control<bool> AwbEnable;  ///< auto white balance (grey world) in the preview ISP
}  // namespace controls

namespace properties {
enum ColorFilterArrangementEnum : int32_t { RGGB = 0, GRBG = 1, GBRG = 2, BGGR = 3, RGB = 4, MONO = 5 };
extern const Control<std::string> Model;
extern const Control<Size> PixelArraySize;
extern const Control<Size> UnitCellSize;                  ///< nm
extern const Control<int32_t> ColorFilterArrangement;     ///< ColorFilterArrangementEnum
/// libcamera's ColorFilterArrangement value of a pattern (seen from the frame's first pixel).
int32_t colorFilterArrangementOf(Cfa c);
}  // namespace properties

/// Every control and property we define, for lookup by name (the libcamera interop).
const std::vector<const ControlId*>& allControlIds();
const ControlId* controlIdByName(const std::string& name);

/// \brief The range and default of a control, as libcamera::ControlInfo.
struct ControlInfo {
  ControlValue min, max, def;
  std::string toString() const;
};
using ControlInfoMap = std::map<const ControlId*, ControlInfo>;

/// \brief Control values by id, as libcamera::ControlList.
class ControlList {
 public:
  enum class MergePolicy { KeepExisting, OverwriteExisting };
  /// \brief A value the list changed on the way in (clamped into range, or refused).
  struct Adjustment {
    const ControlId* id = nullptr;
    ControlValue requested, applied;  ///< applied is monostate when refused
    std::string reason;
  };

  ControlList() = default;
  /// Bound to a camera's controls: values are checked against their ControlInfo on set().
  explicit ControlList(const ControlInfoMap& info) : info_(&info) {}

  /// libcamera's set(control, value): the value converts to the control's type (10000 for
  /// an int32 control, 2.0 for a float one).
  template <typename T, typename V>
  void set(const Control<T>& c, const V& v) {
    setValue(c, ControlValue(T(v)));
  }
  template <typename T>
  void set(const Control<T>& c, std::initializer_list<typename T::value_type> v) {
    setValue(c, ControlValue(T(v)));
  }
  template <typename T>
  std::optional<T> get(const Control<T>& c) const {
    auto it = values_.find(&c);
    if (it == values_.end() || !std::holds_alternative<T>(it->second)) return std::nullopt;
    return std::get<T>(it->second);
  }
  /// Untyped: the value must hold the control's type; bound lists clamp or refuse it.
  void setValue(const ControlId& c, ControlValue v);
  const ControlValue* find(const ControlId& c) const;
  bool contains(const ControlId& c) const { return values_.count(&c) > 0; }
  void erase(const ControlId& c) { values_.erase(&c); }
  /// libcamera's merge: KeepExisting leaves values already here; OverwriteExisting replaces them.
  void merge(const ControlList& other, MergePolicy policy = MergePolicy::KeepExisting);
  void clear();
  size_t size() const { return values_.size(); }
  bool empty() const { return values_.empty(); }
  auto begin() const { return values_.begin(); }
  auto end() const { return values_.end(); }
  const ControlInfoMap* infoMap() const { return info_; }
  /// What set() clamped or refused since the last clear().
  const std::vector<Adjustment>& adjustments() const { return adjustments_; }

 private:
  struct ById {
    bool operator()(const ControlId* a, const ControlId* b) const { return a->id < b->id; }
  };
  std::map<const ControlId*, ControlValue, ById> values_;
  const ControlInfoMap* info_ = nullptr;
  std::vector<Adjustment> adjustments_;
};

}  // namespace camsim::cam
