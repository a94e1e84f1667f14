// libFuzzer target for the OBJ mesh loader: any bytes in, a mesh or a std::runtime_error (which
// the scene reports as a ConfigError naming objects.N.file) out. A crash, a sanitizer report or
// a hang is a bug. Seeds: fuzz/corpus_obj/.
#include <cstddef>
#include <cstdint>
#include <stdexcept>
#include <string>

#include "scene/scene.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  try {
    camsim::parseObjMesh(text, "fuzz.obj", camsim::TransformDesc{});
  } catch (const std::runtime_error&) {
  }
  return 0;
}
