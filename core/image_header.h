// An image file's size from its header alone, so that the memory a texture will take is checked
// before a decoder allocates it (a 186 KB PNG can hold 8000² pixels).
#pragma once

#include <string>

namespace camsim {

struct ImageHeader {
  std::string format;  ///< "PNG", "JPEG", "TIFF", "BMP", "PNM", "HDR", "OpenEXR"
  long long width = 0, height = 0;
};

/// Reads the width and height from the header of a PNG, JPEG, TIFF, BMP, PNM, Radiance HDR or
/// OpenEXR file. Throws InputFileError (core/input_file.h) for another format or a damaged header.
ImageHeader readImageHeader(const std::string& path);

}  // namespace camsim
