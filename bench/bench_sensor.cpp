// Sensor-stage throughput on a 12-megapixel Bayer frame with every noise term on, against a
// plain memory copy of the same input frame, in one run.
//
//   build/bench/bench_sensor [--bands B] [--threads T] [--repeats R] [--only TEXT] [--decades] [--flat E]
//
// --only TEXT runs just the regimes whose name holds TEXT (not the ramp), for profiling one;
// --only ramp runs just the ramp (not its pass from the means). --decades adds a flat frame at
// the middle of each of the ramp's decades (10^-2.5 … 10^7.5 e-, not in the checksum).
// --flat E runs just one flat frame of E mean photo-electrons (green), for profiling one mean.
#include <fmt/format.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstring>
#include <vector>

#include "sensor/sensor.h"

using namespace camsim;

int main(int argc, char** argv) {
  int bands = 1, threads = 2, repeats = 3;
  const char* only = nullptr;
  double flatMean = -1.0;
  bool rampOnly = false, decades = false;
  for (int i = 1; i < argc; ++i)
    if (!std::strcmp(argv[i], "--decades")) decades = true;
  for (int i = 1; i + 1 < argc; ++i) {
    if (!std::strcmp(argv[i], "--bands")) bands = std::atoi(argv[++i]);
    else if (!std::strcmp(argv[i], "--threads")) threads = std::atoi(argv[++i]);
    else if (!std::strcmp(argv[i], "--repeats")) repeats = std::atoi(argv[++i]);
    else if (!std::strcmp(argv[i], "--only")) only = argv[++i];
    else if (!std::strcmp(argv[i], "--flat")) flatMean = std::atof(argv[++i]), only = "flat frame";
  }
  if (only && !std::strcmp(only, "ramp")) rampOnly = true, only = nullptr;
  const int W = 4000, H = 3000;
  const WavelengthGrid grid(380.0, 730.0, bands);
  SensorDesc d;
  d.cfa = Cfa::RGGB;
  d.qe = {Spectrum::constant(0.4), Spectrum::constant(0.6), Spectrum::constant(0.5)};
  d.exposureTime_s = 5e-3;
  d.darkCurrent_e_per_s = 50.0;
  d.readNoise_e = 2.5;
  d.rowNoise_e = 0.5;
  d.columnNoise_e = 0.5;
  d.dsnu_e = 1.0;
  d.prnu = 0.01;
  d.fullWell_e = 10000.0;
  d.systemGain_DN_per_e = 0.4;
  d.blackLevel_DN = 64.0;
  const size_t n = static_cast<size_t>(W) * H;
  // A ramp from dark to far beyond saturation, so every Poisson regime is exercised: column 0
  // is dark, then the mean photo-electrons rise logarithmically from 10⁻³ to 10⁸ per pixel
  // (inversion below 12, PTRS above; the full well of 10⁴ clips the top three decades).
  IrradianceImage image;
  image.width = W, image.height = H, image.bands = bands;
  std::vector<float>& E = image.E;
  E.resize(n * bands);
  const auto t0 = std::chrono::steady_clock::now();
  PixelArray pixels;
  pixels.width = W;
  pixels.height = H;
  pixels.pitchX_m = pixels.pitchY_m = 3.45e-6;
  const Sensor sensor(d, pixels, grid);
  const double setup = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  // Electrons per unit irradiance, flat over the bands, of the greenest channel.
  std::vector<float> unit(bands, 1.0f / bands);
  const double ePerIrradiance = sensor.meanPhotoElectrons(unit.data(), 1);
  for (size_t p = 0; p < n; ++p) {
    const int x = static_cast<int>(p % W);
    const double mean_e = x == 0 ? 0.0 : std::pow(10.0, -3.0 + 11.0 * (x - 1) / (W - 2));
    for (int b = 0; b < bands; ++b) E[p * bands + b] = static_cast<float>(mean_e / ePerIrradiance / bands);
  }
  const double lo = sensor.meanPhotoElectrons(&E[1 * bands], 1), hi = sensor.meanPhotoElectrons(&E[(W - 1) * bands], 1);
  std::vector<float> copy(E.size());
  double bestSensor = 1e30, bestCopy = 1e30;
  // FNV-1a over every frame's codes (outside the timings): equal checksums, equal outputs.
  uint64_t check = 0xcbf29ce484222325ull;
  auto hashFrame = [&check](const RawFrame& f) {
    for (uint16_t v : f.dn) check = (check ^ v) * 0x100000001b3ull;
  };
  for (int r = 0; r < repeats; ++r) {
    auto t = std::chrono::steady_clock::now();
    if (!only) {
      const RawFrame f = exposeFrame(sensor, image, 100 + r, threads).raw;
      bestSensor = std::min(bestSensor, std::chrono::duration<double>(std::chrono::steady_clock::now() - t).count());
      hashFrame(f);
    }
    t = std::chrono::steady_clock::now();
    std::memcpy(copy.data(), E.data(), E.size() * sizeof(float));
    bestCopy = std::min(bestCopy, std::chrono::duration<double>(std::chrono::steady_clock::now() - t).count());
    check ^= static_cast<uint64_t>(copy[n / 3]);
  }
  // The ramp again from its photo-electron means made once (as a sweep exposes one render many
  // times): the means' own time, then the pass that takes them (its frame must be the same).
  double bestMeans = 1e30, bestWithMeans = 1e30;
  bool sameFrame = true;
  if (!only && !rampOnly)
    for (int r = 0; r < repeats; ++r) {
      auto t = std::chrono::steady_clock::now();
      const PhotoMeans m = sensor.photoMeans(image.E.data(), threads);
      bestMeans = std::min(bestMeans, std::chrono::duration<double>(std::chrono::steady_clock::now() - t).count());
      t = std::chrono::steady_clock::now();
      const RawFrame f = exposeFrame(sensor, image, 100 + r, threads, false, &m).raw;
      bestWithMeans = std::min(bestWithMeans, std::chrono::duration<double>(std::chrono::steady_clock::now() - t).count());
      sameFrame = sameFrame && f.dn == exposeFrame(sensor, image, 100 + r, threads).raw.dn;
    }
  // Each regime on its own: a flat frame of one mean, the same sensor (its fixed pattern is
  // shared, not drawn again), best of the repeats.
  struct Regime {
    const char* name;
    double mean_e;
    bool fullWell;
  };
  const Regime regimes[] = {{"dark (no photo-electrons)", 0.0, true},
                            {"0.5 e- (inversion, k mostly 0)", 0.5, true},
                            {"5 e- (inversion)", 5.0, true},
                            {"1000 e- (transformed rejection)", 1000.0, true},
                            {"9000 e- (rejection, 0.9 of the well)", 9000.0, true},
                            {"1e6 e- (certainly full: no draw)", 1e6, true},
                            {"1e17 e-, well off (normal beyond 2^52)", 1e17, false},
                            {"flat frame", flatMean, true}};
  std::vector<std::pair<const char*, double>> perRegime;
  IrradianceImage flat = image;
  for (const Regime& g : regimes) {
    if (rampOnly || (only && !std::strstr(g.name, only)) || g.mean_e < 0.0) continue;
    SensorDesc dg = d;
    dg.noise.fullWell = g.fullWell;
    const Sensor sg(dg, pixels, grid);
    std::fill(flat.E.begin(), flat.E.end(), static_cast<float>(g.mean_e / ePerIrradiance / bands));
    double best = 1e30;
    for (int r = 0; r < repeats; ++r) {
      const auto t = std::chrono::steady_clock::now();
      const RawFrame f = exposeFrame(sg, flat, 200 + r, threads).raw;
      best = std::min(best, std::chrono::duration<double>(std::chrono::steady_clock::now() - t).count());
      hashFrame(f);
    }
    perRegime.emplace_back(g.name, best);
  }
  fmt::print("sensor stage: {}x{} RGGB, {} band{}, all noise terms on, {} thread{}, best of {}\n", W, H, bands,
             bands == 1 ? "" : "s", threads, threads == 1 ? "" : "s", repeats);
  fmt::print("  ramp: column 0 dark, then {:.3g} to {:.3g} mean photo-electrons (green), full well {:g}\n", lo, hi, d.fullWell_e);
  fmt::print("  sensor setup (band weights, PRNU and DSNU maps drawn): {:.3f} s\n", setup);
  if (!only) {
    fmt::print("  sensor expose, the ramp: {:.3f} s = {:.1f} Mpixel/s\n", bestSensor, n / bestSensor * 1e-6);
    if (!rampOnly)
      fmt::print("  the ramp from its photo-electron means (made in {:.3f} s): {:.3f} s = {:.1f} Mpixel/s, {}\n", bestMeans,
                 bestWithMeans, n / bestWithMeans * 1e-6, sameFrame ? "the same frame" : "A DIFFERENT FRAME");
  }
  fmt::print("  per regime (flat frames, green mean electrons):\n");
  for (const auto& [name, t] : perRegime)
    fmt::print("    {:<40} {:.3f} s = {:6.1f} Mpixel/s = {:.4f} of memcpy\n", name, t, n / t * 1e-6, bestCopy / t);
  if (decades) {
    // The ramp's decades one by one: which means cost what (the ramp's time is about their mean).
    fmt::print("  the ramp's decades, a flat frame at each one's middle:\n");
    double sum = 0.0;
    int count = 0;
    for (double lg = -2.5; lg < 8.0; lg += 1.0, ++count) {
      std::fill(flat.E.begin(), flat.E.end(), static_cast<float>(std::pow(10.0, lg) / ePerIrradiance / bands));
      double best = 1e30;
      for (int r = 0; r < repeats; ++r) {
        const auto t = std::chrono::steady_clock::now();
        const RawFrame f = exposeFrame(sensor, flat, 300 + r, threads).raw;
        best = std::min(best, std::chrono::duration<double>(std::chrono::steady_clock::now() - t).count());
      }
      sum += best;
      fmt::print("    10^{:<4} e-  {:.3f} s = {:6.1f} Mpixel/s\n", lg, best, n / best * 1e-6);
    }
    fmt::print("    their mean {:.3f} s = {:.1f} Mpixel/s\n", sum / count, n / (sum / count) * 1e-6);
  }
  fmt::print("  memcpy of the input frame ({:.0f} MB): {:.3f} s = {:.1f} Mpixel/s\n",
             E.size() * sizeof(float) / 1e6, bestCopy, n / bestCopy * 1e-6);
  if (!only) fmt::print("  ratio sensor / memcpy throughput: {:.4f}  (checksum {:016x})\n", bestCopy / bestSensor, check);
  return 0;
}
