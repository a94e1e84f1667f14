#include "sim/dng.h"
#include "sim/sweep.h"

#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <atomic>
#include <functional>
#include <memory>
#include <mutex>
#include <thread>
#include <chrono>
#include <cmath>
#include <cstdlib>
#include <ctime>
#include <tuple>
#include <filesystem>
#include <fmt/format.h>
#include <fstream>
#include <map>
#include <optional>
#include <nlohmann/json.hpp>
#include <sstream>

#include "core/sampler.h"
#include "sensor/sensor.h"
#include "sim/config.h"
#include "sim/config/sweep_file.h"
#include "sim/default_config.h"
#include "core/photometry.h"
#include "sim/exr_io.h"
#include "sim/finite_json.h"
#include "sim/output_dir.h"
#include "sim/frame.h"
#include "sim/plot.h"
#include "sim/progress.h"
#include "sim/raw_preview.h"

namespace camsim {

using nlohmann::json;
namespace fs = std::filesystem;

using config::Assignment;
using config::Point;
using config::Sweep;
using config::fnv1a;

namespace {

Config pointConfig(const Sweep& sw, const Point& pt, uint64_t renderSeed) {
  std::vector<Override> ov;
  auto add = [&](const std::string& k, const std::string& v) { ov.push_back({k, v, fmt::format("{} (sweep point {})", sw.file, pt.id) + ": " + k + "=" + v}); };
  for (const auto& [k, v] : sw.fixed) add(k, v);
  for (const auto& [k, v] : pt.params) add(k, v);
  add("render.seed", std::to_string(renderSeed));
  add("sensor.frame_seed", std::to_string(pt.seed));
  Config cfg = parseConfig(sw.baseText, sw.baseName, sw.baseDir, ov);
  if (cfg.sequence.enabled)
    throw ConfigError(fmt::format("{}: sequence: a sweep's points are still frames, and this base config defines a sequence of "
                                  "{} frames; sweep a config without `sequence:`, or render the sequence with `camsim render`",
                                  sw.baseName, cfg.sequence.frames));
  return cfg;
}

const char* channelName(Cfa cfa, int c) {
  if (cfa == Cfa::Mono) return "Y";
  return c == 0 ? "R" : c == 1 ? "G" : "B";
}

// Points done out of the total, renders and reuse, and the time left: one line redrawn in
// place on a terminal, else a plain line at every tenth of the way (and at the end).
class SweepProgress {
 public:
  SweepProgress(size_t toRun, size_t skipped, bool tty) : toRun_(toRun), skipped_(skipped), tty_(tty) {}
  void pointDone(size_t renders) {
    ++done_;
    renders_ = renders;
    const int decile = toRun_ ? static_cast<int>(10 * done_ / toRun_) : 10;
    if (tty_ || decile > lastDecile_ || done_ == toRun_) print();
    lastDecile_ = decile;
  }
  void finish() {
    if (tty_ && drawn_) std::fputc('\n', stderr);
  }

 private:
  void print() {
    const double s = std::chrono::duration<double>(std::chrono::steady_clock::now() - start_).count();
    const double eta = done_ ? s / done_ * (toRun_ - done_) : 0.0;
    const size_t total = toRun_ + skipped_, reused = done_ > renders_ ? done_ - renders_ : 0;
    std::string line = fmt::format("sweep: {}/{} points ({} done before), {} render{}, {} reused, {:.0f} s, ETA {:.0f} s",
                                   done_ + skipped_, total, skipped_, renders_, renders_ == 1 ? "" : "s", reused, s, eta);
    if (tty_) {
      const int width = 24, filled = toRun_ ? static_cast<int>(width * done_ / toRun_) : width;
      std::fprintf(stderr, "\r[%s%s] %s\033[K", std::string(filled, '#').c_str(), std::string(width - filled, '.').c_str(),
                   line.c_str());
      drawn_ = true;
    } else {
      std::fprintf(stderr, "camsim: %s\n", line.c_str());
    }
    std::fflush(stderr);
  }
  size_t toRun_, skipped_, done_ = 0, renders_ = 0;
  bool tty_, drawn_ = false;
  int lastDecile_ = 0;
  std::chrono::steady_clock::time_point start_ = std::chrono::steady_clock::now();
};

// The sweep's plots: mean DN and SNR of the green (or mono) channel against the first numeric
// axis, one line per combination of the other axes' values (at most 10).
void writeSweepPlots(OutputDir& top, const Sweep& sw, const std::vector<json>& rows) {
  if (sw.points.empty()) return;
  std::vector<std::string> keys;
  for (const auto& [k, v] : sw.points.front().params) keys.push_back(k);
  std::vector<const json*> ok;
  for (const auto& r : rows)
    if (!r.contains("error") && r.contains("channels")) ok.push_back(&r);
  if (ok.size() < 2) return;
  auto numeric = [](const std::string& v, double& out) {
    char* end = nullptr;
    out = std::strtod(v.c_str(), &end);
    return end && *end == '\0' && end != v.c_str() && std::isfinite(out);
  };
  std::string xKey;
  for (const auto& k : keys) {
    bool all = true;
    double v;
    for (const json* r : ok) all = all && numeric((*r)["params"].value(k, std::string()), v);
    if (all) {
      xKey = k;
      break;
    }
  }
  if (xKey.empty()) return;
  const json& chans = (*ok.front())["channels"];
  const std::string ch = chans.contains("G") ? "G" : chans.contains("Y") ? "Y" : chans.begin().key();
  std::map<std::string, std::pair<std::vector<double>, std::vector<double>>> snr, dn;
  std::vector<std::string> order;
  double lo = 1e300, hi = -1e300;
  for (const json* r : ok) {
    std::string label;
    for (const auto& k : keys)
      if (k != xKey) label += (label.empty() ? "" : ", ") + k + "=" + (*r)["params"].value(k, std::string());
    if (!snr.count(label)) order.push_back(label);
    double x;
    numeric((*r)["params"].value(xKey, std::string()), x);
    lo = std::min(lo, x), hi = std::max(hi, x);
    const json& c = (*r)["channels"][ch];
    dn[label].first.push_back(x), dn[label].second.push_back(c["mean_DN"].get<double>());
    snr[label].first.push_back(x);
    snr[label].second.push_back(c["snr_dB"].is_null() ? std::nan("") : c["snr_dB"].get<double>());
  }
  static const unsigned palette[] = {0x1f77b4, 0xff7f0e, 0x2ca02c, 0xd62728, 0x9467bd,
                                     0x8c564b, 0xe377c2, 0x7f7f7f, 0xbcbd22, 0x17becf};
  const bool logX = lo > 0 && hi / lo > 50;
  for (const auto& [name, data, yLabel] :
       {std::make_tuple("snr.png", &snr, std::string("SNR, ") + ch + " (dB)"),
        std::make_tuple("mean_dn.png", &dn, std::string("mean DN, ") + ch)}) {
    PlotSpec spec{fmt::format("{} points{}", ok.size(), order.size() > 10 ? " (first 10 lines)" : ""), xKey, yLabel,
                  logX, false, {}};
    for (size_t i = 0; i < order.size() && i < 10; ++i) {
      PlotSeries line;
      line.style = PlotSeries::Style::Line;
      line.rgb = palette[i];
      line.label = order[i].empty() ? std::string() : order[i];
      auto& [xs, ys] = (*data)[order[i]];
      line.x = xs, line.y = ys;
      PlotSeries dots = line;
      dots.style = PlotSeries::Style::Markers;
      dots.label.clear();
      spec.series.push_back(line);
      spec.series.push_back(dots);
    }
    writePlotPng(top.stage(name), spec);
  }
}

// The dry run: the points, which render each shares and which shard runs it.
std::string dryRunListing(const Sweep& sw, const std::vector<std::string>& order,
                          const std::map<std::string, std::vector<size_t>>& groups, int shardCount) {
  std::string s = fmt::format("{} points, {} renders (points in a render group share one render)\n", sw.points.size(), order.size());
  for (size_t g = 0; g < order.size(); ++g) {
    s += fmt::format("render {}: {}\n", g, order[g].empty() ? "(base)" : order[g]);
    for (size_t i : groups.at(order[g])) {
      const Point& p = sw.points[i];
      std::string params;
      for (const auto& [k, v] : p.params) params += k + "=" + v + " ";
      s += fmt::format("  point {} id {} seed {} shard {}: {}\n", p.index, p.id, p.seed,
                       p.index % static_cast<size_t>(shardCount), params);
    }
  }
  return s;
}

// A point's stored result, if it is whole: a JSON object whose "row" is an object with the
// point's config hash. Anything else (truncated, edited, from another program) counts as no
// result, so the point is run again.
std::optional<json> readPointResult(const fs::path& file, bool needsHash) {
  std::error_code ec;
  if (!fs::is_regular_file(file, ec) || fs::file_size(file, ec) > (64u << 20)) return std::nullopt;
  std::ifstream f(file);
  json j = json::parse(f, nullptr, false);
  if (j.is_discarded() || !j.is_object() || !j.contains("row") || !j["row"].is_object()) return std::nullopt;
  if (needsHash && !(j["row"].contains("config_hash") && j["row"]["config_hash"].is_string())) return std::nullopt;
  if (j.contains("timing") && !j["timing"].is_object()) j.erase("timing");
  return j;
}

// A point's row: its id, seed and parameters.
json rowOf(const Sweep& sw, const Point& pt) {
  json row = {{"point", pt.index}, {"id", pt.id}, {"seed", pt.seed}};
  for (const auto& [k, v] : sw.fixed) row["params"][k] = v;
  for (const auto& [k, v] : pt.params) row["params"][k] = v;
  return row;
}

// Per channel of a frame pair: mean DN, temporal noise (EMVA: σ² = var(A − B)/2, which cancels
// fixed-pattern noise), SNR, saturated fraction.
json channelStats(const Sensor& sensor, const RawFrame& a, const RawFrame& b) {
  const SensorDesc& d = sensor.desc();
  const double maxDn = std::ldexp(1.0, d.adcBits) - 1.0;
  // One pass over the frame, each pixel into its channel's sums.
  struct Sums {
    double sum = 0, sd = 0, sd2 = 0;
    size_t n = 0, sat = 0;
  };
  std::vector<Sums> per(static_cast<size_t>(d.channels()));
  const uint16_t top = static_cast<uint16_t>(maxDn);
  for (int y = 0; y < a.height; ++y) {
    // The row's sums in integers, by the parity of x (the pattern's two channels of the row):
    // exact, as the per-pixel sums in doubles were up to 2⁵³.
    int64_t sum[2] = {}, sd[2] = {}, sd2[2] = {}, sat[2] = {};
    const uint16_t* const A = a.dn.data() + static_cast<size_t>(y) * a.width;
    const uint16_t* const B = b.dn.data() + static_cast<size_t>(y) * a.width;
    for (int x = 0; x < a.width; ++x) {
      const int k = x & 1;
      const int64_t diff = static_cast<int64_t>(A[x]) - B[x];
      sum[k] += A[x];
      sd[k] += diff;
      sd2[k] += diff * diff;
      sat[k] += A[x] >= top;
    }
    for (int k = 0; k < 2 && k < a.width; ++k) {
      Sums& s = per[static_cast<size_t>(sensor.channelAt(k, y))];
      s.sum += static_cast<double>(sum[k]);
      s.sd += static_cast<double>(sd[k]);
      s.sd2 += static_cast<double>(sd2[k]);
      s.sat += static_cast<size_t>(sat[k]);
      s.n += static_cast<size_t>((a.width - k + 1) / 2);
    }
  }
  json channels;
  for (int c = 0; c < d.channels(); ++c) {
    const Sums& s = per[static_cast<size_t>(c)];
    const double n = static_cast<double>(s.n);
    const double mean = s.sum / n, dm = s.sd / n;
    const double temporal = std::sqrt(std::max(0.0, (s.sd2 / n - dm * dm) / 2.0));
    const double signal = mean - d.blackLevel_DN;
    channels[channelName(d.cfa, c)] = {
        {"mean_DN", mean},
        {"temporal_noise_DN", temporal},
        {"snr_dB", temporal > 0 && signal > 0 ? json(20.0 * std::log10(signal / temporal)) : json(nullptr)},
        {"saturated_fraction", static_cast<double>(s.sat) / n}};
  }
  return channels;
}

// The points of one render group that are left to run.
struct GroupWork {
  std::string key;
  std::vector<size_t> pending;
};

// A point's cameras: its own, or its rig's (each with its folder name, "" for one camera).
std::vector<std::pair<std::string, const Config*>> camerasOf(const Config& cfg) {
  std::vector<std::pair<std::string, const Config*>> v;
  if (cfg.rig.empty()) v.emplace_back("", &cfg);
  for (const RigCamera& rc : cfg.rig) v.emplace_back(rc.name, rc.config.get());
  return v;
}

// One render of a point's cameras (a rig's share the first one's scene).
struct Rendered {
  std::vector<FrameJob> jobs;
  std::vector<RenderedFrame> frames;
};

// The photo-electron means of a render group's frames, shared by its points: points that differ
// only in what follows the means (gain, noise, the ADC) find them made. A few are kept, the
// latest, within a byte budget: points that share means run close together (a sweep's last
// axis varies fastest).
class MeansCache {
 public:
  MeansCache(size_t budgetBytes, size_t maxKept) : budget_(budgetBytes), maxKept_(maxKept) {}
  std::shared_ptr<const PhotoMeans> get(const Sensor& sensor, const float* E, int threads) {
    const std::string key = sensor.meansKey();
    {
      std::lock_guard<std::mutex> lock(mu_);
      for (const auto& m : kept_)
        if (m->E == E && m->key == key) return m;
    }
    auto made = std::make_shared<const PhotoMeans>(sensor.photoMeans(E, threads));
    std::lock_guard<std::mutex> lock(mu_);
    kept_.push_back(made);
    bytes_ += made->e.size() * sizeof(double);
    while (kept_.size() > 1 && (bytes_ > budget_ || kept_.size() > maxKept_)) {  // the oldest go
      bytes_ -= kept_.front()->e.size() * sizeof(double);
      kept_.erase(kept_.begin());
    }
    return made;
  }

 private:
  const size_t budget_, maxKept_;
  size_t bytes_ = 0;
  std::mutex mu_;
  std::vector<std::shared_ptr<const PhotoMeans>> kept_;
};

// One invocation's share of the points: validated, resumed, rendered once per group and
// exposed per point, in parallel jobs.
class SweepRun {
 public:
  SweepRun(const Sweep& sw, const std::string& sweepPath, const SweepOptions& opts, SweepReport& rep)
      : sw_(sw), sweepPath_(sweepPath), opts_(opts), outDir_(opts.outDir), rep_(rep) {}

  /// Every point's config is built and validated first. A point that fails (an invalid
  /// combination, say) is recorded with its error (failed.json) and does not stop the others.
  void validate() {
    std::vector<size_t> mine;  // this shard's points
    for (const auto& p : sw_.points)
      if (static_cast<int>(p.index % static_cast<size_t>(opts_.shardCount)) == opts_.shardIndex) mine.push_back(p.index);
    // Built in parallel (a sweep's points are independent), kept in point order.
    std::vector<std::shared_ptr<const Config>> made(mine.size());
    std::vector<std::string> errors(mine.size());
    parallel(mine.size(), [&](size_t k) {
      const Point& p = sw_.points[mine[k]];
      try {
        made[k] = std::make_shared<const Config>(pointConfig(sw_, p, fnv1a(p.groupKey) & 0x7FFFFFFFFFFFFFFFull));
      } catch (const ConfigError& e) {
        errors[k] = e.what();
      }
    }, std::max(1, opts_.threads));
    std::map<size_t, std::string> failures;
    for (size_t k = 0; k < mine.size(); ++k) {
      const size_t i = mine[k];
      if (!made[k]) {
        failures[i] = errors[k];
        continue;
      }
      const Config& c = *made[k];
      // Kept for the point's run, so that it is parsed once, unless it holds an asset's meshes
      // and images (a glTF scene's, a copy per point) or the sweep is so large that the kept
      // configs would weigh (each some tens of kB).
      if (k < kKeptConfigs &&
          std::none_of(c.scene.shapes.begin(), c.scene.shapes.end(), [](const ShapeDesc& sh) { return sh.meshData != nullptr; }))
        configs_[i] = made[k];
      size_t pixels = 0;  // the point's frames, every camera of a rig's
      for (const auto& cam : camerasOf(c)) pixels += cam.second->pixels.imagePixels();
      largestFrame_ = std::max(largestFrame_, pixels);
      configHash_[i] = fmt::format("{:016x}", fnv1a(c.resolved->dump(-1, ' ', false, json::error_handler_t::replace)));
    }
    if (opts_.mergeOnly) {
      configHash_.clear();
      configs_.clear();
      failures.clear();
    }
    for (const auto& [i, err] : failures) {
      const Point& pt = sw_.points[i];
      json row = rowOf(sw_, pt);
      row["error"] = err;
      OutputDir pdir((outDir_ / "points" / pt.id).string());
      std::ofstream(pdir.stage("failed.json")) << json{{"sweep", sweepPath_}, {"row", row}}.dump(2, ' ', false, json::error_handler_t::replace) << "\n";
      pdir.commit();
      ++rep_.pointsFailed;
    }
  }

  /// What is left to run, per render group: points done by an earlier (killed or sharded) run
  /// with the same resolved config are skipped.
  std::vector<GroupWork> pending(const std::vector<std::string>& order, const std::map<std::string, std::vector<size_t>>& groups) {
    std::vector<GroupWork> work;
    for (const std::string& g : order) {
      if (opts_.mergeOnly) break;
      GroupWork gw{g, {}};
      for (size_t i : groups.at(g)) {
        if (!configHash_.count(i)) continue;  // another shard's point, or a failed one
        const fs::path m = outDir_ / "points" / sw_.points[i].id / "metadata.json";
        if (fs::exists(m)) {
          const auto meta = readPointResult(m, true);
          if (meta && (*meta)["row"]["config_hash"] == configHash_[i]) {
            ++rep_.pointsSkipped;
            continue;
          }
        }
        gw.pending.push_back(i);
      }
      if (!gw.pending.empty()) work.push_back(std::move(gw));
    }
    return work;
  }

  /// Parallel jobs: across render groups when there are at least as many as jobs, else across
  /// the points of each group after its one render. Threads are shared out between the jobs.
  void execute(const std::vector<GroupWork>& work) {
    size_t toRun = 0;
    for (const auto& gw : work) toRun += gw.pending.size();
    SweepProgress progress(toRun, rep_.pointsSkipped, Progress::stderrIsTty());
    progress_ = &progress;
    // Automatic: small frames leave a sensor pass too little to share between threads, so the
    // points (their passes, statistics and writes) run side by side instead.
    const int asked = opts_.jobs > 0 ? opts_.jobs : largestFrame_ <= SweepOptions::kSmallFramePixels ? opts_.threads : 1;
    jobs_ = std::max(1, std::min<int>(asked, static_cast<int>(std::max<size_t>(toRun, 1))));
    rep_.jobs = jobs_;
    const int perJob = std::max(1, opts_.threads / jobs_);
    if (jobs_ > 1 && work.size() >= static_cast<size_t>(jobs_)) {
      parallel(work.size(), [&](size_t g) { runGroup(work[g], perJob, perJob, false); });
    } else {
      for (const GroupWork& gw : work) runGroup(gw, opts_.threads, jobs_ > 1 ? perJob : opts_.threads, true);
    }
    progress.finish();
    progress_ = nullptr;
  }

  /// The row and timing of each point this run finished, as its metadata.json holds them.
  const std::map<size_t, json>& results() const { return results_; }

 private:
  // Point i's config: the one validate() kept (taken out of the cache when `take`: its point's
  // run is its last use), else parsed again.
  std::shared_ptr<const Config> configOf(size_t i, uint64_t renderSeed, bool take) {
    {
      std::lock_guard<std::mutex> lock(mu_);
      if (auto it = configs_.find(i); it != configs_.end()) {
        std::shared_ptr<const Config> c = it->second;
        if (take) configs_.erase(it);
        return c;
      }
    }
    return std::make_shared<const Config>(pointConfig(sw_, sw_.points[i], renderSeed));
  }

  // One group: its shared render (unless a noise budget ties each point's render to its own
  // sensor), the render saved when asked, then its points, in parallel when `parallelPoints`.
  void runGroup(const GroupWork& gw, int renderThreads, int pointThreads, bool parallelPoints) {
    const uint64_t renderSeed = fnv1a(gw.key) & 0x7FFFFFFFFFFFFFFFull;
    const size_t front = gw.pending.front();
    const std::shared_ptr<const Config> kept = configOf(front, renderSeed, /*take=*/false);
    const Config& first = *kept;
    std::shared_ptr<const Rendered> rd;
    if (first.render.noiseBudget == 0.0) rd = render(first, renderThreads);
    saveRender(gw, rd, renderThreads, first);
    // Means for a few points per job (a rig's cameras each), within 256 MiB at 8 bytes per pixel.
    MeansCache means(size_t{256} << 20, 4 * static_cast<size_t>(jobs_) * camerasOf(first).size());
    if (parallelPoints)
      parallel(gw.pending.size(), [&](size_t k) { runPoint(gw.pending[k], renderSeed, rd, pointThreads, means); });
    else
      for (size_t i : gw.pending) runPoint(i, renderSeed, rd, pointThreads, means);
  }


  std::shared_ptr<const Rendered> render(const Config& cfg, int threads) {
    auto r = std::make_shared<Rendered>();
    for (const auto& [name, c] : camerasOf(cfg)) {
      r->jobs.push_back(makeFrameJob(*c, nullptr, nullptr, r->jobs.empty() ? nullptr : r->jobs.front().scene));
      r->frames.push_back(renderFrame(r->jobs.back(), threads));
    }
    std::lock_guard<std::mutex> lock(mu_);
    ++rep_.renders;
    return r;
  }

  // The shared render's irradiance, once per render group, for `camsim expose` later.
  void saveRender(const GroupWork& gw, const std::shared_ptr<const Rendered>& rd, int threads, const Config& cfg) {
    if (!sw_.irradianceExr || !rd) return;
    OutputDir rdir((outDir_ / "renders" / fmt::format("{:016x}", fnv1a(gw.key))).string());
    const auto cams = camerasOf(cfg);
    for (size_t c = 0; c < rd->jobs.size(); ++c) {
      const std::string prefix = cams[c].first.empty() ? "" : cams[c].first + "/";
      writeIrradianceExr(rdir.stage(prefix + "irradiance.exr"), rd->frames[c].image, rd->jobs[c].grid(),
                         photopicWeights(rd->jobs[c].grid()), threads);
    }
    rdir.commit();
  }

  // One point: two sensor passes on the group's render (or its own, under a noise budget), from
  // the photo-electron means in `cache` when the render is the group's.
  void runPoint(size_t i, uint64_t renderSeed, std::shared_ptr<const Rendered> shared, int threads, MeansCache& cache) {
    const Point& pt = sw_.points[i];
    const std::shared_ptr<const Config> kept = configOf(i, renderSeed, /*take=*/true);
    const Config& cfg = *kept;
    std::shared_ptr<const Rendered> rd = shared ? shared : render(cfg, threads);
    json row = rowOf(sw_, pt);
    OutputDir pdir((outDir_ / "points" / pt.id).string());
    // Each camera (a rig's each in its own folder, its channels named "<camera>.<channel>"):
    // two sensor passes on its render.
    const auto cams = camerasOf(cfg);
    json channels = json::object();
    double exposeSeconds = 0.0, renderSeconds = 0.0, renderError = 0.0;
    for (size_t c = 0; c < cams.size(); ++c) {
      const Config& cc = *cams[c].second;
      const std::string prefix = cams[c].first.empty() ? "" : cams[c].first + "/";
      const FrameJob& job = rd->jobs[c];
      const auto t0 = std::chrono::steady_clock::now();
      const Sensor sensor(cc.sensor, cc.pixels, job.grid());
      const IrradianceImage& image = rd->frames[c].image;
      const std::shared_ptr<const PhotoMeans> means =
          !sensor.takesMeans() ? nullptr
          : shared             ? cache.get(sensor, image.E.data(), threads)
                               : std::make_shared<const PhotoMeans>(sensor.photoMeans(image.E.data(), threads));
      const ExposedFrame a = exposeFrame(sensor, image, pt.seed, threads, sw_.electronsExr, means.get());
      const ExposedFrame b = exposeFrame(sensor, image, pt.seed + 1, threads, false, means.get());  // for temporal noise
      exposeSeconds += std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
      renderSeconds += rd->frames[c].stats.seconds;
      renderError = std::max(renderError, rd->frames[c].stats.meanRelativeStdError);
      const json ch = channelStats(sensor, a.raw, b.raw);
      for (auto it = ch.begin(); it != ch.end(); ++it)
        channels[cams[c].first.empty() ? it.key() : cams[c].first + "." + it.key()] = it.value();
      if (sw_.rawPng) writeRawPng(pdir.stage(prefix + "raw.png"), a.raw, sensor);
      if (sw_.previewPng || sw_.dng) {
        const ColourRendering cr = colourRendering(sensor, job.grid());
        if (sw_.previewPng) writeRawPreview(pdir.stage(prefix + "preview.png"), a.raw, sensor, cr);
        if (sw_.dng) writeDng(pdir.stage(prefix + "raw.dng"), a.raw, dngDescription(sensor, job.grid(), cr));
      }
      if (sw_.electronsExr)
        writeScalarExr(pdir.stage(prefix + "electrons.exr"), a.raw.width, a.raw.height, a.electrons, "electrons",
                       "expected electrons per pixel before noise (photo + dark), e-");
    }
    row["channels"] = channels;
    row["render_relative_std_error"] = renderError;
    row["render_shared"] = shared != nullptr;
    row["config_hash"] = configHash_.at(i);
    // Wall times differ from run to run: they stay out of the row (so a summary is the same
    // however the points were run) and go to metadata.json's timing and timings.csv.
    const json timing = {{"render_seconds", renderSeconds}, {"expose_seconds", exposeSeconds}};
    {
      std::ofstream f(pdir.stage("metadata.json"));
      json meta = {{"sweep", sweepPath_}, {"row", row}, {"timing", timing}, {"resolved_config", *cfg.resolved}};
      requireFiniteJson(meta, "points/" + pt.id + "/metadata.json");
      f << meta.dump(2, ' ', false, json::error_handler_t::replace) << "\n";
    }
    pdir.commit();
    std::lock_guard<std::mutex> lock(mu_);
    results_[i] = {{"row", std::move(row)}, {"timing", timing}};
    rep_.sensorPasses += 2 * cams.size();
    ++rep_.pointsRun;
    progress_->pointDone(rep_.renders);
  }

  // body(0..count-1) on this thread and workers − 1 more (the jobs, unless told); the first
  // exception stops the others.
  void parallel(size_t count, const std::function<void(size_t)>& body, int workers = 0) {
    if (workers <= 0) workers = jobs_;
    std::atomic<size_t> next{0};
    std::exception_ptr error;
    auto worker = [&] {
      for (size_t k; (k = next++) < count;) {
        try {
          body(k);
        } catch (...) {
          std::lock_guard<std::mutex> lock(mu_);
          if (!error) error = std::current_exception();
          next = count;
        }
      }
    };
    std::vector<std::thread> pool;
    for (size_t j = 1; j < std::min<size_t>(static_cast<size_t>(workers), count); ++j) pool.emplace_back(worker);
    worker();
    for (auto& t : pool) t.join();
    if (error) std::rethrow_exception(error);
  }

  const Sweep& sw_;
  const std::string& sweepPath_;
  const SweepOptions& opts_;
  const fs::path outDir_;
  SweepReport& rep_;
  std::map<size_t, std::string> configHash_;
  std::map<size_t, json> results_;  // the points this run finished: {"row", "timing"}
  static constexpr size_t kKeptConfigs = 1024;  // ~50 MB at most
  std::map<size_t, std::shared_ptr<const Config>> configs_;  // validated configs kept for their point's run
  std::mutex mu_;  // guards rep_ and the progress line
  SweepProgress* progress_ = nullptr;
  int jobs_ = 1;
  size_t largestFrame_ = 0;  // pixels of the largest point's frames
};

std::string csvQuoted(const std::string& v) {
  std::string q = "\"";
  for (char ch : v) q += ch == '"' ? std::string("\"\"") : std::string(1, ch);
  return q + "\"";
}

// summary.csv: one line per point, the parameters, four numbers per channel, the render's error.
void writeSummaryCsv(const std::string& path, const std::vector<json>& rows) {
  std::ofstream csv(path);
  std::vector<std::string> params, chans;
  for (const auto& r : rows) {
    if (params.empty())
      for (auto it = r["params"].begin(); it != r["params"].end(); ++it) params.push_back(it.key());
    if (chans.empty() && r.contains("channels"))
      for (auto it = r["channels"].begin(); it != r["channels"].end(); ++it) chans.push_back(it.key());
  }
  csv << "point,id";
  for (const auto& k : params) csv << "," << k;
  for (const auto& c : chans) csv << fmt::format(",{0}_mean_DN,{0}_temporal_noise_DN,{0}_snr_dB,{0}_saturated_fraction", c);
  csv << ",render_relative_std_error,render_shared,error\n";
  for (const auto& r : rows) {
    csv << r["point"].get<size_t>() << "," << r["id"].get<std::string>();
    for (const auto& k : params) {
      const std::string v = r["params"].value(k, std::string());
      csv << "," << (v.find_first_of(",\"") != std::string::npos ? csvQuoted(v) : v);  // RFC 4180 quoting
    }
    if (r.contains("error")) {
      for (size_t k = 0; k < chans.size() * 4 + 2; ++k) csv << ",";
      csv << "," << csvQuoted(r["error"].get<std::string>()) << "\n";
      continue;
    }
    for (const auto& c : chans) {
      const json& ch = r["channels"][c];
      csv << fmt::format(",{:.6g},{:.6g},{},{:.6g}", ch["mean_DN"].get<double>(), ch["temporal_noise_DN"].get<double>(),
                         ch["snr_dB"].is_null() ? std::string("") : fmt::format("{:.6g}", ch["snr_dB"].get<double>()),
                         ch["saturated_fraction"].get<double>());
    }
    csv << fmt::format(",{:.6g},{},\n", r["render_relative_std_error"].get<double>(),
                       r.value("render_shared", true) ? "true" : "false");
  }
}

// The summary from every finished point in the folder (this run's, earlier runs', other
// shards'), in point order, so that a resumed or sharded sweep ends with the same table:
// summary.jsonl, summary.csv, timings.csv (wall times, which differ from run to run) and plots.
// A merge without every point fails, naming them, unless a partial summary is allowed. The
// points this run finished are taken as it wrote them (`ran`), the others read back.
void writeSummary(const Sweep& sw, const SweepOptions& opts, SweepReport& rep, const std::map<size_t, json>& ran) {
  const std::string& outDir = opts.outDir;
  std::vector<json> rows, timings;
  std::vector<std::string> missing;
  for (const auto& p : sw.points) {
    const fs::path m = fs::path(outDir) / "points" / p.id / "metadata.json";
    const fs::path fl = fs::path(outDir) / "points" / p.id / "failed.json";
    const auto it = ran.find(p.index);
    if (const auto meta = it != ran.end() ? std::optional<json>(it->second) : readPointResult(m, true)) {
      rows.push_back((*meta)["row"]);
      json t = meta->value("timing", json::object());
      t["point"] = p.index;
      t["id"] = p.id;
      timings.push_back(t);
    } else if (const auto failed = readPointResult(fl, false)) {
      rows.push_back((*failed)["row"]);
    } else {
      missing.push_back(fmt::format("{} ({})", p.index, p.id));
    }
  }
  rep.pointsMissing = missing.size();
  if (opts.mergeOnly && !missing.empty() && !opts.allowPartial) {
    const size_t shown = std::min<size_t>(missing.size(), 5);
    throw RunError(fmt::format("--merge {}: {} of {} points have no result (points {}{}); run their shards, or pass "
                               "--allow-partial for a summary without them; wrote nothing",
                               outDir, missing.size(), sw.points.size(),
                               fmt::join(missing.begin(), missing.begin() + static_cast<long>(shown), ", "),
                               missing.size() > shown ? ", ..." : ""));
  }
  OutputDir top(outDir, OutputDir::Mode::AddFiles);  // beside points/ and renders/
  {
    std::ofstream jl(top.stage("summary.jsonl"));
    for (const auto& r : rows) jl << r.dump(-1, ' ', false, json::error_handler_t::replace) << "\n";
  }
  writeSummaryCsv(top.stage("summary.csv"), rows);
  {
    std::ofstream tc(top.stage("timings.csv"));
    tc << "point,id,render_seconds,expose_seconds\n";
    for (const auto& t : timings)
      tc << fmt::format("{},{},{:.6g},{:.6g}\n", t["point"].get<size_t>(), t["id"].get<std::string>(),
                        t.value("render_seconds", 0.0), t.value("expose_seconds", 0.0));
  }
  writeSweepPlots(top, sw, rows);
  top.commit();
}

// What this invocation did, appended to runs.jsonl as one line (a single append: shards may
// share the folder).
void appendRunLog(const SweepOptions& opts, const SweepReport& rep, std::chrono::steady_clock::time_point started) {
  const auto now = std::chrono::system_clock::to_time_t(std::chrono::system_clock::now());
  char when[32];
  std::strftime(when, sizeof when, "%Y-%m-%dT%H:%M:%SZ", std::gmtime(&now));
  const json line = {{"finished_utc", when},
                     {"shard", fmt::format("{}/{}", opts.shardIndex, opts.shardCount)},
                     {"merge_only", opts.mergeOnly},
                     {"jobs", rep.jobs > 0 ? rep.jobs : opts.jobs},
                     {"threads", opts.threads},
                     {"points", rep.points},
                     {"points_run", rep.pointsRun},
                     {"points_skipped", rep.pointsSkipped},
                     {"points_failed", rep.pointsFailed},
                     {"points_missing", rep.pointsMissing},
                     {"renders", rep.renders},
                     {"sensor_passes", rep.sensorPasses},
                     {"wall_seconds", std::chrono::duration<double>(std::chrono::steady_clock::now() - started).count()}};
  std::ofstream(fs::path(opts.outDir) / "runs.jsonl", std::ios::app) << line.dump(-1, ' ', false, json::error_handler_t::replace) + "\n" << std::flush;
}

}  // namespace

SweepReport runSweep(const std::string& sweepPath, const SweepOptions& opts) {
  const auto started = std::chrono::steady_clock::now();
  const Sweep sw = config::parseSweepFile(sweepPath);
  SweepReport rep;
  rep.points = sw.points.size();
  // Groups in order of first appearance; a shard owns the points whose index ≡ shard (mod N).
  std::vector<std::string> order;
  std::map<std::string, std::vector<size_t>> groups;
  for (const auto& p : sw.points) {
    if (!groups.count(p.groupKey)) order.push_back(p.groupKey);
    groups[p.groupKey].push_back(p.index);
  }
  if (opts.dryRun) {
    rep.listing = dryRunListing(sw, order, groups, opts.shardCount);
    return rep;
  }
  SweepRun run(sw, sweepPath, opts, rep);
  run.validate();
  run.execute(run.pending(order, groups));
  writeSummary(sw, opts, rep, run.results());
  appendRunLog(opts, rep, started);
  return rep;
}

}  // namespace camsim
