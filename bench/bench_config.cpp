// Config parsing, as a sweep does it for every point: the built-in default scene with a point's
// overrides (an exposure and a gain), parsed again and again on one thread. Reports the time
// per parse, the best of several rounds.
//
//   build/bench/bench_config [--parses N] [--rounds R]
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <string>
#include <vector>

#include "sim/config.h"
#include "sim/default_config.h"

int main(int argc, char** argv) {
  int parses = 200, rounds = 5;
  for (int i = 1; i + 1 < argc; i += 2) {
    if (!std::strcmp(argv[i], "--parses")) parses = std::max(1, std::atoi(argv[i + 1]));
    else if (!std::strcmp(argv[i], "--rounds")) rounds = std::max(1, std::atoi(argv[i + 1]));
  }
  const std::string text = camsim::defaultConfigYaml();
  double best = 1e30;
  size_t sink = 0;
  for (int r = 0; r < rounds; ++r) {
    const auto t0 = std::chrono::steady_clock::now();
    for (int i = 0; i < parses; ++i) {
      const std::vector<camsim::Override> ov = {
          camsim::Override{"sensor.resolution_px", "[320, 240]", "set"},
          camsim::Override{"sensor.exposure_time_ms", std::to_string(0.5 + 0.01 * i), "axis"},
          camsim::Override{"sensor.analogue_gain", std::to_string(1 + i % 10), "axis"}};
      const camsim::Config c = camsim::parseConfig(text, "default.yaml", ".", ov);
      sink += c.scene.shapes.size();
    }
    best = std::min(best, std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count() / parses);
  }
  std::printf("config parse (the default scene, 3 overrides), one thread: %.3f ms per parse, best of %d rounds of %d "
              "(%zu shapes)\n",
              best * 1e3, rounds, parses, sink / static_cast<size_t>(rounds * parses));
  return 0;
}
