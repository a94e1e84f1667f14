// Hostile input: each case runs the camsim command on input a hostile or careless user could
// give, and asserts the exit code (2: bad input, 1: the run failed), that the one error line
// names the key or file at fault, that nothing was written (the case's folder holds exactly what
// it held before: no output folder, no staging folder), and that camsim neither hangs (killed
// after 120 s) nor grows without bound (an address-space limit, outside the sanitizer build).
// The cases are data: tests/hostile/cases_*.cpp, one file per category.
#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include "hostile_case.h"

namespace camsim::hostile {
namespace {

namespace fs = std::filesystem;

std::vector<Case> allCases() {
  std::vector<Case> v;
  for (auto* add : {&outputCases, &fileCases, &sweepCases, &overflowCases}) add(v);
  return v;
}

std::string slurp(const fs::path& p) {
  std::ifstream f(p, std::ios::binary);
  std::stringstream s;
  s << f.rdbuf();
  return s.str();
}

// Every entry below d, with its type and size: what "nothing was written" compares.
std::vector<std::string> listing(const fs::path& d) {
  std::vector<std::string> out;
  std::error_code ec;
  for (fs::recursive_directory_iterator it(d, fs::directory_options::none, ec), end; !ec && it != end;
       it.increment(ec)) {
    const fs::file_status st = it->symlink_status(ec);
    std::string e = fs::relative(it->path(), d, ec).string();
    if (fs::is_regular_file(st)) e += " " + std::to_string(fs::file_size(it->path(), ec));
    else if (fs::is_directory(st)) e += "/";
    else e += " (special)";
    out.push_back(e);
    if (fs::is_directory(st) && fs::is_symlink(st)) it.disable_recursion_pending();
  }
  std::sort(out.begin(), out.end());
  return out;
}

// Replaces every {d} in s by the case's folder, {camsim} by the command, {forge} by camsim_exr_forge.
std::string expand(std::string s, const fs::path& d) {
  for (size_t p; (p = s.find("{d}")) != std::string::npos;) s.replace(p, 3, d.string());
  for (size_t p; (p = s.find("{camsim}")) != std::string::npos;) s.replace(p, 8, CAMSIM_EXE);
  for (size_t p; (p = s.find("{forge}")) != std::string::npos;) s.replace(p, 7, CAMSIM_EXR_FORGE);
  return s;
}

int shell(const std::string& cmd) {
  const int status = std::system(cmd.c_str());
  return WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
}

class Hostile : public ::testing::TestWithParam<Case> {};

TEST_P(Hostile, RefusedWithOneLineNamingTheCauseAndNothingWritten) {
  const Case& c = GetParam();
  const fs::path root = fs::temp_directory_path() / ("camsim_hostile_" + std::to_string(::getpid()));
  const fs::path d = root / c.name;
  fs::remove_all(d);
  fs::create_directories(d);
  for (const auto& [name, text] : c.files) {
    fs::create_directories((d / name).parent_path());
    std::ofstream(d / name, std::ios::binary) << expand(text, d);
  }
  if (!c.setup.empty() && shell("cd " + d.string() + " && " + expand(c.setup, d)) != 0) {
    shell("cd " + d.string() + " && " + expand(c.teardown, d) + " 2>/dev/null");
    fs::remove_all(d);
    GTEST_SKIP() << "the setup needs what this machine lacks (root, mount): " << c.setup;
  }
  const std::vector<std::string> before = listing(d);
  const fs::path err = root / (std::string(c.name) + ".err");
  std::string limit;
#ifndef CAMSIM_SANITIZE
  limit = "ulimit -v 8388608; ";  // 8 GiB of address space: growth without bound fails, not the machine
#endif
  const int code = shell("cd " + d.string() + " && " + limit + "exec timeout -s KILL 120 " + CAMSIM_EXE + " " +
                         expand(c.args, d) + " >/dev/null 2>" + err.string());
  const std::string msg = slurp(err);
  const std::vector<std::string> after = listing(d);
  if (!c.teardown.empty()) shell("cd " + d.string() + " && " + expand(c.teardown, d));

  EXPECT_EQ(code, c.code) << c.args << "\n" << msg;
  // One error line, the last; progress lines may come before it.
  const size_t at = msg.rfind("camsim: error: ");
  ASSERT_NE(at, std::string::npos) << msg;
  const std::string line = msg.substr(at);
  EXPECT_EQ(std::count(line.begin(), line.end(), '\n'), 1) << "one line, the last: " << msg;
  EXPECT_EQ(msg.find("camsim: error: "), at) << "one error line: " << msg;
  EXPECT_EQ(msg.find("internal error"), std::string::npos) << msg;
  for (const auto& e : c.expect) EXPECT_NE(line.find(expand(e, d)), std::string::npos) << "names '" << e << "': " << line;
  EXPECT_EQ(after, before) << "the case's folder changed: something was written or left behind";
  if (!HasFailure()) {
    fs::remove_all(d);
    fs::remove(err);
  }
}

INSTANTIATE_TEST_SUITE_P(Cases, Hostile, ::testing::ValuesIn(allCases()),
                         [](const ::testing::TestParamInfo<Case>& i) { return std::string(i.param.name); });

TEST(HostileCases, AtLeast120WithUniqueNamesAcrossEveryCategory) {
  const std::vector<Case> v = allCases();
  EXPECT_GE(v.size(), 120u);
  std::vector<std::string> names;
  for (const auto& c : v) names.push_back(c.name);
  std::sort(names.begin(), names.end());
  EXPECT_EQ(std::adjacent_find(names.begin(), names.end()), names.end()) << "case names are unique";
  for (const char* cat : {"output", "file", "sweep", "overflow"})
    EXPECT_GT(std::count_if(v.begin(), v.end(), [&](const Case& c) { return std::string(c.category) == cat; }), 0)
        << cat;
}

}  // namespace
}  // namespace camsim::hostile
