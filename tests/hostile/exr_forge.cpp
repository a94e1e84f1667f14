// camsim_exr_forge IN OUT [--floats NAME=a,b,...] [--drop CHANNEL] [--add CHANNEL] [--nan CHANNEL]
// Copies an OpenEXR file, changing what the hostile cases need: a float-vector attribute (the
// band edges), a channel removed, a channel added (zeros), a channel's first pixel set to NaN.
// A test tool: it writes the files camsim must refuse.
#include <OpenEXR/ImfChannelList.h>
#include <OpenEXR/ImfFloatVectorAttribute.h>
#include <OpenEXR/ImfFrameBuffer.h>
#include <OpenEXR/ImfHeader.h>
#include <OpenEXR/ImfInputFile.h>
#include <OpenEXR/ImfOutputFile.h>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <limits>
#include <map>
#include <string>
#include <vector>

int main(int argc, char** argv) {
  if (argc < 3) {
    std::fprintf(stderr, "usage: camsim_exr_forge IN OUT [--floats NAME=a,b,...] [--drop CH] [--add CH] [--nan CH]\n");
    return 2;
  }
  try {
    Imf::InputFile in(argv[1]);
    Imf::Header header = in.header();
    const Imath::Box2i dw = header.dataWindow();
    const int W = dw.max.x - dw.min.x + 1, H = dw.max.y - dw.min.y + 1;
    std::map<std::string, std::vector<float>> planes;
    Imf::FrameBuffer fb;
    for (auto it = header.channels().begin(); it != header.channels().end(); ++it) {
      auto& v = planes[it.name()];
      v.assign(static_cast<size_t>(W) * H, 0.0f);
      fb.insert(it.name(), Imf::Slice(Imf::FLOAT, reinterpret_cast<char*>(v.data()), sizeof(float), sizeof(float) * W));
    }
    in.setFrameBuffer(fb);
    in.readPixels(dw.min.y, dw.max.y);
    for (int i = 3; i + 1 < argc; i += 2) {
      const std::string opt = argv[i], arg = argv[i + 1];
      if (opt == "--floats") {
        const auto eq = arg.find('=');
        std::vector<float> values;
        for (size_t p = eq + 1; p <= arg.size();) {
          const size_t c = arg.find(',', p);
          const std::string t = arg.substr(p, c == std::string::npos ? std::string::npos : c - p);
          values.push_back(t == "inf" ? std::numeric_limits<float>::infinity()
                           : t == "nan" ? std::numeric_limits<float>::quiet_NaN()
                                        : std::strtof(t.c_str(), nullptr));
          if (c == std::string::npos) break;
          p = c + 1;
        }
        header.insert(arg.substr(0, eq), Imf::FloatVectorAttribute(values));
      } else if (opt == "--drop") {
        planes.erase(arg);
      } else if (opt == "--add") {
        planes[arg].assign(static_cast<size_t>(W) * H, 0.0f);
      } else if (opt == "--nan") {
        planes.at(arg)[0] = std::numeric_limits<float>::quiet_NaN();
      } else {
        std::fprintf(stderr, "camsim_exr_forge: unknown option %s\n", opt.c_str());
        return 2;
      }
    }
    Imf::ChannelList channels;
    for (const auto& [name, v] : planes) channels.insert(name, Imf::Channel(Imf::FLOAT));
    header.channels() = channels;
    Imf::FrameBuffer out;
    for (auto& [name, v] : planes)
      out.insert(name, Imf::Slice(Imf::FLOAT, reinterpret_cast<char*>(v.data()), sizeof(float), sizeof(float) * W));
    Imf::OutputFile file(argv[2], header);
    file.setFrameBuffer(out);
    file.writePixels(H);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "camsim_exr_forge: %s\n", e.what());
    return 1;
  }
  return 0;
}
