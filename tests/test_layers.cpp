// The layers, by #include: sim → render → scene, optics, sensor → core. Every source file of a
// stage includes only its own stage's headers and those of the stages below it; sensor and
// optics never see scene (nor Embree), render never sees the sensor, core sees nothing else.
// (cmake/layers.cmake checks the libraries' link closures the same way.)
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <map>
#include <set>
#include <string>

namespace camsim {
namespace {

namespace fs = std::filesystem;

const std::map<std::string, std::set<std::string>> kAllowed = {
    {"core", {"core"}},
    {"scene", {"scene", "core"}},
    {"optics", {"optics", "core"}},
    {"sensor", {"sensor", "core"}},
    {"render", {"render", "scene", "optics", "core"}},
    {"sim", {"sim", "render", "scene", "optics", "sensor", "core", "generated"}},
};

// What a file includes: project headers as "folder/name.h", system headers as "<name>".
std::vector<std::string> includes(const fs::path& file) {
  std::ifstream in(file);
  std::vector<std::string> out;
  for (std::string line; std::getline(in, line);) {
    const size_t hash = line.find_first_not_of(" \t");
    if (hash == std::string::npos || line[hash] != '#') continue;
    const size_t kw = line.find_first_not_of(" \t", hash + 1);
    if (kw == std::string::npos || line.compare(kw, 7, "include") != 0) continue;
    const size_t open = line.find_first_of("\"<", kw + 7);
    if (open == std::string::npos) continue;
    const size_t close = line.find(line[open] == '"' ? '"' : '>', open + 1);
    if (close == std::string::npos) continue;
    const std::string name = line.substr(open + 1, close - open - 1);
    out.push_back(line[open] == '"' ? name : "<" + name + ">");
  }
  return out;
}

}  // namespace

TEST(Layers, EveryStageIncludesOnlyTheStagesBelowIt) {
  size_t files = 0;
  for (const auto& [stage, allowed] : kAllowed) {
    for (const auto& e : fs::recursive_directory_iterator(fs::path(CAMSIM_SOURCE_DIR) / stage)) {
      const std::string ext = e.path().extension().string();
      if (ext != ".h" && ext != ".cpp") continue;
      ++files;
      for (const std::string& inc : includes(e.path())) {
        if (inc.front() == '<') {
          // Embree is the scene's (and the render stage's, which traces through it).
          if (inc.rfind("<embree", 0) == 0) {
            EXPECT_TRUE(stage == "scene" || stage == "render" || stage == "sim") << e.path() << " includes " << inc;
          }
          continue;
        }
        const std::string folder = inc.substr(0, inc.find('/'));
        if (inc.find('/') == std::string::npos || (!kAllowed.count(folder) && folder != "generated")) continue;
        EXPECT_TRUE(allowed.count(folder)) << e.path().lexically_relative(CAMSIM_SOURCE_DIR) << " (" << stage
                                           << ") includes " << inc;
      }
    }
  }
  EXPECT_GT(files, 50u) << "the stages' sources were found";
}

}  // namespace camsim
