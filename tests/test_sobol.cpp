// Owen-scrambled Sobol points: the net property that makes them stratify, uniform and
// independent draws across pixels, dimensions and replicates (so estimates stay unbiased), and
// a variance estimate that tracks the error it makes on a scene with depth of field, edges and
// a bounce, against independent seeds.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <vector>

#include "core/sampler.h"
#include "core/sobol.h"
#include "test_util.h"

namespace camsim {
namespace {

// The (0,m,2)-net property (Niederreiter 1992, def. 4.1, b = 2, t = 0): every elementary
// interval [j/2^a, (j+1)/2^a) × [k/2^(m−a), (k+1)/2^(m−a)) of area 2^−m holds exactly one of the
// 2^m points, for every a = 0 … m.
bool isNet(const std::vector<uint32_t>& x, const std::vector<uint32_t>& y, int m) {
  const size_t n = size_t{1} << m;
  if (x.size() != n) return false;
  for (int a = 0; a <= m; ++a) {
    std::vector<int> count(n, 0);
    for (size_t i = 0; i < n; ++i) {
      const size_t cx = a == 0 ? 0 : x[i] >> (32 - a), cy = a == m ? 0 : y[i] >> (32 - (m - a));
      ++count[(cx << (m - a)) | cy];
    }
    for (int c : count)
      if (c != 1) return false;
  }
  return true;
}

// χ² of counts against equal expectation.
double chiSquare(const std::vector<double>& count, double expected) {
  double c2 = 0.0;
  for (double c : count) c2 += (c - expected) * (c - expected) / expected;
  return c2;
}
// The 10⁻⁶ upper point of χ² with k degrees of freedom by Wilson & Hilferty's cube-root
// approximation (z = 4.753): 362.8 for k = 255 (tables: 362.0).
double chiSquareBound(double k) {
  const double z = 4.753, c = 2.0 / (9.0 * k);
  return k * std::pow(1.0 - c + z * std::sqrt(c), 3.0);
}

}  // namespace

TEST(Sobol, TheFirstTwoDimensionsFormNetsAtEveryPowerOfTwo) {
  for (int m = 0; m <= 12; ++m) {
    std::vector<uint32_t> x, y;
    for (uint32_t i = 0; i < (1u << m); ++i) {
      x.push_back(sobol::dimension0(i));
      y.push_back(sobol::dimension1(i));
    }
    EXPECT_TRUE(isNet(x, y, m)) << "m = " << m;
  }
  // The points past the first 2^m: every aligned block of 2^m is a net too (Sobol 1967).
  std::vector<uint32_t> x, y;
  for (uint32_t i = 3 * 256; i < 4 * 256; ++i) {
    x.push_back(sobol::dimension0(i));
    y.push_back(sobol::dimension1(i));
  }
  EXPECT_TRUE(isNet(x, y, 8));
  // Not every pair of sequences is: the negative control, x against itself.
  EXPECT_FALSE(isNet(x, x, 8));
}

TEST(Sobol, DimensionOneMatchesItsDirectionNumbers) {
  // The generator matrix from the recurrence (v₁ = ½, vₖ = vₖ₋₁ ⊕ vₖ₋₁/2) against the
  // superset transform the code evaluates, over indices of every bit length.
  uint32_t v[32];
  v[0] = 0x80000000u;
  for (int k = 1; k < 32; ++k) v[k] = v[k - 1] ^ (v[k - 1] >> 1);
  for (uint64_t i = 0; i < (1ull << 32); i = i * 3 + 1) {
    uint32_t x = 0;
    for (int k = 0; k < 32; ++k)
      if ((i >> k) & 1u) x ^= v[k];
    EXPECT_EQ(sobol::dimension1(static_cast<uint32_t>(i)), x) << i;
  }
  EXPECT_EQ(sobol::dimension1(0xFFFFFFFFu), v[0] ^ v[1] ^ v[2] ^ v[3] ^ v[4] ^ v[5] ^ v[6] ^ v[7] ^ v[8] ^ v[9] ^ v[10] ^ v[11] ^
                                               v[12] ^ v[13] ^ v[14] ^ v[15] ^ v[16] ^ v[17] ^ v[18] ^ v[19] ^ v[20] ^ v[21] ^
                                               v[22] ^ v[23] ^ v[24] ^ v[25] ^ v[26] ^ v[27] ^ v[28] ^ v[29] ^ v[30] ^ v[31]);
}

TEST(Sobol, ScrambledAndShuffledPointsOfAPixelStayNets) {
  // A pixel's replicate (its even samples) in any dimension: a (0,m,2)-net at every power of
  // two, after the index shuffle and the scrambles; the 1D draws one per interval of 2^−m.
  for (uint64_t pixel : {0ull, 7ull, 123456789ull}) {
    for (uint32_t dim : {3u, 4u, 11u}) {
      for (int m : {4, 8, 10}) {
        std::vector<uint32_t> x, y, u;
        for (uint32_t k = 0; k < (1u << m); ++k) {
          Sampler s = Sampler::sobol(42, pixel, 2 * k, 0, dim);
          const glm::dvec2 p = s.next2D();
          x.push_back(static_cast<uint32_t>(p.x * 0x1p32));
          y.push_back(static_cast<uint32_t>(p.y * 0x1p32));
          Sampler t = Sampler::sobol(42, pixel, 2 * k, 0, dim);
          u.push_back(static_cast<uint32_t>(t.next1D() * 0x1p32));
        }
        EXPECT_TRUE(isNet(x, y, m)) << pixel << " " << dim << " " << m;
        std::vector<int> cells(size_t{1} << m, 0);
        for (uint32_t v : u) ++cells[v >> (32 - m)];
        for (int c : cells) EXPECT_EQ(c, 1) << pixel << " " << dim << " " << m;
      }
    }
  }
}

TEST(Sobol, DrawsAreUniformAndIndependentAcrossPixelsDimensionsAndReplicates) {
  // Over 65536 pixels, sample 0: a 2D draw on a 16 × 16 grid; two dimensions of the same sample
  // against each other; the two replicates' first samples against each other; consecutive
  // samples of one replicate (stratified, so not independent, but each uniform). χ² on 255
  // degrees of freedom, bounded at its 10⁻⁶ point.
  const int pixels = 65536, g = 16;
  std::vector<double> joint(g * g, 0.0), dims(g * g, 0.0), dims1D(g * g, 0.0), reps(g * g, 0.0), later(g * g, 0.0);
  auto cell = [&](double a, double b) { return static_cast<int>(a * g) * g + static_cast<int>(b * g); };
  for (int p = 0; p < pixels; ++p) {
    Sampler s0 = Sampler::sobol(9, static_cast<uint64_t>(p), 0, 0, 3);
    const glm::dvec2 a = s0.next2D();
    const glm::dvec2 b = s0.next2D();
    const double c = s0.next1D();
    joint[cell(a.x, a.y)] += 1;
    dims[cell(a.x, b.y)] += 1;
    dims1D[cell(b.x, c)] += 1;
    Sampler s1 = Sampler::sobol(9, static_cast<uint64_t>(p), 1, 0, 3);
    reps[cell(a.x, s1.next2D().x)] += 1;
    Sampler s6 = Sampler::sobol(9, static_cast<uint64_t>(p), 6, 0, 3);
    const glm::dvec2 d = s6.next2D();
    later[cell(d.x, d.y)] += 1;
  }
  const double e = static_cast<double>(pixels) / (g * g), bound = chiSquareBound(g * g - 1);
  EXPECT_LT(chiSquare(joint, e), bound);
  EXPECT_LT(chiSquare(dims, e), bound);
  EXPECT_LT(chiSquare(dims1D, e), bound);
  EXPECT_LT(chiSquare(reps, e), bound);
  EXPECT_LT(chiSquare(later, e), bound);
  // The mean of 65536 uniforms: 0.5 within 5σ = 5/√(12·65536) = 5.6·10⁻³.
  double sum = 0.0;
  for (int p = 0; p < pixels; ++p) sum += Sampler::sobol(5, static_cast<uint64_t>(p), 3, 1, 20).next1D();
  EXPECT_NEAR(sum / pixels, 0.5, 5.6e-3);
}

TEST(Sobol, TheVarianceEstimateTracksTheErrorOverIndependentSeeds) {
  // Depth of field (lens samples), a sphere's edges and shadow (light samples over a rectangle,
  // partly hidden), one bounce (BSDF and roulette draws): 24 seeds at 16 spp. Per pixel, the
  // spread of the 24 means against each render's own estimate: the mean variance and the mean
  // relative standard error within 20 % (the issue's bound; 24 seeds measure a variance to
  // √(2/23) = 29 % per pixel, about 1.5 % over the 446 lit pixels).
  const char* scene = R"(
render: {spp: 16, max_bounces: 1, roulette_depth: 1}
camera: {model: thin_lens, position_m: [0, -3, 1.2], look_at_m: [0, 0, 0.3], focal_length_mm: 20, aperture_diameter_mm: 8, focus_distance_m: 2.5}
sensor: {resolution_px: [30, 20], pixel_pitch_um: 600, enabled: false}
materials: {m: {type: lambert, albedo: 0.7}}
objects:
  - {shape: rectangle, size_m: [10, 10], material: m}
  - {shape: sphere, radius_m: 0.4, material: m, transform: {translate_m: [0.2, 0, 0.4]}}
lights: [{type: rectangle, size_m: [1, 1], radiance_W_per_sr_m2: 30, transform: {rotate_deg: [180, 0, 0], translate_m: [0.8, 0.5, 2]}}]
)";
  test::Built b = test::build(scene);
  ASSERT_TRUE(b.job.sampling.sobol);
  const size_t n = 30 * 20;
  const int seeds = 24;
  std::vector<double> sum(n, 0.0), sum2(n, 0.0), est(n, 0.0), relEst(n, 0.0);
  std::vector<int> dark(n, 0);  // renders in which the pixel saw nothing
  for (int s = 1; s <= seeds; ++s) {
    FrameJob job = b.job;
    job.sampling.seed = static_cast<uint64_t>(s) * 7919u;
    const IrradianceImage img = test::render(job, 2);
    for (size_t p = 0; p < n; ++p) {
      const double e = img.totalIrradiance(p);
      sum[p] += e;
      sum2[p] += e * e;
      est[p] += img.variance[p] / seeds;
      dark[p] += e > 0.0 ? 0 : 1;
      if (e > 0.0) relEst[p] += std::sqrt(img.variance[p]) / e / seeds;
    }
  }
  // Over the pixels lit in every render (a pixel lit by a rare path in a few of the 24 has an
  // error no render's own samples can see: those that missed the path estimate 0).
  double empirical = 0.0, estimated = 0.0, relEmp = 0.0, relEstd = 0.0;
  std::vector<double> ratio;
  for (size_t p = 0; p < n; ++p) {
    const double mean = sum[p] / seeds;
    const double var = std::max(0.0, (sum2[p] - seeds * mean * mean) / (seeds - 1));
    empirical += var;
    estimated += est[p];
    if (dark[p] > 0 || !(var > 0.0)) continue;
    relEmp += std::sqrt(var) / mean;
    relEstd += relEst[p];
    ratio.push_back(relEst[p] / (std::sqrt(var) / mean));
  }
  ASSERT_GT(ratio.size(), 400u);
  std::sort(ratio.begin(), ratio.end());
  const double median = ratio[ratio.size() / 2];
  std::printf("variance: estimated/empirical %.3f; relative standard error over %zu pixels: estimated %.4f, empirical %.4f; "
              "per-pixel ratio: 10%% %.3f, median %.3f, 90%% %.3f\n",
              estimated / empirical, ratio.size(), relEstd / ratio.size(), relEmp / ratio.size(), ratio[ratio.size() / 10],
              median, ratio[ratio.size() * 9 / 10]);
  EXPECT_NEAR(estimated / empirical, 1.0, 0.2);
  EXPECT_NEAR(relEstd / relEmp, 1.0, 0.2);
  EXPECT_NEAR(median, 1.0, 0.2);
  // The same scene with strata and independent draws: its error is larger (the reason for
  // the points), measured the same way over 8 seeds.
  double stratVar = 0.0;
  {
    std::vector<double> s1(n, 0.0), s2(n, 0.0);
    const int k = 8;
    for (int s = 1; s <= k; ++s) {
      FrameJob job = b.job;
      job.sampling.sobol = false;
      job.sampling.seed = static_cast<uint64_t>(s) * 7919u;
      const IrradianceImage img = test::render(job, 2);
      for (size_t p = 0; p < n; ++p) {
        s1[p] += img.totalIrradiance(p);
        s2[p] += img.totalIrradiance(p) * img.totalIrradiance(p);
      }
    }
    for (size_t p = 0; p < n; ++p) stratVar += std::max(0.0, (s2[p] - s1[p] * s1[p] / k) / (k - 1));
  }
  std::printf("variance, stratified / Sobol: %.3f\n", stratVar / empirical);
  EXPECT_GT(stratVar / empirical, 1.3);
}

}  // namespace camsim
