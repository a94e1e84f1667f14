// A 16-bit greyscale PNG encoder for raw frames (ISO/IEC 15948; RFC 1950/1951 for the zlib
// stream): per row the filter (none, sub or up) with the smallest sum of magnitudes, then
// deflate blocks of literals and of runs (matches at distance 1), each block with its own
// Huffman code. A raw frame's low bytes are shot noise, which no longer match finds: OpenCV's
// zlib encoder spent 1.2 ms on a 320×240 frame for a file some 4 % smaller than these blocks,
// made in 0.5 ms (bench/RESULTS.md). A frame of few distinct bytes (a noise-free render) is
// left to zlib, whose longer matches make it far smaller.
#pragma once

#include <cstdint>
#include <string>

namespace camsim {

/// \brief The PNG file of a width × height 16-bit greyscale image (row-major), with `chunks`
/// (whole chunks, as pngChunk makes them) between IHDR and the image data. Empty when the
/// blocks would take less than `minShare` of the filtered bytes (few distinct bytes): the
/// caller then encodes with zlib, whose longer matches do better there.
std::string png16Literal(const uint16_t* px, int width, int height, const std::string& chunks,
                         double minShare = 0.25);

/// A PNG chunk: length, type, data and the CRC-32 of type and data (ISO/IEC 15948 §5.3).
std::string pngChunk(const std::string& type, const std::string& data);

}  // namespace camsim
