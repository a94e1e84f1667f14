// The layers, by #include: sim → render → scene, optics, sensor → core. Every source file of a
// stage includes only its own stage's headers and those of the stages below it; sensor and
// optics never see scene (nor Embree), render never sees the sensor, core sees nothing else.
// (cmake/layers.cmake checks the libraries' link closures the same way.)
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <map>
#include <regex>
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

// Each project header a file includes, as "folder/name.h", and system headers it names.
std::vector<std::string> includes(const fs::path& file) {
  std::ifstream in(file);
  std::vector<std::string> out;
  const std::regex quoted(R"re(^\s*#\s*include\s*"([^"]+)")re"), angled(R"re(^\s*#\s*include\s*<([^>]+)>)re");
  std::smatch m;
  for (std::string line; std::getline(in, line);) {
    if (std::regex_search(line, m, quoted)) out.push_back(m[1]);
    else if (std::regex_search(line, m, angled)) out.push_back("<" + std::string(m[1]) + ">");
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
