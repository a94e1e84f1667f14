// The ziggurat normal against the normal distribution function (erfc, independent of the
// ziggurat's tables), the published constants of Marsaglia and Tsang, and the prefetched
// stream against the Sampler whose words it must repeat.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <vector>

#include "core/random_variates.h"
#include "core/sampler.h"

using namespace camsim;

namespace {

double normalCdf(double x) { return 0.5 * std::erfc(-x / std::sqrt(2.0)); }

// The χ² quantile at upper probability 10⁻⁴ by Wilson–Hilferty (as in test_poisson.cpp).
double chi2Critical(int dof) {
  const double z = 3.719, h = 2.0 / (9.0 * dof);
  return dof * std::pow(1.0 - h + z * std::sqrt(h), 3.0);
}

// χ² of n draws (their statistic and its degrees of freedom) over cells between the given
// edges plus the two open ends, each cell's probability from the normal distribution function.
template <class Draw>
std::pair<double, int> chi2OfNormal(const std::vector<double>& edges, int n, Draw draw) {
  std::vector<double> seen(edges.size() + 1, 0.0);
  for (int i = 0; i < n; ++i) {
    const double x = draw(i);
    seen[std::upper_bound(edges.begin(), edges.end(), x) - edges.begin()] += 1.0;
  }
  double stat = 0.0, prev = 0.0;
  for (size_t c = 0; c <= edges.size(); ++c) {
    const double cdf = c < edges.size() ? normalCdf(edges[c]) : 1.0;
    const double expect = (cdf - prev) * n;
    prev = cdf;
    stat += (seen[c] - expect) * (seen[c] - expect) / expect;
  }
  return {stat, static_cast<int>(edges.size())};
}

}  // namespace

TEST(Ziggurat, ConstantsAreMarsagliaAndTsangs) {
  // Published for 256 layers (J. Statistical Software 5(8), 2000): r = 3.6541528853610088,
  // v = 4.92867323399e-3. The paper's v sits 1.5·10⁻¹⁴ above r·f(r) + √(π/2)·erfc(r/√2) of its
  // own r (4.928673233974658e-3): its 12th digit is rounded up; hence 2·10⁻¹⁴.
  const NormalZiggurat& z = normalZiggurat();
  EXPECT_NEAR(z.r, 3.6541528853610088, 1e-13);
  EXPECT_NEAR(z.v, 4.92867323399e-3, 2e-14);
  // The top layer closes at x = 0: its area equals the others' to rounding.
  EXPECT_NEAR(z.x[255] * (1.0 - z.f[255]), z.v, 1e-14);
}

TEST(Ziggurat, PassesChiSquareOverTheBodyAndTheTails) {
  // 400 cells of equal width over ±4σ: each layer's edge falls inside cells, so a misplaced
  // layer or wedge shows; 4·10⁶ draws.
  std::vector<double> edges;
  for (int i = 0; i <= 400; ++i) edges.push_back(-4.0 + 8.0 * i / 400);
  const auto [stat, dof] = chi2OfNormal(edges, 4000000, [](int i) {
    Sampler s(11, static_cast<uint64_t>(i), 3);
    return zigguratNormal(s);
  });
  EXPECT_LT(stat, chi2Critical(dof)) << dof;
  if (std::getenv("CAMSIM_VERBOSE")) std::printf("body: chi2 %.1f on %d dof (critical %.1f)\n", stat, dof, chi2Critical(dof));
}

TEST(Ziggurat, TailBeyondTheBaseLayerFollowsTheNormal) {
  // Only the variates beyond r = 3.654 (probability 2.58·10⁻⁴ for |x| > r): their share against
  // erfc, and their distribution beyond r against the normal's conditional tail, 10 cells.
  const int n = 20000000;
  std::vector<double> tail;
  for (int i = 0; i < n; ++i) {
    Sampler s(12, static_cast<uint64_t>(i), 3);
    const double x = std::abs(zigguratNormal(s));
    if (x > 3.6541528853610088) tail.push_back(x);
  }
  const double r = 3.6541528853610088, p = std::erfc(r / std::sqrt(2.0));
  const double expect = p * n, sd = std::sqrt(expect * (1.0 - p));
  EXPECT_NEAR(static_cast<double>(tail.size()), expect, 4.0 * sd);  // 4σ of the binomial count
  // Cells of equal conditional probability: the q-quantiles of the tail beyond r.
  const int cells = 10;
  std::vector<double> upper;
  for (int c = 1; c < cells; ++c) {
    const double target = p * (1.0 - static_cast<double>(c) / cells);  // P(|x| > edge)
    double lo = r, hi = 10.0;
    for (int it = 0; it < 100; ++it) {
      const double mid = 0.5 * (lo + hi);
      (std::erfc(mid / std::sqrt(2.0)) > target ? lo : hi) = mid;
    }
    upper.push_back(lo);
  }
  std::vector<double> seen(cells, 0.0);
  for (double x : tail) seen[std::upper_bound(upper.begin(), upper.end(), x) - upper.begin()] += 1.0;
  double stat = 0.0;
  const double e = static_cast<double>(tail.size()) / cells;
  for (double o : seen) stat += (o - e) * (o - e) / e;
  EXPECT_LT(stat, chi2Critical(cells - 1));
  // And the largest reach a normal would: 20·10⁶ draws see |x| > 5 about 11.5 times.
  const double beyond5 = static_cast<double>(std::count_if(tail.begin(), tail.end(), [](double x) { return x > 5.0; }));
  EXPECT_GT(beyond5, 0.0);
  EXPECT_LT(beyond5, 11.5 + 5.0 * std::sqrt(11.5));
}

TEST(Ziggurat, MomentsAreTheNormals) {
  // Mean 0, variance 1, fourth moment 3 over 4·10⁶ draws: standard errors 5·10⁻⁴, 7.1·10⁻⁴
  // (√(2/n)), 4.9·10⁻³ (√(96/n)); bounds at 5σ.
  const int n = 4000000;
  double m1 = 0, m2 = 0, m4 = 0;
  for (int i = 0; i < n; ++i) {
    Sampler s(13, static_cast<uint64_t>(i), 3);
    const double x = zigguratNormal(s);
    m1 += x;
    m2 += x * x;
    m4 += x * x * x * x;
  }
  EXPECT_NEAR(m1 / n, 0.0, 5 * 5e-4);
  EXPECT_NEAR(m2 / n, 1.0, 5 * 7.1e-4);
  EXPECT_NEAR(m4 / n, 3.0, 5 * 4.9e-3);
}

TEST(PrefetchedStream, RepeatsTheSamplersWordsWithinAndBeyondItsTwoBlocks) {
  // 16 lanes of two Philox blocks each, then the words beyond them, against Sampler word by word.
  constexpr int N = 16;
  const uint64_t seed = 0x0123456789ABCDEFull, first = 0xFFFFFFF8ull;  // keys cross 2³²
  uint32_t ctr[4][N], b0[4][N], b1[4][N];
  for (int l = 0; l < N; ++l) {
    ctr[0][l] = static_cast<uint32_t>(first + l);
    ctr[1][l] = static_cast<uint32_t>((first + l) >> 32);
    ctr[2][l] = 77u;
    ctr[3][l] = 0u;
  }
  philox4x32x10Lanes(ctr, static_cast<uint32_t>(seed), static_cast<uint32_t>(seed >> 32), b0);
  for (int l = 0; l < N; ++l) ctr[3][l] = 1u;
  philox4x32x10Lanes(ctr, static_cast<uint32_t>(seed), static_cast<uint32_t>(seed >> 32), b1);
  for (int l = 0; l < N; ++l) {
    PrefetchedStream p(seed, first + l, 77u, b0, b1, l);
    Sampler s(seed, first + l, 77u);
    for (int w = 0; w < 20; ++w) ASSERT_EQ(p.nextU32(), s.nextU32()) << "lane " << l << " word " << w;
    EXPECT_EQ(p.next53(), s.next53());
    EXPECT_EQ(p.nextOpenFine(), s.nextOpenFine());
  }
  // Given block 0 alone, and from each word skipped to: the same words as the Sampler's.
  for (int l = 0; l < N; ++l)
    for (int from = 0; from <= 13; ++from) {
      PrefetchedStream p(seed, first + l, 77u, b0, l);
      PrefetchedStream q(seed, first + l, 77u, b0, b1, l);
      Sampler s(seed, first + l, 77u);
      p.skip(from);
      q.skip(from);
      for (int w = 0; w < from; ++w) s.nextU32();
      for (int w = from; w < 20; ++w) {
        const uint32_t want = s.nextU32();
        ASSERT_EQ(p.nextU32(), want) << "one block, lane " << l << " from " << from << " word " << w;
        ASSERT_EQ(q.nextU32(), want) << "two blocks, lane " << l << " from " << from << " word " << w;
      }
    }
}
