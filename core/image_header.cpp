#include "core/image_header.h"

#include <cstdint>
#include <cstring>
#include <fstream>
#include <sstream>
#include <vector>

#include "core/input_file.h"

namespace camsim {

namespace {

// The first bytes of the file: headers sit there (JPEG's SOF may follow large EXIF blocks, so
// up to 4 MiB is read).
std::string head(const std::string& path, size_t n) {
  std::ifstream f(path, std::ios::binary);
  std::string s(n, '\0');
  f.read(s.data(), static_cast<std::streamsize>(n));
  s.resize(static_cast<size_t>(f.gcount()));
  return s;
}

uint32_t be(const std::string& s, size_t at, int bytes) {
  uint32_t v = 0;
  for (int i = 0; i < bytes; ++i) v = (v << 8) | static_cast<unsigned char>(s[at + i]);
  return v;
}
uint32_t le(const std::string& s, size_t at, int bytes) {
  uint32_t v = 0;
  for (int i = bytes - 1; i >= 0; --i) v = (v << 8) | static_cast<unsigned char>(s[at + i]);
  return v;
}

[[noreturn]] void damaged(const std::string& path, const std::string& format) {
  throw InputFileError("image '" + path + "': a damaged " + format + " header");
}

ImageHeader jpeg(const std::string& s, const std::string& path) {
  for (size_t p = 2; p + 9 < s.size();) {
    if (static_cast<unsigned char>(s[p]) != 0xFF) damaged(path, "JPEG");
    const unsigned m = static_cast<unsigned char>(s[p + 1]);
    if (m == 0xFF) {
      ++p;
      continue;
    }
    if (m == 0xD8 || (m >= 0xD0 && m <= 0xD7) || m == 0x01) {
      p += 2;
      continue;
    }
    // SOF0–SOF15 except DHT (C4), JPG (C8) and DAC (CC): height then width.
    if (m >= 0xC0 && m <= 0xCF && m != 0xC4 && m != 0xC8 && m != 0xCC)
      return {"JPEG", static_cast<long long>(be(s, p + 7, 2)), static_cast<long long>(be(s, p + 5, 2))};
    const uint32_t len = be(s, p + 2, 2);
    if (len < 2) damaged(path, "JPEG");
    p += 2 + len;
  }
  damaged(path, "JPEG");
}

ImageHeader tiff(const std::string& s, const std::string& path) {
  const bool little = s[0] == 'I';
  auto u = [&](size_t at, int n) { return little ? le(s, at, n) : be(s, at, n); };
  const uint32_t ifd = u(4, 4);
  if (ifd + 2 > s.size()) damaged(path, "TIFF");
  const uint32_t entries = u(ifd, 2);
  ImageHeader h{"TIFF", 0, 0};
  for (uint32_t e = 0; e < entries && ifd + 2 + 12 * (e + 1) <= s.size(); ++e) {
    const size_t at = ifd + 2 + 12 * e;
    const uint32_t tag = u(at, 2), type = u(at + 2, 2);
    const uint32_t value = type == 3 ? u(at + 8, 2) : u(at + 8, 4);
    if (tag == 256) h.width = value;
    if (tag == 257) h.height = value;
  }
  if (h.width == 0 || h.height == 0) damaged(path, "TIFF");
  return h;
}

ImageHeader pnm(const std::string& s, const std::string& path) {
  // "P6 <w> <h> ..." with # comments.
  std::string clean;
  for (size_t i = 2; i < s.size() && i < 4096; ++i) {
    if (s[i] == '#') {
      while (i < s.size() && s[i] != '\n') ++i;
      clean += ' ';
      continue;
    }
    clean += s[i];
  }
  std::istringstream in(clean);
  long long w = 0, h = 0;
  if (!(in >> w >> h)) damaged(path, "PNM");
  return {"PNM", w, h};
}

ImageHeader hdr(const std::string& s, const std::string& path) {
  // Header lines up to a blank line, then "-Y H +X W" (or another orientation).
  const size_t blank = s.find("\n\n");
  if (blank == std::string::npos) damaged(path, "HDR");
  const size_t eol = s.find('\n', blank + 2);
  std::istringstream in(s.substr(blank + 2, eol == std::string::npos ? std::string::npos : eol - blank - 2));
  std::string a, b;
  long long n1 = 0, n2 = 0;
  if (!(in >> a >> n1 >> b >> n2) || a.size() != 2 || b.size() != 2) damaged(path, "HDR");
  return a[1] == 'Y' ? ImageHeader{"HDR", n2, n1} : ImageHeader{"HDR", n1, n2};
}

ImageHeader exr(const std::string& s, const std::string& path) {
  // Attributes after the magic and version: name\0 type\0 size(int32) value, up to an empty name.
  for (size_t p = 8; p < s.size();) {
    const size_t nameEnd = s.find('\0', p);
    if (nameEnd == std::string::npos) break;
    if (nameEnd == p) break;  // end of the header
    const size_t typeEnd = s.find('\0', nameEnd + 1);
    if (typeEnd == std::string::npos || typeEnd + 5 > s.size()) break;
    const uint32_t size = le(s, typeEnd + 1, 4);
    const size_t value = typeEnd + 5;
    if (s.compare(p, nameEnd - p, "dataWindow") == 0 && size == 16 && value + 16 <= s.size()) {
      const auto i32 = [&](size_t at) { return static_cast<int32_t>(le(s, at, 4)); };
      return {"OpenEXR", static_cast<long long>(i32(value + 8)) - i32(value) + 1,
              static_cast<long long>(i32(value + 12)) - i32(value + 4) + 1};
    }
    p = value + size;
  }
  damaged(path, "OpenEXR");
}

}  // namespace

ImageHeader readImageHeader(const std::string& path) {
  const std::string s = head(path, 4u << 20);
  const auto starts = [&](const char* magic, size_t n) { return s.size() >= n && std::memcmp(s.data(), magic, n) == 0; };
  if (starts("\x89PNG\r\n\x1a\n", 8)) {
    if (s.size() < 24 || s.compare(12, 4, "IHDR") != 0) damaged(path, "PNG");
    return {"PNG", static_cast<long long>(be(s, 16, 4)), static_cast<long long>(be(s, 20, 4))};
  }
  if (starts("\xFF\xD8", 2)) return jpeg(s, path);
  if (starts("II*\0", 4) || starts("MM\0*", 4)) return tiff(s, path);
  if (starts("BM", 2) && s.size() >= 26) {
    const auto h = static_cast<int32_t>(le(s, 22, 4));
    return {"BMP", static_cast<long long>(static_cast<int32_t>(le(s, 18, 4))), h < 0 ? -static_cast<long long>(h) : h};
  }
  if (s.size() > 2 && s[0] == 'P' && s[1] >= '1' && s[1] <= '6') return pnm(s, path);
  if (starts("#?RADIANCE", 10) || starts("#?RGBE", 6)) return hdr(s, path);
  if (starts("\x76\x2f\x31\x01", 4)) return exr(s, path);
  throw InputFileError("image '" + path + "': not a format camsim reads for textures (PNG, JPEG, TIFF, BMP, PNM, "
                       "Radiance HDR, OpenEXR)");
}

}  // namespace camsim
