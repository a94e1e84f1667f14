// Pixel formats, sizes and buffer layouts of the frame interface: the DRM fourcc and modifier
// values of libcamera's formats::, libcamera's strides (ceil(width / pixelsPerGroup) ·
// bytesPerGroup), and the packing of DN into each format.
#pragma once

#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

namespace camsim::cam {

/// \brief A pixel format: a DRM fourcc and a format modifier, as libcamera::PixelFormat.
class PixelFormat {
 public:
  constexpr PixelFormat() = default;
  constexpr PixelFormat(uint32_t fourcc, uint64_t modifier = 0) : fourcc_(fourcc), modifier_(modifier) {}
  constexpr uint32_t fourcc() const { return fourcc_; }
  constexpr uint64_t modifier() const { return modifier_; }
  constexpr bool isValid() const { return fourcc_ != 0; }
  constexpr explicit operator bool() const { return isValid(); }
  constexpr bool operator==(const PixelFormat& o) const { return fourcc_ == o.fourcc_ && modifier_ == o.modifier_; }
  constexpr bool operator<(const PixelFormat& o) const {
    return fourcc_ != o.fourcc_ ? fourcc_ < o.fourcc_ : modifier_ < o.modifier_;
  }
  /// libcamera's name (e.g. "SRGGB12_CSI2P"), or "<INVALID>".
  std::string toString() const;
  static PixelFormat fromString(const std::string& name);

 private:
  uint32_t fourcc_ = 0;
  uint64_t modifier_ = 0;
};

struct Size {
  unsigned width = 0, height = 0;
  constexpr bool operator==(const Size& o) const { return width == o.width && height == o.height; }
  std::string toString() const;
};

namespace formats {
constexpr uint32_t fourcc(char a, char b, char c, char d) {
  return static_cast<uint32_t>(a) | static_cast<uint32_t>(b) << 8 | static_cast<uint32_t>(c) << 16 |
         static_cast<uint32_t>(d) << 24;
}
/// MIPI vendor (11), CSI-2 packed (1): libcamera's __mod(11, 1).
constexpr uint64_t kCsi2Packed = (uint64_t{11} << 56) | 1;

constexpr PixelFormat R8{fourcc('R', '8', ' ', ' ')};
constexpr PixelFormat R10{fourcc('R', '1', '0', ' ')};
constexpr PixelFormat R12{fourcc('R', '1', '2', ' ')};
constexpr PixelFormat R10_CSI2P{fourcc('R', '1', '0', ' '), kCsi2Packed};
constexpr PixelFormat SRGGB8{fourcc('R', 'G', 'G', 'B')};
constexpr PixelFormat SGRBG8{fourcc('G', 'R', 'B', 'G')};
constexpr PixelFormat SGBRG8{fourcc('G', 'B', 'R', 'G')};
constexpr PixelFormat SBGGR8{fourcc('B', 'A', '8', '1')};
constexpr PixelFormat SRGGB10{fourcc('R', 'G', '1', '0')};
constexpr PixelFormat SGRBG10{fourcc('B', 'A', '1', '0')};
constexpr PixelFormat SGBRG10{fourcc('G', 'B', '1', '0')};
constexpr PixelFormat SBGGR10{fourcc('B', 'G', '1', '0')};
constexpr PixelFormat SRGGB12{fourcc('R', 'G', '1', '2')};
constexpr PixelFormat SGRBG12{fourcc('B', 'A', '1', '2')};
constexpr PixelFormat SGBRG12{fourcc('G', 'B', '1', '2')};
constexpr PixelFormat SBGGR12{fourcc('B', 'G', '1', '2')};
constexpr PixelFormat SRGGB16{fourcc('R', 'G', 'B', '6')};
constexpr PixelFormat SGRBG16{fourcc('G', 'R', '1', '6')};
constexpr PixelFormat SGBRG16{fourcc('G', 'B', '1', '6')};
constexpr PixelFormat SBGGR16{fourcc('B', 'Y', 'R', '2')};
constexpr PixelFormat SRGGB10_CSI2P{fourcc('R', 'G', '1', '0'), kCsi2Packed};
constexpr PixelFormat SGRBG10_CSI2P{fourcc('B', 'A', '1', '0'), kCsi2Packed};
constexpr PixelFormat SGBRG10_CSI2P{fourcc('G', 'B', '1', '0'), kCsi2Packed};
constexpr PixelFormat SBGGR10_CSI2P{fourcc('B', 'G', '1', '0'), kCsi2Packed};
constexpr PixelFormat SRGGB12_CSI2P{fourcc('R', 'G', '1', '2'), kCsi2Packed};
constexpr PixelFormat SGRBG12_CSI2P{fourcc('B', 'A', '1', '2'), kCsi2Packed};
constexpr PixelFormat SGBRG12_CSI2P{fourcc('G', 'B', '1', '2'), kCsi2Packed};
constexpr PixelFormat SBGGR12_CSI2P{fourcc('B', 'G', '1', '2'), kCsi2Packed};
// Processed (the preview ISP's output): DRM's byte orders, so RGB888 is B, G, R in memory
// (OpenCV's BGR) and BGR888 is R, G, B; NV12 is Y then interleaved U, V at half resolution;
// YUV420 is Y, U, V planes (I420).
constexpr PixelFormat RGB888{fourcc('R', 'G', '2', '4')};
constexpr PixelFormat BGR888{fourcc('B', 'G', '2', '4')};
constexpr PixelFormat NV12{fourcc('N', 'V', '1', '2')};
constexpr PixelFormat YUV420{fourcc('Y', 'U', '1', '2')};
}  // namespace formats

/// \brief What libcamera's PixelFormatInfo says of a raw format (single plane).
struct PixelFormatInfo {
  std::string name;
  PixelFormat format;
  int bitsPerPixel = 0;      ///< effective bits (12 for 12-bit data in 16-bit words)
  bool packed = false;       ///< several pixels share bytes (MIPI CSI-2)
  int pixelsPerGroup = 0, bytesPerGroup = 0;
  int cfaOrder = -1;         ///< 0 RGGB, 1 GRBG, 2 GBRG, 3 BGGR (libcamera's ColorFilterArrangement); 5 mono
  bool isValid() const { return bitsPerPixel > 0; }
  /// libcamera's PixelFormatInfo::stride(width, 0, align).
  unsigned stride(unsigned width, unsigned align = 1) const;
};

/// The info of a supported raw format, or an invalid one.
const PixelFormatInfo& formatInfo(PixelFormat f);
/// Every raw format this interface supports.
const std::vector<PixelFormat>& rawFormats();
/// The raw format with this CFA order (0–3, or 5 for mono), bit depth and packing; invalid if none.
PixelFormat rawFormat(int cfaOrder, int bits, bool packed);

/// \brief One plane of a processed frame: where it starts in the buffer, its bytes, its stride.
struct PlaneLayout {
  unsigned offset = 0, length = 0, stride = 0;
};
/// Whether `f` is one of the processed formats (RGB888, BGR888, NV12, YUV420).
bool isProcessedFormat(PixelFormat f);
const std::vector<PixelFormat>& processedFormats();
/// libcamera's planes of a processed frame of width × height (even sizes for the YUV formats):
/// RGB888/BGR888 one plane of stride 3w; NV12 Y (stride w) and UV (stride w, h/2 rows); YUV420
/// Y (stride w), U and V (stride w/2, h/2 rows), one after another in one buffer.
std::vector<PlaneLayout> processedPlanes(PixelFormat f, unsigned width, unsigned height);
/// \brief Writes an 8-bit B, G, R image (3·width bytes a row) in processed format `f` into the
/// planes of `dst`; the YUV formats are OpenCV's BT.601 conversion (cv::COLOR_BGR2YUV_I420).
void packProcessed(const uint8_t* bgr, unsigned width, unsigned height, PixelFormat f, const std::vector<PlaneLayout>& planes,
                   uint8_t* dst);

/// \brief Writes a frame of DN (`bits` significant bits each, row-major) into `dst` in format
/// `f` with `stride` bytes per row: the DN are shifted to the format's bit depth (up or down),
/// then stored little-endian in 16-bit words (unpacked), as bytes (8-bit), or CSI-2 packed.
void packFrame(const uint16_t* dn, int bits, unsigned width, unsigned height, PixelFormat f, unsigned stride, uint8_t* dst);
/// The inverse: reads the format's values (at its own bit depth) back into DN.
std::vector<uint16_t> unpackFrame(const uint8_t* src, unsigned width, unsigned height, PixelFormat f, unsigned stride);

}  // namespace camsim::cam
