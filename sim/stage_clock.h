// Wall times of the stages of a run, in the order they ran: metadata.json's "stages".
#pragma once

#include <chrono>
#include <nlohmann/json.hpp>
#include <string>
#include <type_traits>
#include <utility>
#include <vector>

namespace camsim {

class StageClock {
 public:
  explicit StageClock(nlohmann::json& stages) : stages_(stages) {}
  /// Runs f() as stage `name` and records its wall time; returns what f returns.
  template <class F>
  auto run(const std::string& name, F&& f) {
    const auto t0 = std::chrono::steady_clock::now();
    if constexpr (std::is_void_v<decltype(f())>) {
      f();
      record(name, t0);
    } else {
      auto r = f();
      record(name, t0);
      return r;
    }
  }
  void add(const std::string& name, double seconds) { stages_.push_back({{"stage", name}, {"seconds", seconds}}); }
  void add(const std::vector<std::pair<std::string, double>>& stages) {
    for (const auto& [name, seconds] : stages) add(name, seconds);
  }

 private:
  void record(const std::string& name, std::chrono::steady_clock::time_point t0) {
    add(name, std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count());
  }
  nlohmann::json& stages_;
};

}  // namespace camsim
