// Error against run time: RMSE falls as spp^(−1/2) under independent sampling and faster with
// Sobol points, and the per-pixel variance estimate predicts the error actually made, seed
// after seed, under either.
#include <gtest/gtest.h>
#include <unistd.h>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>

#include <fmt/format.h>

#include "sensor/sensor.h"
#include "sim/converge.h"
#include "test_util.h"

namespace camsim {
namespace {

// A Lambert floor under a rectangular light, seen through point-like pixels (fill factor 10⁻⁶):
// the only noise is that of the light and BRDF samples, drawn independently per pixel sample.
const char* kScene = R"(
render: {spp: 16, max_bounces: 0}
camera: {position_m: [0, -1, 1], look_at_m: [0, 0, 0], focal_length_mm: 8}
sensor: {resolution_px: [16, 16], pixel_pitch_um: 50, fill_factor: 1e-6, enabled: false}
materials: {m: {type: lambert, albedo: 0.6}}
objects: [{shape: rectangle, size_m: [10, 10], material: m}]
lights: [{type: rectangle, size_m: [0.8, 0.8], radiance_W_per_sr_m2: 20, transform: {rotate_deg: [180, 0, 0], translate_m: [0.3, 0, 1.2]}}]
)";

// The convergence study of kScene, 1 … 1024 spp, into a fresh directory d.
ConvergeResult convergeInto(const std::filesystem::path& d, const Config& cfg) {
  std::filesystem::remove_all(d);
  ConvergeOptions o;
  o.outDir = d.string();
  o.maxSpp = 1024;
  o.maxSeconds = 1e6;
  o.threads = 2;
  return runConverge(cfg, o);
}

}  // namespace

TEST(Converge, RmseFallsAsTheInverseSquareRootOfSpp) {
  const std::filesystem::path d = std::filesystem::temp_directory_path() / ("camsim_conv_" + std::to_string(::getpid()));
  Config cfg = test::configFrom(kScene);
  cfg.render.sobol = false;  // independent light samples: the Monte Carlo rate
  const ConvergeResult r = convergeInto(d, cfg);
  ASSERT_EQ(r.rows.size(), 11u);  // 1 … 1024
  EXPECT_EQ(r.referenceSpp, 4096);
  std::printf("slope vs spp %.4f, vs time %.4f\n", r.slopeSpp, r.slopeTime);
  // Over 4–1024 spp (what the fit uses): −0.5 ± 0.05.
  EXPECT_NEAR(r.slopeSpp, -0.5, 0.05);
  EXPECT_LT(r.slopeTime, -0.4);
  EXPECT_GT(r.secondsTo1Percent, 0.0);
  // The outputs: a CSV with a header and one row per spp, the plot, the reference, metadata.
  std::ifstream csv(d / "convergence.csv");
  std::string line;
  int lines = 0;
  while (std::getline(csv, line)) ++lines;
  EXPECT_EQ(lines, 12);
  for (const char* f : {"convergence.png", "reference.exr", "metadata.json"}) EXPECT_TRUE(std::filesystem::exists(d / f)) << f;
  std::filesystem::remove_all(d);
}

TEST(Converge, SobolPointsConvergeFasterThanTheInverseSquareRoot) {
  // The same integrand (a 2D light sample per pixel over the unoccluded square, smooth, seen
  // through point-like pixels) with scrambled Sobol points: Owen (1997, "Scrambled net variance
  // for integrals of smooth functions") shows a scrambled net's variance falls as n⁻³ (log n)
  // there, an RMSE slope of −1.5, where independent samples give −0.5. Measured here: −0.92
  // over 4–1024 spp; the bounds assert a rate clearly past Monte Carlo's and none past Owen's.
  const std::filesystem::path d = std::filesystem::temp_directory_path() / ("camsim_convs_" + std::to_string(::getpid()));
  const ConvergeResult r = convergeInto(d, test::configFrom(kScene));
  std::printf("Sobol: slope vs spp %.4f, vs time %.4f\n", r.slopeSpp, r.slopeTime);
  EXPECT_LT(r.slopeSpp, -0.75);
  EXPECT_GT(r.slopeSpp, -1.6);
  // The error estimate follows the error made as it falls: the estimated standard error against
  // the measured RMSE (the reference's noise removed), where both are well above the reference's.
  // Over 256 pixels each side of the ratio is known to about √(1/512) = 4.4 % (the RMSE's 256
  // squared errors, the estimate's 256 one-degree-of-freedom variances), so 20 % is over 3σ of
  // their combination; measured 0.94–1.11 over 4–256 spp.
  for (const ConvergeRow& row : r.rows) {
    if (row.spp < 4 || row.spp > 256) continue;
    EXPECT_NEAR(row.meanStdError / row.rmse, 1.0, 0.2) << row.spp << " spp";
  }
  std::filesystem::remove_all(d);
}

TEST(Converge, EstimatedStandardErrorMatchesTheEmpiricalErrorOverTwentySeeds) {
  // Per pixel: the spread of 20 independent renders (seeds 1…20) against the estimate from each
  // render's own sample variance, averaged over the pixels: within 15%.
  test::Built b = test::build(kScene);
  const size_t n = static_cast<size_t>(16 * 16);
  std::vector<double> sum(n, 0.0), sum2(n, 0.0), est(n, 0.0);
  const int seeds = 20;
  for (int s = 1; s <= seeds; ++s) {
    FrameJob job = b.job;
    job.sampling.seed = static_cast<uint64_t>(s);
    const IrradianceImage img = test::render(job);
    for (size_t p = 0; p < n; ++p) {
      const double e = img.totalIrradiance(p);
      sum[p] += e;
      sum2[p] += e * e;
      est[p] += img.variance[p] / seeds;
    }
  }
  double empirical = 0.0, estimated = 0.0;
  for (size_t p = 0; p < n; ++p) {
    const double mean = sum[p] / seeds;
    empirical += (sum2[p] - seeds * mean * mean) / (seeds - 1);
    estimated += est[p];
  }
  EXPECT_NEAR(std::sqrt(estimated / empirical), 1.0, 0.15);
}

}  // namespace camsim

namespace camsim {

namespace {

// A floor half in the open under a large soft light (low relative variance) and half in the
// penumbra of a wall (high relative variance), with the given sampler.
std::string adaptiveFloor(const std::string& sampler) {
  return R"(
render: {spp: 8, max_bounces: 0, target_relative_error: 0.04, max_spp: 4096, sampler: )" +
         sampler + R"(}
camera: {position_m: [0, -1, 1.5], look_at_m: [0, 0, 0], focal_length_mm: 8}
sensor: {resolution_px: [24, 16], pixel_pitch_um: 100, enabled: false}
materials: {m: {type: lambert, albedo: 0.5}}
objects:
  - {shape: rectangle, size_m: [10, 10], material: m}
  - {shape: box, size_m: [0.05, 2, 0.6], material: m, transform: {translate_m: [0.0, 0.0, 0.3]}}
lights:
  - {type: rectangle, size_m: [2, 2], radiance_W_per_sr_m2: 5, transform: {rotate_deg: [180, 0, 0], translate_m: [-2.5, 0, 2]}}
)";
}

// Each lit pixel's reported relative standard error over the target, sorted.
std::vector<double> errorOverTarget(const IrradianceImage& img, double target) {
  std::vector<double> ratio;
  for (size_t p = 0; p < img.pixels(); ++p)
    if (img.totalIrradiance(p) > 0) ratio.push_back(std::sqrt(img.variance[p]) / img.totalIrradiance(p) / target);
  std::sort(ratio.begin(), ratio.end());
  return ratio;
}

}  // namespace

TEST(Adaptive, ReachesTheTargetAndSpendsSamplesWhereTheVarianceIs) {
  // Independent samples (strata and Philox draws), whose error falls as 1/√n as the quotas assume.
  test::Built b = test::build(adaptiveFloor("stratified"));
  ASSERT_EQ(b.job.sampling.targetRelativeError, 0.04);
  ASSERT_EQ(b.job.sampling.maxSpp, 4096);
  RenderStats st;
  const IrradianceImage img = test::render(b, 2, &st);
  ASSERT_EQ(img.spp.size(), img.pixels());
  double sppBright = 0, nBright = 0, sppNoisy = 0, nNoisy = 0;
  for (size_t p = 0; p < img.pixels(); ++p) {
    const double m = img.totalIrradiance(p);
    if (m <= 0) continue;
    const double rel = std::sqrt(img.variance[p]) / m;
    // Classify by the variance a single sample has there: σ²₁/μ² = n·(relative error)².
    const double perSample = img.spp[p] * rel * rel;
    if (perSample < 0.4) {
      sppBright += img.spp[p];
      ++nBright;
    } else if (perSample > 0.6) {
      sppNoisy += img.spp[p];
      ++nNoisy;
    }
  }
  // The reported error (of the quota's fresh samples) sits about the target: their count comes
  // from the pilot's pooled variance, so half land a little above it, half below.
  const std::vector<double> ratio = errorOverTarget(img, 0.04);
  const double median = ratio[ratio.size() / 2], p95 = ratio[ratio.size() * 95 / 100];
  if (std::getenv("CAMSIM_VERBOSE")) std::printf("stratified: median %.3f p95 %.3f\n", median, p95);
  EXPECT_NEAR(median, 1.0, 0.1) << st.adaptiveStop;
  EXPECT_LT(p95, 1.25) << st.adaptiveStop;
  ASSERT_GT(nBright, 0);
  ASSERT_GT(nNoisy, 0);
  EXPECT_GT(sppNoisy / nNoisy, 2.0 * sppBright / nBright) << "noisy pixels get more samples";
  // Deterministic for any thread count (no time cap).
  const IrradianceImage one = test::render(b, 1);
  EXPECT_TRUE(one.E == img.E);
  EXPECT_TRUE(one.spp == img.spp);
  // Sobol points (the default): the same quotas from the same kind of pilot, and an error that
  // falls faster than 1/√n (here, direct light over a smooth floor, several times faster), so the
  // target is a bound: no more than 5 % of pixels above 1.25 of it, and most well below.
  test::Built bs = test::build(adaptiveFloor("sobol"));
  const IrradianceImage sob = test::render(bs, 2, &st);
  const std::vector<double> rs = errorOverTarget(sob, 0.04);
  const double medianS = rs[rs.size() / 2], p95S = rs[rs.size() * 95 / 100];
  if (std::getenv("CAMSIM_VERBOSE")) std::printf("sobol: median %.3f p95 %.3f\n", medianS, p95S);
  EXPECT_LT(p95S, 1.25);
  EXPECT_LT(medianS, 0.5);
  EXPECT_TRUE(test::render(bs, 1).E == sob.E);
}

}  // namespace camsim

namespace camsim {

TEST(NoiseBudget, StarlightNeedsFarFewerSamplesThanDaylight) {
  // The same scene and sensor, lit 10⁸ apart: the bright frame collects ~10⁷ e⁻ per pixel, so
  // its shot noise is a tiny fraction of the signal and the render must match that; the dark one
  // collects ~0.05 e⁻, under 3 e⁻ of read noise, and stops after its first pass.
  auto meanSpp = [](double radiance) {
    test::Built b = test::build(fmt::format(R"(
render: {{spp: 4, max_bounces: 0, noise_budget: 0.1, max_spp: 4096}}
camera: {{position_m: [0, -1, 1.5], look_at_m: [0, 0, 0], focal_length_mm: 8}}
sensor: {{resolution_px: [16, 12], pixel_pitch_um: 100, exposure_time_ms: 10, read_noise_e: 3, full_well_e: 1e9}}
materials: {{m: {{type: lambert, albedo: 0.5}}}}
objects: [{{shape: rectangle, size_m: [10, 10], material: m}}]
lights: [{{type: rectangle, size_m: [1, 1], radiance_W_per_sr_m2: {}, transform: {{rotate_deg: [180, 0, 0], translate_m: [0.5, 0, 2]}}}}]
)", radiance));
    const Sensor sensor(b.cfg.sensor, b.cfg.pixels, b.grid);
    return test::meanSpp(test::renderBudgeted(b, 0.1, sensor));
  };
  const double day = meanSpp(10.0), star = meanSpp(1e-7);
  EXPECT_LE(star, 4.0 + 1e-9) << "read noise swamps the render noise";
  EXPECT_GT(day, 20.0 * star);
}

}  // namespace camsim

namespace camsim {

TEST(NoiseBudget, TheRendersOwnNoiseStaysWithinItsShareOfTheTemporalNoise) {
  // A near-flat field (a floor under a dim uniform sky, ~80 e⁻ per pixel). At budget f each
  // pixel's render standard error in expected electrons is at most f·σt, σt² = μe + σr² the
  // temporal variance. Measured directly: two budgeted renders with different seeds differ per
  // pixel by the render noise alone, Var(μ₁ − μ₂) = 2σ_render², so
  //   R = mean over pixels of (μ₁ − μ₂)²/2 / mean σt²  ≤ f² = 0.09.
  // The statistic: R over N = 2560 pixels has a relative sampling error √(2/N) = 2.8 %, so 3σ
  // is 0.0075 at R = f² — an order below the effect; and the same scene at its fixed 4 spp
  // (no budget) gives R = 1.28, which this test would then catch. (It caught the pilot setting
  // quotas from variances its own stopping had biased low: R = 0.164; now 0.094.)
  const std::string yaml = R"(
render: {spp: 4, max_bounces: 0, noise_budget: 0.3, max_spp: 4096}
camera: {position_m: [0, 0, 1], look_at_m: [0, 0, 0], up: [0, 1, 0], focal_length_mm: 50}
sensor: {resolution_px: [64, 40], pixel_pitch_um: 20, exposure_time_ms: 0.5, read_noise_e: 2, full_well_e: 1e7,
         system_gain_DN_per_e: 0.5, adc_bits: 16}
materials: {m: {type: lambert, albedo: 0.5}}
objects: [{shape: rectangle, size_m: [10, 10], material: m}]
lights: [{type: environment, radiance_W_per_sr_m2: 0.005, sampling: uniform}]
)";
  // (The environment's samples uniform over the sphere: the render noise this test budgets;
  // by the plane's cosine they would leave none.)
  const double f = 0.3;
  test::Built b = test::build(yaml);
  const Sensor sensor(b.cfg.sensor, b.cfg.pixels, b.grid);
  const size_t n = static_cast<size_t>(sensor.width()) * sensor.height();
  auto electrons = [&](const IrradianceImage& img) {
    std::vector<double> mu(n);
    for (size_t p = 0; p < n; ++p) mu[p] = sensor.meanPhotoElectrons(&img.E[p * img.bands], 0);
    return mu;
  };
  auto ratio = [&](const std::vector<double>& a, const std::vector<double>& c) {
    double renderVar = 0.0, temporalVar = 0.0;
    for (size_t p = 0; p < n; ++p) {
      renderVar += 0.5 * (a[p] - c[p]) * (a[p] - c[p]);
      temporalVar += 0.5 * (a[p] + c[p]) + 2.0 * 2.0;  // shot (μe) + read²; no dark current
    }
    return renderVar / temporalVar;
  };
  const IrradianceImage one = test::renderBudgeted(b, f, sensor);
  FrameJob other = b.job;
  other.sampling.seed = 77;
  other.noiseBudget = sensor.noiseBudget(f);
  const IrradianceImage two = test::render(other, 2);
  const double budgeted = ratio(electrons(one), electrons(two));
  FrameJob fixedA = b.job, fixedB = b.job;  // the 4 spp the budget starts from, no budget
  fixedA.noiseBudget = fixedB.noiseBudget = NoiseBudget{};
  fixedB.sampling.seed = 78;
  const double fixed = ratio(electrons(test::render(fixedA, 2)), electrons(test::render(fixedB, 2)));
  const double stat = 3.0 * std::sqrt(2.0 / n);
  std::printf("mean spp %.1f: render/temporal variance %.4f (budget %.2f); at a fixed 4 spp %.4f\n", test::meanSpp(one),
              budgeted, f * f, fixed);
  EXPECT_LT(budgeted, f * f * (1.0 + stat));
  EXPECT_GT(fixed, f * f * (1.0 + stat));  // the effect the test detects is there without the budget
  EXPECT_LT(f * f * stat, 0.1 * f * f);    // and the statistic is an order below it
}

}  // namespace camsim

namespace camsim {

TEST(Adaptive, FrameAndRegionMeansAgreeWithAFixedRenderOverSeeds) {
  // A diffuse floor, a box and a sphere under a square area light (direct light, MIS). Adaptive
  // to 5 % over 12 seeds against one fixed 4096-spp render: the frame mean and each quadrant's
  // mean must agree within their estimated errors (Σ pixel variances), seed by seed and pooled
  // over the seeds. Stopping each pixel on its own running estimate read 0.2–0.55 % low on such
  // scenes; the pooled σ here is about 0.05 %. The noise budget takes the same route (4 seeds).
  const std::string scene = R"(
camera: {position_m: [0, -1, 1.5], look_at_m: [0, 0, 0], focal_length_mm: 8}
sensor: {resolution_px: [48, 36], pixel_pitch_um: 66, exposure_time_ms: 2, read_noise_e: 2, full_well_e: 1e9}
materials: {m: {type: lambert, albedo: 0.5}}
objects:
  - {shape: rectangle, size_m: [10, 10], material: m}
  - {shape: box, size_m: [0.05, 2, 0.6], material: m, transform: {translate_m: [0.0, 0.0, 0.3]}}
  - {shape: sphere, radius_m: 0.2, material: m, transform: {translate_m: [0.4, 0.2, 0.2]}}
lights:
  - {type: rectangle, size_m: [1, 1], radiance_W_per_sr_m2: 5, transform: {rotate_deg: [180, 0, 0], translate_m: [-1.5, 0, 2]}}
)";
  // Means and their variances over the frame and its four quadrants.
  struct Regions {
    double mean[5] = {0, 0, 0, 0, 0}, var[5] = {0, 0, 0, 0, 0};
  };
  auto regions = [](const IrradianceImage& img) {
    Regions r;
    double n[5] = {0, 0, 0, 0, 0};
    for (int y = 0; y < img.height; ++y)
      for (int x = 0; x < img.width; ++x) {
        const size_t p = static_cast<size_t>(y) * img.width + x;
        for (int k : {0, 1 + (y * 2 / img.height) * 2 + x * 2 / img.width}) {
          r.mean[k] += img.totalIrradiance(p);
          r.var[k] += img.variance[p];
          n[k] += 1;
        }
      }
    for (int k = 0; k < 5; ++k) {
      r.mean[k] /= n[k];
      r.var[k] /= n[k] * n[k];
    }
    return r;
  };
  const test::Built ref = test::build(scene + "render: {spp: 4096, max_bounces: 0, seed: 999}\n");
  const Regions R = regions(test::render(ref, 2));
  for (const bool budget : {false, true}) {
    const test::Built b = test::build(scene + (budget ? "render: {spp: 16, max_bounces: 0, noise_budget: 0.2, max_spp: 2048}\n"
                                                      : "render: {spp: 16, max_bounces: 0, target_relative_error: 0.05, max_spp: 2048}\n"));
    const Sensor sensor(b.cfg.sensor, b.cfg.pixels, b.grid);
    const int seeds = budget ? 4 : 12;
    double pooled[5] = {0, 0, 0, 0, 0}, pooledVar[5] = {0, 0, 0, 0, 0};
    for (int seed = 1; seed <= seeds; ++seed) {
      FrameJob job = b.job;
      job.sampling.seed = seed;
      if (budget) job.noiseBudget = sensor.noiseBudget(0.2);
      const Regions A = regions(test::render(job, 2));
      for (int k = 0; k < 5; ++k) {
        const double sigma = std::sqrt(A.var[k] + R.var[k]);
        // Per seed 5σ: a pixel's samples are a run of consecutive strata (a band across the
        // pixel, as the strata are ordered row by row), so in the penumbra a region's error is
        // skewed and its σ a little low; the pooled check below is the 4σ one.
        EXPECT_LT(std::abs(A.mean[k] - R.mean[k]), 5.0 * sigma) << "budget " << budget << " seed " << seed << " region " << k;
        if (std::getenv("CAMSIM_VERBOSE")) std::printf("  seed %d region %d: z %+.2f\n", seed, k, (A.mean[k] - R.mean[k]) / sigma);
        pooled[k] += (A.mean[k] - R.mean[k]) / seeds;
        pooledVar[k] += A.var[k] / (seeds * seeds);
      }
    }
    for (int k = 0; k < 5; ++k) {
      const double sigma = std::sqrt(pooledVar[k] + R.var[k]);
      EXPECT_LT(std::abs(pooled[k]), 4.0 * sigma) << "budget " << budget << " region " << k << ": pooled difference "
                                                  << pooled[k] / R.mean[k] * 100 << " % of the mean";
      if (std::getenv("CAMSIM_VERBOSE"))
        std::printf("budget %d region %d: pooled %+.4f %% (sigma %.4f %%)\n", budget, k, 100 * pooled[k] / R.mean[k],
                    100 * sigma / R.mean[k]);
    }
  }
}

}  // namespace camsim
