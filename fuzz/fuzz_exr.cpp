// libFuzzer target for the EXR input of `camsim expose`: any bytes in a file, a validated
// irradiance image or a ConfigError out. A crash, a sanitizer report, a hang or an allocation
// past the limit (libFuzzer's -rss_limit_mb) is a bug. Seeds: fuzz/corpus_exr/ (camsim EXRs).
#include <unistd.h>

#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <string>

#include "sim/config.h"
#include "sim/pipeline.h"

namespace {

const camsim::Config& config() {
  // The sensor of the seeds (8×8, 16 bands), with a memory limit libFuzzer's RSS limit allows.
  static const camsim::Config c = camsim::parseConfig(
      "render: {memory_limit_MiB: 256}\nsensor: {resolution_px: [8, 8]}\n", "fuzz.yaml", ".", {});
  return c;
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  static const std::string path = "/tmp/camsim-fuzz-exr-" + std::to_string(::getpid()) + ".exr";
  if (FILE* f = std::fopen(path.c_str(), "wb")) {
    std::fwrite(data, 1, size, f);
    std::fclose(f);
  }
  try {
    camsim::readIrradianceInput(config(), path);
  } catch (const camsim::ConfigError&) {
  }
  return 0;
}
