// camsim command line: `camsim render [CONFIG] --out DIR [--set key=value]... [--threads N] [--seed S]`
// and `camsim expose IRRADIANCE.exr [CONFIG] --out DIR [...]`.
#include <CLI/CLI.hpp>
#include <fmt/format.h>
#include <spdlog/sinks/stdout_color_sinks.h>
#include <spdlog/spdlog.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <thread>

#include "core/cpus.h"
#include "generated/version.h"
#include "core/finite_check.h"
#include "sim/cam/camera.h"
#include "sim/characterize.h"
#include "sim/config.h"
#include "sim/converge.h"
#include "sim/default_config.h"
#include "sim/output_dir.h"
#include "sim/pipeline.h"
#include "sim/sfr.h"
#include "sim/sweep.h"

namespace {

constexpr int kUserError = 2;   // the input is wrong
constexpr int kRunFailure = 1;  // the run failed (a full disk); or a bug

struct CommonOptions {
  std::string configPath, outDir, seed;
  std::vector<std::string> sets;
  int threads = 0;
};

camsim::Config loadConfig(const CommonOptions& o, camsim::RunOptions& opts) {
  using namespace camsim;
  const auto t0 = std::chrono::steady_clock::now();
  std::vector<Override> overrides;
  for (const auto& s : o.sets) overrides.push_back(parseOverride(s));
  if (!o.seed.empty()) overrides.push_back({"render.seed", o.seed, "--seed " + o.seed});
  Config cfg = o.configPath.empty()
                   ? parseConfig(defaultConfigYaml(), "<built-in default.yaml>", ".", overrides)
                   : loadConfigFile(o.configPath, overrides);
  opts.outDir = o.outDir;
  // The CPUs the process may use (affinity, cgroup quota): the default, and the cap on --threads.
  opts.threads = chooseThreads(o.threads).threads;
  opts.threadsRequested = o.threads;
  opts.configSeconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return cfg;
}

// The commands that take one camera refuse a rig rather than use its first camera silently.
void requireOneCamera(const camsim::Config& cfg, const char* command) {
  if (!cfg.rig.empty())
    throw camsim::ConfigError(fmt::format("{}: rig: `camsim {}` takes one camera, and this config defines a rig of {}; "
                                          "render the rig with `camsim render`, or remove `rig:`",
                                          cfg.source, command, cfg.rig.size()));
  if (cfg.sequence.enabled)
    throw camsim::ConfigError(fmt::format("{}: sequence: `camsim {}` takes one still frame, and this config defines a "
                                          "sequence of {} frames; render it with `camsim render`, or remove `sequence:`",
                                          cfg.source, command, cfg.sequence.frames));
}

void addCommonOptions(CLI::App* cmd, CommonOptions& o) {
  cmd->add_option("--out", o.outDir, "Output folder (written atomically)")->required();
  cmd->add_option("--set", o.sets, "Override a config key by dotted path: key.path=value (YAML value)")->take_all();
  cmd->add_option("--threads", o.threads, "Worker threads (default: the CPUs the process may use; capped to them)")->check(CLI::Range(1, 1024));
  cmd->add_option("--seed", o.seed, "Random seed; same as --set render.seed=S");
}

int runExposeCommand(const CommonOptions& o, const std::string& exr) {
  using namespace camsim;
  RunOptions opts;
  const Config cfg = loadConfig(o, opts);
  requireOneCamera(cfg, "expose");
  const RunSummary s = runExpose(cfg, exr, opts);
  fmt::print("camsim: exposed {}x{} px from {} bands in {:.2f} s; wrote {}\n", s.width, s.height, s.bands,
             s.seconds, s.outDir);
  return 0;
}

int runConvergeCommand(const CommonOptions& o, const std::string& reference, double maxSeconds, int maxSpp) {
  using namespace camsim;
  RunOptions opts;
  const Config cfg = loadConfig(o, opts);
  requireOneCamera(cfg, "converge");
  ConvergeOptions co;
  co.outDir = opts.outDir;
  co.threads = opts.threads;
  co.maxSeconds = maxSeconds;
  co.maxSpp = maxSpp;
  co.configSeconds = opts.configSeconds;
  if (!reference.empty()) co.referencePath = reference;
  if (reference.empty())
    fmt::print("camsim: no --reference: rendering one at {} spp with seed {} (4x the largest spp, at least 256)\n",
               defaultReferenceSpp(maxSpp), cfg.render.seed + 1000003);
  const ConvergeResult r = runConverge(cfg, co);
  fmt::print("{:>6} {:>10} {:>12} {:>12} {:>10} {:>12}\n", "spp", "seconds", "rays", "rmse", "rel_rmse", "est_stderr");
  for (const auto& row : r.rows)
    fmt::print("{:>6} {:>10.4f} {:>12} {:>12.4g} {:>10.4g} {:>12.4g}\n", row.spp, row.seconds, row.rays, row.rmse,
               row.relativeRmse, row.meanStdError);
  fmt::print("camsim: fitted slope of relative RMSE against time {:.3f} (independent samples: -0.5), against spp {:.3f}; "
             "1% relative RMSE after about {:.3g} s; wrote {}\n",
             r.slopeTime, r.slopeSpp, r.secondsTo1Percent, r.outDir);
  return 0;
}

int runSweepCommand(const std::string& sweep, const std::string& out, bool dryRun, bool merge, bool allowPartial,
                    const std::string& shard, int threads, int jobs) {
  using namespace camsim;
  SweepOptions so;
  so.outDir = out;
  so.dryRun = dryRun;
  so.mergeOnly = merge;
  so.allowPartial = allowPartial;
  so.threads = chooseThreads(threads).threads;
  so.jobs = jobs;
  if (!shard.empty()) {
    // Exactly I/N in decimal digits: "0/1/2", "1/2x", "-0/2" and "1e3/4" are refused.
    const auto slash = shard.find('/');
    const auto digits = [](const std::string& t) {
      return !t.empty() && t.size() <= 6 && t.find_first_not_of("0123456789") == std::string::npos;
    };
    if (slash == std::string::npos || !digits(shard.substr(0, slash)) || !digits(shard.substr(slash + 1)))
      throw ConfigError(fmt::format("--shard {}: expected I/N in decimal digits, e.g. 0/4", shard));
    so.shardIndex = std::stoi(shard.substr(0, slash));
    so.shardCount = std::stoi(shard.substr(slash + 1));
    if (so.shardCount < 1 || so.shardIndex >= so.shardCount)
      throw ConfigError(fmt::format("--shard {}: I must be in [0, N) and N at least 1", shard));
  }
  if (!dryRun && out.empty()) throw ConfigError("camsim sweep: --out is required (or --dry-run)");
  const SweepReport r = runSweep(sweep, so);
  if (dryRun) {
    fmt::print("{}", r.listing);
    return 0;
  }
  fmt::print("camsim: sweep of {} points: {} run, {} already done, {} failed; {} render{}, {} sensor passes; wrote {}\n",
             r.points, r.pointsRun, r.pointsSkipped, r.pointsFailed, r.renders, r.renders == 1 ? "" : "s",
             r.sensorPasses, out);
  if (r.pointsMissing > 0)
    std::fprintf(stderr, "camsim: warning: the summary holds %zu of %zu points; %zu have no result yet%s\n",
                 r.points - r.pointsMissing, r.points, r.pointsMissing,
                 merge ? " (--allow-partial)" : " (other shards' points)");
  if (r.pointsFailed > 0) {
    std::fprintf(stderr, "camsim: error: %zu sweep point%s failed; their errors are in %s/summary.csv\n", r.pointsFailed,
                 r.pointsFailed == 1 ? "" : "s", out.c_str());
    return kUserError;
  }
  return 0;
}

int runCharacterizeCommand(const CommonOptions& o, camsim::CharacterizeOptions co) {
  using namespace camsim;
  RunOptions opts;
  const Config cfg = loadConfig(o, opts);
  requireOneCamera(cfg, "characterize");
  co.outDir = opts.outDir;
  co.threads = opts.threads;
  co.seed = cfg.render.seed;
  const EmvaResult r = runCharacterize(cfg, co);
  fmt::print("camsim: EMVA 1288 (Release 3.1) on {} steps: K {:.5g} DN/e-, QE {:.4g}, dark noise {:.4g} e-{}, "
             "saturation {:.5g} e-, SNRmax {:.2f} dB, DR {:.2f} dB, DSNU {:.3g} e-, PRNU {:.3g} %, LE {:.3g} %; wrote {}\n",
             r.steps.size(), r.K, r.eta, r.sigmaD_e, r.sigmaDUpperLimit ? " (upper limit)" : "", r.muESat,
             20 * std::log10(r.snrMax), 20 * std::log10(r.dynamicRange), r.dsnu_e, r.prnu_percent,
             r.linearityError_percent, co.outDir);
  for (const auto& w : r.warnings) std::fprintf(stderr, "camsim: warning: %s\n", w.c_str());
  return 0;
}

int runSfrCommand(const CommonOptions& o, camsim::SfrOptions so) {
  using namespace camsim;
  RunOptions opts;
  const Config cfg = loadConfig(o, opts);
  requireOneCamera(cfg, "sfr");
  so.outDir = opts.outDir;
  so.threads = opts.threads;
  so.reload = [&o](const std::vector<Override>& extra) {
    CommonOptions more = o;
    for (const auto& e : extra) more.sets.push_back(e.path + "=" + e.value);
    RunOptions unused;
    return loadConfig(more, unused);
  };
  const double mtf50 = runSfr(cfg, so);
  fmt::print("camsim: ISO 12233 e-SFR of the {} edge: MTF50 {:.4f} cy/px ({:.1f} lp/mm); wrote {}\n",
             so.rawPath.empty() ? "rendered" : "given", mtf50, mtf50 / (cfg.pixels.pitchX_m * 1e3), so.outDir);
  return 0;
}

int runCamerasCommand(const std::vector<std::string>& configs) {
  using namespace camsim::cam;
  std::vector<CameraManager::SimCameraSpec> specs;
  for (const auto& c : configs) specs.push_back({"camsim:" + c, c});
  CameraManager cm(specs);
  if (cm.start() < 0) throw camsim::ConfigError(cm.lastError());
  fmt::print("sim cameras:\n");
  for (const auto& cam : cm.cameras()) {
    const ControlList& p = cam->properties();
    static const char* kCfa[] = {"RGGB", "GRBG", "GBRG", "BGGR", "RGB", "mono"};
    const Size a = p.get(properties::PixelArraySize).value_or(Size{});
    const Size u = p.get(properties::UnitCellSize).value_or(Size{});
    auto cfg = cam->generateConfiguration({StreamRole::Raw});
    fmt::print("  {}  {}  {:.2f}x{:.2f} um  {}  raw {}\n", cam->id(), a.toString(), u.width / 1000.0, u.height / 1000.0,
               kCfa[std::clamp(p.get(properties::ColorFilterArrangement).value_or(5), 0, 5)],
               cfg ? cfg->at(0).pixelFormat.toString() : std::string("?"));
  }
  std::vector<std::string> ids;
  std::string message;
  const int r = CameraManager::realCameraIds(ids, message);
  fmt::print("real cameras: {}\n", message);
  for (const auto& id : ids) fmt::print("  {}\n", id);
  (void)r;  // no real camera is not an error for a listing
  return 0;
}

int runRenderCommand(const CommonOptions& o) {
  using namespace camsim;
  RunOptions opts;
  const Config cfg = loadConfig(o, opts);
  const RunSummary s = runRender(cfg, opts);
  const std::string spp = s.adaptiveMeanSpp > 0 ? fmt::format("adaptive, mean {:.1f} spp", s.adaptiveMeanSpp)
                                                : fmt::format("{} spp", s.spp);
  const std::string rig = cfg.sequence.enabled ? fmt::format("a sequence of {} frames (the first: ", cfg.sequence.frames)
                          : cfg.rig.empty()    ? std::string()
                                               : fmt::format("a rig of {} cameras (the first: ", cfg.rig.size());
  fmt::print("camsim: rendered {}{}x{} px, {} band{}, {}{} in {:.2f} s ({:.3g} rays); "
             "mean relative std. error {:.2g}; wrote {}\n",
             rig, s.width, s.height, s.bands, s.bands == 1 ? "" : "s", spp, rig.empty() ? "" : ")", s.seconds,
             static_cast<double>(s.rays), s.meanRelativeStdError, s.outDir);
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  camsim::removeStagingOnSignals();  // first: the threads started later inherit the blocked signals
  auto logger = spdlog::stderr_color_mt("camsim");
  spdlog::set_default_logger(logger);
  spdlog::set_pattern("camsim: %l: %v");

  CLI::App app{"camsim: a physically based camera and sensor simulator"};
  app.set_version_flag("--version", std::string("camsim ") + CAMSIM_VERSION);
  app.require_subcommand(1);

  CommonOptions ro, eo;
  std::string exrPath;
  CLI::App* render = app.add_subcommand("render", "Render a scene: irradiance, then the sensor's raw frame");
  render->add_option("config", ro.configPath, "Scene config (YAML); the built-in default scene if omitted");
  addCommonOptions(render, ro);
  CommonOptions co;
  std::string reference;
  double maxSeconds = 60.0;
  int maxSpp = 256;
  CLI::App* converge = app.add_subcommand("converge", "Error against run time: render at spp = 1, 2, 4, ... against a reference");
  converge->add_option("config", co.configPath, "Scene config (YAML); the built-in default scene if omitted");
  addCommonOptions(converge, co);
  converge->add_option("--reference", reference, "Reference irradiance.exr (default: rendered at 4x max spp, at least 256)");
  converge->add_option("--max-seconds", maxSeconds, "Stop doubling before a render would pass this")->check(CLI::PositiveNumber);
  converge->add_option("--max-spp", maxSpp, "Largest spp")->check(CLI::Range(1, 1 << 20));
  std::string sweepFile, sweepOut, shard;
  bool dryRun = false;
  int sweepThreads = 0;
  CLI::App* sweep = app.add_subcommand("sweep", "A config-driven sensor study: axes over config keys, renders shared");
  sweep->add_option("sweep", sweepFile, "Sweep file (YAML: base, set, axes, outputs)")->required();
  sweep->add_option("--out", sweepOut, "Output folder (points/<id>/, summary.csv, summary.jsonl)");
  sweep->add_flag("--dry-run", dryRun, "List the points and which renders they share; write nothing");
  bool merge = false;
  sweep->add_flag("--merge", merge, "Run nothing: rebuild DIR/summary.* from the points the shards finished");
  bool allowPartial = false;
  sweep->add_flag("--allow-partial", allowPartial, "With --merge: write the summary even if some points have no result");
  sweep->add_option("--shard", shard, "Run the deterministic share I/N of the points (i mod N = I)");
  sweep->add_option("--threads", sweepThreads, "Worker threads (default: the CPUs the process may use; capped to them), shared out between the jobs")->check(CLI::Range(1, 1024));
  int sweepJobs = 0;
  sweep->add_option("--jobs", sweepJobs, "Points (or render groups) run in parallel on this machine (default: one per thread when every point's frames are at most 1 Mpixel, else 1)")->check(CLI::Range(1, 1024));
  CommonOptions cho;
  camsim::CharacterizeOptions chOpts;
  CLI::App* characterize = app.add_subcommand(
      "characterize", "EMVA 1288 measurement of the configured sensor: emva.json, plots, report.html");
  characterize->add_option("config", cho.configPath,
                           "Config (or sensor preset) whose sensor section is measured; the built-in default if omitted");
  addCommonOptions(characterize, cho);
  characterize->add_option("--wavelength-nm", chOpts.wavelength_nm, "Wavelength of the monochromatic flat field (default 525)");
  characterize->add_option("--irradiance", chOpts.irradiance_W_per_m2,
                           "Flat-field irradiance, W/m² (default: 0.01, scaled by 1000 until saturation is reachable)")
      ->check(CLI::PositiveNumber);
  characterize->add_option("--steps", chOpts.steps, "Exposure steps from dark to beyond saturation (at least 50; default 100)");
  characterize->add_option("--stack", chOpts.stack, "Frames averaged for DSNU and PRNU (default 16)");
  characterize->add_option("--size", chOpts.size_px, "Side of the centred square region measured, px (0: whole sensor; default 256)");
  CommonOptions so;
  camsim::SfrOptions sfrOpts;
  CLI::App* sfr = app.add_subcommand(
      "sfr", "ISO 12233 slanted-edge SFR of the configured camera (or of a raw frame): sfr.csv, sfr.png, sfr.json, MTF50");
  sfr->add_option("config", so.configPath, "Config whose camera and sensor are measured; the built-in default if omitted");
  addCommonOptions(sfr, so);
  sfr->add_option("--raw", sfrOpts.rawPath, "Analyse this raw PNG (camsim's raw.png; black level and CFA from the config) instead of rendering");
  sfr->add_option("--angle-deg", sfrOpts.angle_deg, "Tilt of the rendered edge (default 5)")->check(CLI::Range(1.0, 40.0));
  sfr->add_option("--contrast", sfrOpts.contrast, "Reflectance ratio of the rendered chart (default 4, ISO 12233:2017)")->check(CLI::Range(1.1, 100.0));
  sfr->add_option("--wavelength-nm", sfrOpts.wavelength_nm, "Light the chart with this line instead of CIE D65")->check(CLI::Range(200.0, 2500.0));
  sfr->add_option("--half-width-px", sfrOpts.halfWidth_px, "Edge spread measured this far either side of the edge (default 64)")->check(CLI::Range(4.0, 4096.0));
  std::vector<std::string> cameraConfigs;
  CLI::App* camerasCmd = app.add_subcommand("cameras", "List the frame interface's cameras: sim ones from configs, real ones through libcamera");
  camerasCmd->add_option("configs", cameraConfigs, "Configs that define sim cameras (default: the built-in scene)");
  CLI::App* expose = app.add_subcommand("expose", "Run only the sensor stage on a saved irradiance.exr");
  expose->add_option("irradiance", exrPath, "irradiance.exr written by camsim render")->required();
  expose->add_option("config", eo.configPath, "Config whose sensor section applies; the built-in default if omitted");
  addCommonOptions(expose, eo);

  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    const int code = app.exit(e);
    return code == 0 ? 0 : kUserError;
  }

  try {
    if (render->parsed()) return runRenderCommand(ro);
    if (expose->parsed()) return runExposeCommand(eo, exrPath);
    if (converge->parsed()) return runConvergeCommand(co, reference, maxSeconds, maxSpp);
    if (camerasCmd->parsed()) return runCamerasCommand(cameraConfigs);
    if (characterize->parsed()) return runCharacterizeCommand(cho, chOpts);
    if (sfr->parsed()) return runSfrCommand(so, sfrOpts);
    if (sweep->parsed()) return runSweepCommand(sweepFile, sweepOut, dryRun, merge, allowPartial, shard, sweepThreads, sweepJobs);
  } catch (const camsim::ConfigError& e) {
    std::fprintf(stderr, "camsim: error: %s\n", e.what());
    return kUserError;
  } catch (const camsim::NonFiniteOutputError& e) {
    std::fprintf(stderr, "camsim: error: %s\n", e.what());
    return kUserError;
  } catch (const camsim::RunError& e) {
    std::fprintf(stderr, "camsim: error: %s\n", e.what());
    return kRunFailure;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "camsim: internal error: %s\n", e.what());
    return kRunFailure;
  }
  return 0;
}
