#include "sim/exr_io.h"

#include <OpenEXR/ImfChannelList.h>
#include <OpenEXR/ImfFloatVectorAttribute.h>
#include <OpenEXR/ImfFrameBuffer.h>
#include <OpenEXR/ImfHeader.h>
#include <OpenEXR/ImfInputFile.h>
#include <OpenEXR/ImfIntAttribute.h>
#include <OpenEXR/ImfOutputFile.h>
#include <OpenEXR/ImfStdIO.h>
#include <OpenEXR/ImfStandardAttributes.h>
#include <OpenEXR/ImfStringAttribute.h>
#include <OpenEXR/ImfVersion.h>
#include <OpenEXR/ImfThreading.h>
#include <fmt/format.h>
#include <fstream>

#include <algorithm>
#include <cstring>

#include "core/input_file.h"

#include "optics/camera.h"

namespace camsim {

void writeIrradianceExr(const std::string& path, const IrradianceImage& img,
                        const WavelengthGrid& grid, const BandValues& photopic, int threads, const Camera* camera) {
  // OpenEXR compresses line blocks in parallel; the file's bytes do not depend on the count.
  Imf::setGlobalThreadCount(threads > 1 ? threads : 0);
  const int W = img.width, H = img.height, nb = img.bands;
  const size_t n = img.pixels();
  std::vector<float> Y(n, 0.0f);
  for (size_t p = 0; p < n; ++p) {
    double y = 0.0;
    for (int b = 0; b < nb; ++b) y += static_cast<double>(photopic[b]) * img.E[p * nb + b];
    Y[p] = static_cast<float>(y);
  }
  Imf::Header header(W, H);
  header.compression() = Imf::ZIP_COMPRESSION;
  std::vector<float> lower, upper;
  for (int b = 0; b < nb; ++b) {
    header.channels().insert(fmt::format("E.b{:02d}", b), Imf::Channel(Imf::FLOAT));
    lower.push_back(static_cast<float>(grid.lower_nm(b)));
    upper.push_back(static_cast<float>(grid.upper_nm(b)));
  }
  for (const char* c : {"Y", "var.E", "depth.Z", "N.X", "N.Y", "N.Z"})
    header.channels().insert(c, Imf::Channel(Imf::FLOAT));
  header.channels().insert("id.object", Imf::Channel(Imf::UINT));
  header.channels().insert("id.material", Imf::Channel(Imf::UINT));
  if (!img.spp.empty()) header.channels().insert("spp", Imf::Channel(Imf::UINT));
  header.insert("camsim.bands", Imf::IntAttribute(nb));
  header.insert("camsim.band_lower_nm", Imf::FloatVectorAttribute(lower));
  header.insert("camsim.band_upper_nm", Imf::FloatVectorAttribute(upper));
  header.insert("camsim.units",
                Imf::StringAttribute("E.bNN: focal-plane irradiance in band NN, W/m^2; Y: "
                                     "illuminance, lx; var.E: variance of the pixel mean of the "
                                     "total irradiance, (W/m^2)^2; depth.Z: distance along the "
                                     "optical axis, m; N: world normal; id: index + 1, 0 = none"));
  if (camera) {
    // OpenEXR's camera space: x right, y up, z along the view (left-handed), and Imath's row
    // vectors, p' = p·M. So row i of the rotation part holds world axis i's components on the
    // camera's right, up (−down) and forward axes, and row 3 the translation −R·C.
    const glm::dvec3 ax[3] = {camera->right(), -camera->down(), camera->axis()};
    const glm::dvec3 C = camera->position();
    Imath::M44f w2c;  // identity
    for (int j = 0; j < 3; ++j) {
      for (int i = 0; i < 3; ++i) w2c[i][j] = static_cast<float>(ax[j][i]);
      w2c[3][j] = static_cast<float>(-(ax[j].x * C.x + ax[j].y * C.y + ax[j].z * C.z));
    }
    // NDC: (0, 0) at the display window's top-left corner, (1, 1) at its bottom-right, x right and
    // y down: x = (fx·X/Z + cx + ½)/W, y = (−fy·Y/Z + cy + ½)/H with Y up; w = Z, z discarded.
    const Intrinsics& K = camera->intrinsics();
    Imath::M44f P(0.0f, 0.0f, 0.0f, 0.0f, 0.0f, 0.0f, 0.0f, 0.0f, 0.0f, 0.0f, 0.0f, 0.0f, 0.0f, 0.0f, 0.0f, 0.0f);
    P[0][0] = static_cast<float>(K.fx / W);
    P[1][1] = static_cast<float>(-K.fy / H);
    P[2][0] = static_cast<float>((K.cx + 0.5) / W);
    P[2][1] = static_cast<float>((K.cy + 0.5) / H);
    P[2][3] = 1.0f;
    P[3][2] = 1.0f;
    Imf::addWorldToCamera(header, w2c);
    Imf::addWorldToNDC(header, w2c * P);
  }

  Imf::FrameBuffer fb;
  const size_t fs = sizeof(float);
  for (int b = 0; b < nb; ++b)
    fb.insert(fmt::format("E.b{:02d}", b),
              Imf::Slice(Imf::FLOAT, const_cast<char*>(reinterpret_cast<const char*>(&img.E[b])),
                         fs * nb, fs * nb * W));
  auto plane = [&](const char* name, const float* data, size_t stride) {
    fb.insert(name, Imf::Slice(Imf::FLOAT, const_cast<char*>(reinterpret_cast<const char*>(data)),
                               fs * stride, fs * stride * W));
  };
  plane("Y", Y.data(), 1);
  plane("var.E", img.variance.data(), 1);
  plane("depth.Z", img.depth_m.data(), 1);
  plane("N.X", img.normal.data() + 0, 3);
  plane("N.Y", img.normal.data() + 1, 3);
  plane("N.Z", img.normal.data() + 2, 3);
  const size_t us = sizeof(uint32_t);
  fb.insert("id.object", Imf::Slice(Imf::UINT, const_cast<char*>(reinterpret_cast<const char*>(img.objectId.data())), us, us * W));
  fb.insert("id.material", Imf::Slice(Imf::UINT, const_cast<char*>(reinterpret_cast<const char*>(img.materialId.data())), us, us * W));
  if (!img.spp.empty())
    fb.insert("spp", Imf::Slice(Imf::UINT, const_cast<char*>(reinterpret_cast<const char*>(img.spp.data())), us, us * W));
  Imf::OutputFile file(path.c_str(), header);
  file.setFrameBuffer(fb);
  file.writePixels(H);
}

namespace {

// The header alone, read before the library opens the file (which reads the line offset table
// the header's size implies): a small file can claim a huge image.
// Each header attribute's declared size against what the file holds: OpenEXR allocates a
// vector attribute's claimed size before reading it (fuzz_exr: a 5 KB file claiming a 2 GB
// float vector spent 13 s filling it).
void checkExrAttributes(const std::string& path) {
  std::ifstream f(path, std::ios::binary);
  f.seekg(0, std::ios::end);
  const long long size = f.tellg();
  f.seekg(8);
  auto readName = [&](const char* what) {
    std::string s;
    for (char c; f.get(c);) {
      if (c == '\0') return s;
      if (s.size() >= 255) throw InputFileError(fmt::format("an attribute {} in the header is longer than 255 bytes", what));
      s.push_back(c);
    }
    throw InputFileError("the header ends inside an attribute's name");
  };
  for (int count = 0;; ++count) {
    const std::string name = readName("name");
    if (name.empty()) return;  // the end of the header
    const std::string type = readName("type");
    int32_t bytes = 0;
    if (!f.read(reinterpret_cast<char*>(&bytes), 4)) throw InputFileError("the header ends inside attribute '" + name + "'");
    const long long remaining = size - static_cast<long long>(f.tellg());
    if (bytes < 0 || bytes > remaining)
      throw InputFileError(fmt::format("header attribute '{}' ({}) claims {} bytes, but the file holds {} more", name,
                                       type, bytes, remaining));
    f.seekg(bytes, std::ios::cur);
    if (count > 100000) throw InputFileError("the header holds more than 100 000 attributes");
  }
}

void checkExrHeader(const std::string& path, double memoryLimit_MiB) {
  checkExrAttributes(path);
  Imf::StdIFStream is(path.c_str());
  char magicAndVersion[8];
  is.read(magicAndVersion, 8);
  if (!Imf::isImfMagic(magicAndVersion)) throw InputFileError("not an OpenEXR file (no magic number)");
  int version = 0;
  std::memcpy(&version, magicAndVersion + 4, sizeof version);  // little-endian, as the format is
  Imf::Header header;
  header.readFrom(is, version);
  const Imath::Box2i dw = header.dataWindow();
  const double w = static_cast<double>(dw.max.x) - dw.min.x + 1, h = static_cast<double>(dw.max.y) - dw.min.y + 1;
  if (!(w >= 1 && h >= 1 && w <= (1 << 20) && h <= (1 << 20)))
    throw InputFileError(fmt::format("the data window is {}x{} px, not an image size camsim reads", w, h));
  size_t channels = 0;
  for (auto it = header.channels().begin(); it != header.channels().end(); ++it) ++channels;
  const double mib = w * h * static_cast<double>(std::max<size_t>(channels, 1)) * sizeof(float) / (1024.0 * 1024.0);
  if (mib > memoryLimit_MiB)
    throw InputFileError(fmt::format("the header claims {}x{} px × {} channels, {:.0f} MiB as float, more than "
                                     "render.memory_limit_MiB = {:g}",
                                     w, h, channels, mib, memoryLimit_MiB));
}

}  // namespace

ExrChannels readExr(const std::string& path, double memoryLimit_MiB) {
  checkInputFile(path, kMaxImageFileBytes, "EXR file");
  checkExrHeader(path, memoryLimit_MiB);
  Imf::InputFile file(path.c_str());
  const Imath::Box2i dw = file.header().dataWindow();
  ExrChannels out;
  out.width = dw.max.x - dw.min.x + 1;
  out.height = dw.max.y - dw.min.y + 1;
  Imf::FrameBuffer fb;
  const size_t n = static_cast<size_t>(out.width) * out.height;
  for (auto it = file.header().channels().begin(); it != file.header().channels().end(); ++it) {
    auto& v = out.channels[it.name()];
    v.assign(n, 0.0f);
    char* base = reinterpret_cast<char*>(v.data()) -
                 (static_cast<ptrdiff_t>(dw.min.x) + static_cast<ptrdiff_t>(dw.min.y) * out.width) *
                     static_cast<ptrdiff_t>(sizeof(float));
    fb.insert(it.name(), Imf::Slice(Imf::FLOAT, base, sizeof(float), sizeof(float) * out.width));
  }
  file.setFrameBuffer(fb);
  file.readPixels(dw.min.y, dw.max.y);
  for (auto it = file.header().begin(); it != file.header().end(); ++it) {
    if (const auto* s = dynamic_cast<const Imf::StringAttribute*>(&it.attribute()))
      out.stringAttributes[it.name()] = s->value();
    if (const auto* v = dynamic_cast<const Imf::FloatVectorAttribute*>(&it.attribute()))
      out.floatVectorAttributes[it.name()] = v->value();
    if (const auto* m = dynamic_cast<const Imf::M44fAttribute*>(&it.attribute())) {
      auto& dst = out.matrixAttributes[it.name()];
      for (int i = 0; i < 4; ++i)
        for (int j = 0; j < 4; ++j) dst.push_back(m->value()[i][j]);
    }
    if (const auto* i = dynamic_cast<const Imf::IntAttribute*>(&it.attribute()))
      out.intAttributes[it.name()] = i->value();
  }
  return out;
}

void writeFloatChannelsExr(const std::string& path, int width, int height,
                           const std::vector<std::pair<std::string, const std::vector<float>*>>& channels,
                           const std::string& units) {
  Imf::Header header(width, height);
  header.compression() = Imf::ZIP_COMPRESSION;
  header.insert("camsim.units", Imf::StringAttribute(units));
  Imf::FrameBuffer fb;
  for (const auto& [name, data] : channels) {
    header.channels().insert(name, Imf::Channel(Imf::FLOAT));
    fb.insert(name, Imf::Slice(Imf::FLOAT, const_cast<char*>(reinterpret_cast<const char*>(data->data())),
                               sizeof(float), sizeof(float) * width));
  }
  Imf::OutputFile file(path.c_str(), header);
  file.setFrameBuffer(fb);
  file.writePixels(height);
}

void writeScalarExr(const std::string& path, int width, int height, const std::vector<float>& data,
                    const std::string& name, const std::string& units) {
  writeFloatChannelsExr(path, width, height, {{name, &data}}, units);
}

}  // namespace camsim
