// libFuzzer target for the sweep file: any bytes in a file, the expanded points or a
// ConfigError out. Seeds: docs/sweep-example.yaml and fuzz/corpus_sweep/.
#include <unistd.h>

#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <string>

#include "sim/config.h"
#include "sim/config/sweep_file.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  static const std::string path = "/tmp/camsim-fuzz-sweep-" + std::to_string(::getpid()) + ".yaml";
  if (FILE* f = std::fopen(path.c_str(), "wb")) {
    std::fwrite(data, 1, size, f);
    std::fclose(f);
  }
  try {
    camsim::config::parseSweepFile(path);
  } catch (const camsim::ConfigError&) {
  }
  return 0;
}
