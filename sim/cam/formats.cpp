#include "sim/cam/formats.h"

#include <fmt/format.h>

#include <algorithm>
#include <cstring>
#include <map>
#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>

namespace camsim::cam {

namespace {

const std::vector<PixelFormatInfo>& table() {
  using namespace formats;
  // bits, packed, pixels per group, bytes per group: libcamera's formats.cpp.
  static const std::vector<PixelFormatInfo> t = {
      {"R8", R8, 8, false, 1, 1, 5},
      {"R10", R10, 10, false, 1, 2, 5},
      {"R12", R12, 12, false, 1, 2, 5},
      {"R10_CSI2P", R10_CSI2P, 10, true, 4, 5, 5},
      {"SRGGB8", SRGGB8, 8, false, 2, 2, 0},
      {"SGRBG8", SGRBG8, 8, false, 2, 2, 1},
      {"SGBRG8", SGBRG8, 8, false, 2, 2, 2},
      {"SBGGR8", SBGGR8, 8, false, 2, 2, 3},
      {"SRGGB10", SRGGB10, 10, false, 2, 4, 0},
      {"SGRBG10", SGRBG10, 10, false, 2, 4, 1},
      {"SGBRG10", SGBRG10, 10, false, 2, 4, 2},
      {"SBGGR10", SBGGR10, 10, false, 2, 4, 3},
      {"SRGGB12", SRGGB12, 12, false, 2, 4, 0},
      {"SGRBG12", SGRBG12, 12, false, 2, 4, 1},
      {"SGBRG12", SGBRG12, 12, false, 2, 4, 2},
      {"SBGGR12", SBGGR12, 12, false, 2, 4, 3},
      {"SRGGB16", SRGGB16, 16, false, 2, 4, 0},
      {"SGRBG16", SGRBG16, 16, false, 2, 4, 1},
      {"SGBRG16", SGBRG16, 16, false, 2, 4, 2},
      {"SBGGR16", SBGGR16, 16, false, 2, 4, 3},
      {"SRGGB10_CSI2P", SRGGB10_CSI2P, 10, true, 4, 5, 0},
      {"SGRBG10_CSI2P", SGRBG10_CSI2P, 10, true, 4, 5, 1},
      {"SGBRG10_CSI2P", SGBRG10_CSI2P, 10, true, 4, 5, 2},
      {"SBGGR10_CSI2P", SBGGR10_CSI2P, 10, true, 4, 5, 3},
      {"SRGGB12_CSI2P", SRGGB12_CSI2P, 12, true, 2, 3, 0},
      {"SGRBG12_CSI2P", SGRBG12_CSI2P, 12, true, 2, 3, 1},
      {"SGBRG12_CSI2P", SGBRG12_CSI2P, 12, true, 2, 3, 2},
      {"SBGGR12_CSI2P", SBGGR12_CSI2P, 12, true, 2, 3, 3},
  };
  return t;
}

}  // namespace

namespace {
const std::vector<std::pair<PixelFormat, const char*>>& processedTable() {
  static const std::vector<std::pair<PixelFormat, const char*>> t = {
      {formats::RGB888, "RGB888"}, {formats::BGR888, "BGR888"}, {formats::NV12, "NV12"}, {formats::YUV420, "YUV420"}};
  return t;
}
}  // namespace

bool isProcessedFormat(PixelFormat f) {
  for (const auto& [pf, name] : processedTable())
    if (pf == f) return true;
  return false;
}

const std::vector<PixelFormat>& processedFormats() {
  static const std::vector<PixelFormat> v = [] {
    std::vector<PixelFormat> r;
    for (const auto& [pf, name] : processedTable()) r.push_back(pf);
    return r;
  }();
  return v;
}

std::vector<PlaneLayout> processedPlanes(PixelFormat f, unsigned w, unsigned h) {
  if (f == formats::RGB888 || f == formats::BGR888) return {{0, 3 * w * h, 3 * w}};
  if (f == formats::NV12) return {{0, w * h, w}, {w * h, w * (h / 2), w}};
  if (f == formats::YUV420) return {{0, w * h, w}, {w * h, (w / 2) * (h / 2), w / 2}, {w * h + (w / 2) * (h / 2), (w / 2) * (h / 2), w / 2}};
  return {};
}

void packProcessed(const uint8_t* bgr, unsigned w, unsigned h, PixelFormat f, const std::vector<PlaneLayout>& planes,
                   uint8_t* dst) {
  const size_t n = static_cast<size_t>(w) * h;
  if (f == formats::RGB888) {
    std::memcpy(dst + planes[0].offset, bgr, 3 * n);
  } else if (f == formats::BGR888) {
    uint8_t* o = dst + planes[0].offset;
    for (size_t p = 0; p < n; ++p) o[3 * p] = bgr[3 * p + 2], o[3 * p + 1] = bgr[3 * p + 1], o[3 * p + 2] = bgr[3 * p];
  } else {
    const cv::Mat in(static_cast<int>(h), static_cast<int>(w), CV_8UC3, const_cast<uint8_t*>(bgr));
    cv::Mat i420;  // h·3/2 rows of w: Y, then U (w/2 × h/2), then V
    cv::cvtColor(in, i420, cv::COLOR_BGR2YUV_I420);
    const uint8_t* y = i420.data;
    const uint8_t* u = y + n;
    const uint8_t* v = u + n / 4;
    std::memcpy(dst + planes[0].offset, y, n);
    if (f == formats::YUV420) {
      std::memcpy(dst + planes[1].offset, u, n / 4);
      std::memcpy(dst + planes[2].offset, v, n / 4);
    } else {
      uint8_t* uv = dst + planes[1].offset;
      for (size_t k = 0; k < n / 4; ++k) uv[2 * k] = u[k], uv[2 * k + 1] = v[k];
    }
  }
}

std::string PixelFormat::toString() const {
  for (const auto& [pf, name] : processedTable())
    if (pf == *this) return name;
  const PixelFormatInfo& i = formatInfo(*this);
  if (i.isValid()) return i.name;
  if (!isValid()) return "<INVALID>";
  std::string s;
  for (int k = 0; k < 4; ++k) {
    const char c = static_cast<char>((fourcc_ >> (8 * k)) & 0xff);
    s += std::isprint(static_cast<unsigned char>(c)) ? c : '.';
  }
  return modifier_ ? fmt::format("{}-0x{:016x}", s, modifier_) : s;
}

PixelFormat PixelFormat::fromString(const std::string& name) {
  for (const auto& [pf, n] : processedTable())
    if (name == n) return pf;
  for (const auto& i : table())
    if (i.name == name) return i.format;
  return {};
}

std::string Size::toString() const { return fmt::format("{}x{}", width, height); }

unsigned PixelFormatInfo::stride(unsigned width, unsigned align) const {
  if (!isValid()) return 0;
  const unsigned groups = (width + pixelsPerGroup - 1) / pixelsPerGroup;
  unsigned s = groups * bytesPerGroup;
  if (align > 1) s = (s + align - 1) / align * align;
  return s;
}

const PixelFormatInfo& formatInfo(PixelFormat f) {
  static const PixelFormatInfo invalid{};
  for (const auto& i : table())
    if (i.format == f) return i;
  return invalid;
}

const std::vector<PixelFormat>& rawFormats() {
  static const std::vector<PixelFormat> v = [] {
    std::vector<PixelFormat> r;
    for (const auto& i : table()) r.push_back(i.format);
    return r;
  }();
  return v;
}

PixelFormat rawFormat(int cfaOrder, int bits, bool packed) {
  for (const auto& i : table())
    if (i.cfaOrder == cfaOrder && i.bitsPerPixel == bits && i.packed == packed) return i.format;
  return {};
}

namespace {
uint16_t toDepth(uint16_t v, int from, int to) {
  return static_cast<uint16_t>(to >= from ? v << (to - from) : v >> (from - to));
}
}  // namespace

void packFrame(const uint16_t* dn, int bits, unsigned width, unsigned height, PixelFormat f, unsigned stride, uint8_t* dst) {
  const PixelFormatInfo& info = formatInfo(f);
  const int b = info.bitsPerPixel;
  for (unsigned y = 0; y < height; ++y) {
    const uint16_t* in = dn + static_cast<size_t>(y) * width;
    uint8_t* row = dst + static_cast<size_t>(y) * stride;
    std::memset(row, 0, stride);
    if (!info.packed && b == 8) {
      for (unsigned x = 0; x < width; ++x) row[x] = static_cast<uint8_t>(toDepth(in[x], bits, 8));
    } else if (!info.packed) {
      // 10, 12 and 16 bits in little-endian 16-bit words, low-aligned (V4L2's unpacked raw).
      for (unsigned x = 0; x < width; ++x) {
        const uint16_t v = toDepth(in[x], bits, b);
        row[2 * x] = static_cast<uint8_t>(v & 0xff);
        row[2 * x + 1] = static_cast<uint8_t>(v >> 8);
      }
    } else if (b == 10) {
      // MIPI CSI-2 RAW10: four pixels in five bytes, the 8 MSBs of each, then their 2 LSBs with
      // pixel 0 in bits 1:0 of the fifth byte.
      for (unsigned x = 0; x < width; x += 4) {
        uint8_t* g = row + (x / 4) * 5;
        for (unsigned k = 0; k < 4 && x + k < width; ++k) {
          const uint16_t v = toDepth(in[x + k], bits, 10);
          g[k] = static_cast<uint8_t>(v >> 2);
          g[4] |= static_cast<uint8_t>((v & 0x3) << (2 * k));
        }
      }
    } else {
      // MIPI CSI-2 RAW12: two pixels in three bytes, the 8 MSBs of each, then their 4 LSBs with
      // pixel 0 in bits 3:0 of the third byte.
      for (unsigned x = 0; x < width; x += 2) {
        uint8_t* g = row + (x / 2) * 3;
        for (unsigned k = 0; k < 2 && x + k < width; ++k) {
          const uint16_t v = toDepth(in[x + k], bits, 12);
          g[k] = static_cast<uint8_t>(v >> 4);
          g[2] |= static_cast<uint8_t>((v & 0xf) << (4 * k));
        }
      }
    }
  }
}

std::vector<uint16_t> unpackFrame(const uint8_t* src, unsigned width, unsigned height, PixelFormat f, unsigned stride) {
  const PixelFormatInfo& info = formatInfo(f);
  const int b = info.bitsPerPixel;
  std::vector<uint16_t> out(static_cast<size_t>(width) * height);
  for (unsigned y = 0; y < height; ++y) {
    const uint8_t* row = src + static_cast<size_t>(y) * stride;
    uint16_t* o = out.data() + static_cast<size_t>(y) * width;
    for (unsigned x = 0; x < width; ++x) {
      if (!info.packed && b == 8) o[x] = row[x];
      else if (!info.packed) o[x] = static_cast<uint16_t>(row[2 * x] | row[2 * x + 1] << 8);
      else if (b == 10) {
        const uint8_t* g = row + (x / 4) * 5;
        o[x] = static_cast<uint16_t>(g[x % 4] << 2 | ((g[4] >> (2 * (x % 4))) & 0x3));
      } else {
        const uint8_t* g = row + (x / 2) * 3;
        o[x] = static_cast<uint16_t>(g[x % 2] << 4 | ((g[2] >> (4 * (x % 2))) & 0xf));
      }
    }
  }
  return out;
}

}  // namespace camsim::cam
