// The smallest program that renders with camsim as a library: the built-in default scene (or a
// config file), one frame in memory through the render and sensor stages, no files but the raw
// frame. Built in the source tree and, in CI, against the installed package (find_package or
// pkg-config) from outside it.
//
//   camsim_render_frame [CONFIG] [--set key.path=value]... --out RAW.png
// Prints the frame's size, its estimated render error and its mean DN; exit 0 on success,
// 2 on a bad config (with camsim's file:line message), 1 otherwise.
#include <cstdio>
#include <exception>
#include <string>
#include <vector>

#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>

#include "sim/config.h"
#include "sim/default_config.h"
#include "sim/errors.h"
#include "sim/frame.h"

int main(int argc, char** argv) {
  std::string configPath, out;
  std::vector<camsim::Override> overrides;
  try {
    for (int i = 1; i < argc; ++i) {
      const std::string a = argv[i];
      if (a == "--out" && i + 1 < argc) out = argv[++i];
      else if (a == "--set" && i + 1 < argc) overrides.push_back(camsim::parseOverride(argv[++i]));
      else configPath = a;
    }
    if (out.empty()) {
      std::fprintf(stderr, "usage: camsim_render_frame [CONFIG] [--set key=value]... --out RAW.png\n");
      return 2;
    }
    const camsim::Config cfg = configPath.empty()
                                   ? camsim::parseConfig(camsim::defaultConfigYaml(), "<built-in default>", ".", overrides)
                                   : camsim::loadConfigFile(configPath, overrides);
    const camsim::FrameJob job = camsim::makeFrameJob(cfg);
    const camsim::RenderedFrame frame = camsim::renderFrame(job, 2);
    const camsim::Sensor sensor(cfg.sensor, cfg.pixels, job.grid());
    const camsim::ExposedFrame exposed = camsim::exposeFrame(sensor, frame.image, camsim::frameSeedOf(cfg), 2);
    double sum = 0.0;
    for (uint16_t v : exposed.raw.dn) sum += v;
    std::printf("%dx%d px, %d bands, mean relative std. error %.4f, mean DN %.2f\n", exposed.raw.width,
                exposed.raw.height, job.grid().bands(), frame.stats.meanRelativeStdError,
                sum / static_cast<double>(exposed.raw.dn.size()));
    const cv::Mat m(exposed.raw.height, exposed.raw.width, CV_16UC1, const_cast<uint16_t*>(exposed.raw.dn.data()));
    if (!cv::imwrite(out, m)) {
      std::fprintf(stderr, "camsim_render_frame: cannot write '%s'\n", out.c_str());
      return 1;
    }
    return 0;
  } catch (const camsim::ConfigError& e) {
    std::fprintf(stderr, "camsim_render_frame: error: %s\n", e.what());
    return 2;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "camsim_render_frame: error: %s\n", e.what());
    return 1;
  }
}
