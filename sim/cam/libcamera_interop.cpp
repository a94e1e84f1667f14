#include "sim/cam/libcamera_interop.h"

#include <libcamera/control_ids.h>
#include <libcamera/formats.h>
#include <libcamera/property_ids.h>

#include <type_traits>

namespace camsim::cam {

// Our format constants are libcamera's, value for value.
static_assert(formats::SRGGB12_CSI2P.fourcc() == libcamera::formats::SRGGB12_CSI2P.fourcc() &&
              formats::SRGGB12_CSI2P.modifier() == libcamera::formats::SRGGB12_CSI2P.modifier());
static_assert(formats::SBGGR10_CSI2P.modifier() == libcamera::formats::SBGGR10_CSI2P.modifier());
static_assert(formats::SRGGB16.fourcc() == libcamera::formats::SRGGB16.fourcc());
static_assert(formats::SGRBG16.fourcc() == libcamera::formats::SGRBG16.fourcc());
static_assert(formats::SBGGR16.fourcc() == libcamera::formats::SBGGR16.fourcc());
static_assert(formats::SBGGR8.fourcc() == libcamera::formats::SBGGR8.fourcc());
static_assert(formats::SGRBG10.fourcc() == libcamera::formats::SGRBG10.fourcc());
static_assert(formats::SGRBG12.fourcc() == libcamera::formats::SGRBG12.fourcc());
static_assert(formats::R8.fourcc() == libcamera::formats::R8.fourcc());
static_assert(formats::RGB888.fourcc() == libcamera::formats::RGB888.fourcc());
static_assert(formats::BGR888.fourcc() == libcamera::formats::BGR888.fourcc());
static_assert(formats::NV12.fourcc() == libcamera::formats::NV12.fourcc());
static_assert(formats::YUV420.fourcc() == libcamera::formats::YUV420.fourcc());
static_assert(formats::R10.fourcc() == libcamera::formats::R10.fourcc());
static_assert(formats::R12.fourcc() == libcamera::formats::R12.fourcc());
static_assert(formats::R10_CSI2P.modifier() == libcamera::formats::R10_CSI2P.modifier());

libcamera::PixelFormat toLibcamera(PixelFormat f) { return libcamera::PixelFormat(f.fourcc(), f.modifier()); }
PixelFormat fromLibcamera(const libcamera::PixelFormat& f) { return PixelFormat(f.fourcc(), f.modifier()); }
libcamera::Size toLibcamera(Size s) { return libcamera::Size(s.width, s.height); }
Size fromLibcamera(const libcamera::Size& s) { return Size{s.width, s.height}; }

namespace {

const libcamera::ControlId* libcameraIdByName(const std::string& name) {
  for (const libcamera::ControlIdMap* m : {&libcamera::controls::controls, &libcamera::properties::properties})
    for (const auto& [id, cid] : *m)
      if (cid->name() == name) return cid;
  return nullptr;
}

template <typename T>
ControlValue scalarOrArray(const libcamera::ControlValue& v) {
  if (!v.isArray()) return v.get<T>();
  const auto s = v.get<libcamera::Span<const T>>();
  return std::vector<T>(s.begin(), s.end());
}

}  // namespace

std::vector<std::string> toLibcamera(const ControlList& in, libcamera::ControlList& out) {
  std::vector<std::string> missing;
  for (const auto& [id, value] : in) {
    const libcamera::ControlId* lid = libcameraIdByName(id->name);
    if (!lid) {
      missing.push_back(id->name);
      continue;
    }
    libcamera::ControlValue v = std::visit(
        [](const auto& x) -> libcamera::ControlValue {
          using T = std::decay_t<decltype(x)>;
          if constexpr (std::is_same_v<T, std::monostate>) return libcamera::ControlValue();
          else if constexpr (std::is_same_v<T, Size>) return libcamera::ControlValue(libcamera::Size(x.width, x.height));
          else if constexpr (std::is_same_v<T, std::vector<int32_t>> || std::is_same_v<T, std::vector<int64_t>> ||
                             std::is_same_v<T, std::vector<float>>)
            return libcamera::ControlValue(libcamera::Span<const typename T::value_type>(x.data(), x.size()));
          else return libcamera::ControlValue(x);
        },
        value);
    out.set(lid->id(), v);
  }
  return missing;
}

std::vector<std::string> fromLibcamera(const libcamera::ControlList& in, ControlList& out) {
  std::vector<std::string> missing;
  const libcamera::ControlIdMap* idmap = in.idMap();
  for (const auto& [numeric, v] : in) {
    const libcamera::ControlId* lid = nullptr;
    if (idmap) {
      auto it = idmap->find(numeric);
      if (it != idmap->end()) lid = it->second;
    }
    if (!lid) continue;
    const ControlId* ours = controlIdByName(lid->name());
    if (!ours) {
      missing.push_back(lid->name());
      continue;
    }
    ControlValue cv;
    switch (v.type()) {
      case libcamera::ControlTypeBool: cv = v.get<bool>(); break;
      case libcamera::ControlTypeInteger32: cv = scalarOrArray<int32_t>(v); break;
      case libcamera::ControlTypeInteger64: cv = scalarOrArray<int64_t>(v); break;
      case libcamera::ControlTypeFloat: cv = scalarOrArray<float>(v); break;
      case libcamera::ControlTypeString: cv = v.get<std::string>(); break;
      case libcamera::ControlTypeSize: {
        const auto s = v.get<libcamera::Size>();
        cv = Size{s.width, s.height};
        break;
      }
      default: missing.push_back(lid->name()); continue;
    }
    out.setValue(*ours, cv);
  }
  return missing;
}

}  // namespace camsim::cam
