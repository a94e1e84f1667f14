// One hostile case: the files it writes, a shell setup, the camsim arguments, what it must give.
#pragma once

#include <ostream>
#include <string>
#include <utility>
#include <vector>

namespace camsim::hostile {

struct Case {
  const char* name;      ///< the test's name (letters, digits, _)
  const char* category;  ///< output, file, sweep, overflow
  std::vector<std::pair<std::string, std::string>> files;  ///< path in the case's folder, contents ({d}: the folder)
  std::string args;      ///< camsim's arguments, run in the case's folder
  int code;              ///< the exit code: 2 bad input, 1 the run failed
  std::vector<std::string> expect;  ///< what the error line must name (the key, the file)
  std::string setup = {};     ///< shell, run first in the folder; a non-zero exit skips the case
  std::string teardown = {};  ///< shell, run last (unmount)
};

/// A small, fast scene: 16×12 px, 1 spp, one band.
inline const char* kScene =
    "render: {spp: 1, bands: 1}\n"
    "camera: {position_m: [0, -2, 0.5], look_at_m: [0, 0, 0.3]}\n"
    "sensor: {resolution_px: [16, 12], pixel_pitch_um: 30, cfa: mono}\n"
    "materials: {m: {type: lambert, albedo: 0.5}}\n"
    "objects: [{shape: sphere, radius_m: 0.3, material: m, transform: {translate_m: [0, 0, 0.3]}}]\n"
    "lights: [{type: point, position_m: [0, -1, 2], power_W: 10}]\n";

/// gtest prints a case by its name.
inline void PrintTo(const Case& c, std::ostream* os) { *os << c.name; }

void outputCases(std::vector<Case>& v);
void fileCases(std::vector<Case>& v);
void sweepCases(std::vector<Case>& v);
void overflowCases(std::vector<Case>& v);

}  // namespace camsim::hostile
