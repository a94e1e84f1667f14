// Poisson variates against independent references: the CDF as Boost.Math's regularized gamma
// function (χ² tests of the pmf), closed forms for tiny means, and the uniforms they consume.
#include <gtest/gtest.h>

#include <boost/math/special_functions/gamma.hpp>
#include <algorithm>
#include <cmath>
#include <limits>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <map>
#include <vector>

#include "core/poisson_lanes.h"
#include "core/random_variates.h"
#include "core/sampler.h"
#include "sensor/sensor.h"
#include "test_util.h"

using namespace camsim;

namespace {

// The χ² quantile at upper probability 10⁻⁴ by Wilson–Hilferty (good to a few % of the value
// from 5 degrees of freedom): a fixed seed makes each test deterministic, and 10⁻⁴ keeps a
// correct sampler from failing when seeds change.
double chi2Critical(int dof) {
  const double z = 3.719, h = 2.0 / (9.0 * dof);
  return dof * std::pow(1.0 - h + z * std::sqrt(h), 3.0);
}

// P(X ≤ k) for X ~ Poisson(mu): Q(k + 1, μ), the regularized upper incomplete gamma function
// (Boost.Math). Boost 1.74's series gives up beyond ~10⁹; there the Edgeworth expansion of the
// lattice CDF with continuity correction, Φ(x) − φ(x)·(x² − 1)/(6√μ), x = (k + ½ − μ)/√μ, whose
// next term is O(1/μ) (10⁻¹² at μ = 10¹², far below what 2·10⁵ draws resolve).
double poissonCdf(double k, double mu) {
  if (k < 0) return 0.0;
  if (mu < 1e9) return boost::math::gamma_q(k + 1.0, mu);
  const double x = (k + 0.5 - mu) / std::sqrt(mu);
  const double phi = std::exp(-0.5 * x * x) / std::sqrt(2.0 * M_PI);
  return 0.5 * std::erfc(-x / std::sqrt(2.0)) - phi * (x * x - 1.0) / (6.0 * std::sqrt(mu));
}

struct Chi2 {
  double stat = 0;
  int dof = 0;
};

// Draws n variates of mean mu and bins them in integer cells [lo_i, hi_i] chosen so that each
// expects at least 20 counts, with open cells at both ends; the cell probabilities come from
// the regularized gamma function.
Chi2 chi2OfCounts(double mu, const std::vector<double>& counts);

Chi2 chi2OfPoisson(double mu, int n, uint64_t seed) {
  std::vector<double> counts(n);
  for (int i = 0; i < n; ++i) {
    Sampler s(seed, static_cast<uint64_t>(i), 7);
    counts[i] = poissonVariate(mu, s);
  }
  return chi2OfCounts(mu, counts);
}

// χ² of the counts against the Poisson pmf of mean mu.
Chi2 chi2OfCounts(double mu, const std::vector<double>& counts) {
  const int n = static_cast<int>(counts.size());
  // Cell edges: single integers for small means, σ/3-wide ranges for large ones.
  const double sd = std::sqrt(mu);
  const double width = std::max(1.0, std::floor(sd / 3.0));
  const double first = std::max(0.0, std::floor(mu - 6.0 * sd));
  std::vector<double> upper;  // cell i holds (upper[i-1], upper[i]]
  for (double e = first; e < mu + 6.0 * sd + width; e += width) upper.push_back(e);
  std::vector<double> expect(upper.size() + 1);
  double prev = 0.0;
  for (size_t i = 0; i < upper.size(); ++i) {
    const double c = poissonCdf(upper[i], mu);
    expect[i] = (c - prev) * n;
    prev = c;
  }
  expect.back() = (1.0 - prev) * n;
  std::vector<double> seen(expect.size(), 0.0);
  for (const double k : counts) {
    EXPECT_TRUE(k >= 0 && k == std::floor(k)) << mu;
    const size_t cell = std::lower_bound(upper.begin(), upper.end(), k) - upper.begin();
    seen[cell] += 1;
  }
  // Merge cells expecting fewer than 20 into their neighbour.
  Chi2 r;
  double e = 0, o = 0;
  int cells = 0;
  for (size_t i = 0; i < expect.size(); ++i) {
    e += expect[i];
    o += seen[i];
    if (e >= 20.0 || i + 1 == expect.size()) {
      if (e > 0) {
        r.stat += (o - e) * (o - e) / e;
        ++cells;
      } else {
        EXPECT_EQ(o, 0) << "a count where the pmf is zero, mu " << mu;
      }
      e = o = 0;
    }
  }
  r.dof = cells - 1;
  return r;
}

// A stand-in for the Sampler that hands out given uniforms, to find where the inversion switches.
struct FixedUniform {
  double u;
  double nextOpenFine() { return u; }
  double next53() { return u; }
};

// The measure of {u ∈ (0,1) : poissonVariate(mu, u) ≥ k} (the inversion is monotone in u, with
// small u giving large k), by bisection on u to the resolution of a double.
double measureOfAtLeast(double mu, double k) {
  double lo = 0.0, hi = 1.0;  // variate(lo) ≥ k, variate(hi) < k
  for (int i = 0; i < 2000 && std::nextafter(lo, 1.0) < hi; ++i) {
    const double mid = lo > 0 ? std::sqrt(lo * hi) : hi * 0x1p-30;  // geometric, to reach 10⁻³⁰⁰
    FixedUniform f{mid};
    if (poissonVariate(mu, f) >= k) lo = mid; else hi = mid;
    if (lo > 0 && hi / lo < 1.0 + 1e-15) break;
  }
  return hi;
}

}  // namespace

TEST(Uniforms, FineUniformFillsEachOctaveWithItsShareAndKeepsFullResolutionInIt) {
  // P(2^-(j+1) ≤ u < 2^-j) = 2^-(j+1) for a uniform; a 32-bit uniform has no values below 2⁻³²
  // and only 32 − j significant bits in octave j. 2²² draws reach octave ~18.
  const int n = 1 << 22;
  std::vector<double> count(24, 0.0);
  int shortMantissa = 0, deep = 0;
  for (int i = 0; i < n; ++i) {
    Sampler s(3, static_cast<uint64_t>(i), 1);
    const double u = s.nextOpenFine();
    ASSERT_TRUE(u > 0.0 && u < 1.0);
    int e;
    const double m = std::frexp(u, &e);  // u = m·2^e, m ∈ [0.5, 1): octave j = −e
    count[std::min<int>(-e, 23)] += 1;
    if (-e >= 11) {
      ++deep;
      // The mantissa's last 21 bits are zero only with probability 2⁻²¹ if it is full.
      const uint64_t bits = static_cast<uint64_t>(std::ldexp(m, 53));
      shortMantissa += (bits & ((1u << 21) - 1)) == 0;
    }
  }
  double stat = 0;
  int cells = 0;
  for (int j = 0; j < 24; ++j) {
    const double p = j < 23 ? std::ldexp(1.0, -(j + 1)) : std::ldexp(1.0, -23);
    const double e = p * n;
    if (e < 20) continue;
    stat += (count[j] - e) * (count[j] - e) / e;
    ++cells;
  }
  EXPECT_LT(stat, chi2Critical(cells - 1)) << cells << " octaves";
  EXPECT_GT(deep, 1500);  // 2²²·2⁻¹¹ = 2048 expected
  EXPECT_EQ(shortMantissa, 0);
}

TEST(Uniforms, FiftyThreeBitUniformUsesItsLowBits) {
  // next53 lies on the 2⁻⁵³ grid and uses the bits below 2⁻³² (a 32-bit uniform does not).
  int low = 0;
  for (int i = 0; i < 10000; ++i) {
    Sampler s(9, static_cast<uint64_t>(i), 2);
    const double u = s.next53();
    ASSERT_TRUE(u >= 0.0 && u < 1.0);
    const double g = std::ldexp(u, 53);
    ASSERT_EQ(g, std::floor(g));
    low += std::fmod(g, 2097152.0) != 0.0;  // 2²¹: the bits below 2⁻³²
  }
  EXPECT_GT(low, 9990);
}

TEST(Poisson, TinyMeansGiveOneOrMoreWithProbabilityOneMinusExpMinusMu) {
  // Sampling cannot check this at μ = 10⁻¹² (1% would take ~10¹⁶ draws), so it is checked in
  // two exact parts: the set of uniforms that give k ≥ 1 has measure 1 − e^−μ (here), and the
  // uniform puts measure q below q at every magnitude (the octave test above). Reference: the
  // series 1 − e^−μ = μ − μ²/2 + μ³/6 − …, and P(k ≥ 2) = 1 − e^−μ(1 + μ) = μ²/2 − μ³/3 + μ⁴/8.
  for (double mu : {1e-15, 1e-12, 1e-9, 1e-6, 1e-3}) {
    const double p1 = mu - mu * mu / 2 + mu * mu * mu / 6 - mu * mu * mu * mu / 24;
    EXPECT_NEAR(measureOfAtLeast(mu, 1) / p1, 1.0, 1e-12) << "mu " << mu;
  }
  for (double mu : {1e-6, 1e-4, 1e-2}) {
    const double p2 = mu * mu / 2 - mu * mu * mu / 3 + mu * mu * mu * mu / 8 - std::pow(mu, 5) / 30;
    EXPECT_NEAR(measureOfAtLeast(mu, 2) / p2, 1.0, 1e-6) << "mu " << mu;
  }
  // And at moderate means, every k's measure is the pmf (Boost's regularized gamma).
  for (double mu : {0.1, 3.0, 11.9}) {
    for (double k : {1.0, 2.0, 5.0, 10.0, 20.0}) {
      // Inversion from below resolves tail probabilities to the 2⁻⁵³ of the CDF near 1, so a
      // tail of 10⁻¹⁰ holds to ~10⁻⁶ relative; tails below 10⁻¹⁶ are not drawn at all.
      const double tail = 1.0 - poissonCdf(k - 1, mu);
      if (tail < 1e-12) continue;
      EXPECT_NEAR(measureOfAtLeast(mu, k) / tail, 1.0, 1e-12 + 4.0 * 0x1p-53 / tail) << "mu " << mu << " k " << k;
    }
  }
}

TEST(Poisson, TinyMeansBySampling) {
  // The end-to-end check where sampling can make it: μ = 10⁻³ over 4·10⁶ draws expects 3998
  // counts of k ≥ 1 (sd 63) and 2.0 of k ≥ 2.
  const int n = 4000000;
  const double mu = 1e-3;
  int one = 0, two = 0;
  for (int i = 0; i < n; ++i) {
    Sampler s(11, static_cast<uint64_t>(i), 5);
    const double k = poissonVariate(mu, s);
    one += k >= 1;
    two += k >= 2;
  }
  const double e1 = n * -std::expm1(-mu);
  EXPECT_NEAR(one, e1, 4.0 * std::sqrt(e1));
  EXPECT_LE(two, 12);  // Poisson(2.0): P(≥ 13) < 10⁻⁶
}

TEST(Poisson, PmfPassesChiSquareAtEachMeanAndOnBothSidesOfEveryBranch) {
  // Branches: inversion below 12, PTRS from 12 to 2⁵² (the old code switched to a normal at 10⁷).
  const double means[] = {0.1, 5.0, 11.9, std::nextafter(12.0, 0.0), 12.0, 40.0, 1000.0, 1e5,
                          1e7 - 1.0, 1e7, 1e12};
  for (double mu : means) {
    const Chi2 c = chi2OfPoisson(mu, 200000, 17);
    EXPECT_LT(c.stat, chi2Critical(c.dof)) << "mu " << mu << " dof " << c.dof;
    if (std::getenv("CAMSIM_VERBOSE")) std::printf("mu %.17g: chi2 %.1f on %d dof (critical %.1f)\n", mu, c.stat, c.dof, chi2Critical(c.dof));
  }
}

TEST(Poisson, MomentsBeyondTheExactLimitFollowTheNormalBound) {
  // Below and above 2⁵² (where the normal approximation takes over): mean and variance.
  for (double mu : {std::nextafter(kPoissonExactLimit, 0.0), kPoissonExactLimit * 2.0, 1e20}) {
    const int n = 100000;
    double s = 0, s2 = 0;
    for (int i = 0; i < n; ++i) {
      Sampler smp(23, static_cast<uint64_t>(i), 3);
      const double d = poissonVariate(mu, smp) - mu;  // exact: |d| ≪ 2⁵³ ulps of mu
      s += d;
      s2 += d * d;
    }
    const double mean = s / n, var = s2 / n - mean * mean;
    EXPECT_NEAR(mean, 0.0, 4.0 * std::sqrt(mu / n) + 4.0 * std::ldexp(mu, -52)) << mu;
    EXPECT_NEAR(var / mu, 1.0, 4.0 * std::sqrt(2.0 / n)) << mu;
  }
}

TEST(Poisson, LogPmfHoldsToTenDigitsWhereThePlainFormLoses) {
  // Reference: long double lgammal (64-bit mantissa), −μ + k·log μ − lgamma(k+1).
  for (double mu : {12.0, 1e3, 1e6, 1e9}) {
    for (double z : {-5.0, -1.0, 0.0, 0.5, 3.0, 6.0}) {
      const double k = std::max(0.0, std::floor(mu + z * std::sqrt(mu)));
      const long double ref = -static_cast<long double>(mu) + k * std::log(static_cast<long double>(mu)) -
                              std::lgamma(static_cast<long double>(k) + 1.0L);
      EXPECT_NEAR(poissonLogPmf(k, mu), static_cast<double>(ref), 1e-9 + 1e-19 * mu * std::log(mu) * 4)
          << "mu " << mu << " k " << k;
    }
  }
}

TEST(PoissonLanes, ExpAndExpm1StayWithinTwoUlpsOfLibm) {
  // The lanes' e^x on [−12, 0] (the inversion's means) and e^x − 1 on [−½, 0] down to 10⁻³⁰⁰,
  // against glibc's (within 1 ulp of the true value): at most 2 of its ulps apart.
  std::vector<double> x, y(200000), z(200000);
  for (int i = 0; i < 100000; ++i) x.push_back(-12.0 * i / 99999.0);
  for (int i = 0; i < 100000; ++i) x.push_back(-std::pow(10.0, -300.0 + 299.7 * i / 99999.0));
  expLanes(x.data(), y.data(), static_cast<int>(x.size()));
  double worstExp = 0, worstExpm1 = 0;
  for (size_t i = 0; i < x.size(); ++i) {
    const double ref = std::exp(x[i]);
    worstExp = std::max(worstExp, std::abs(y[i] - ref) / (std::nextafter(ref, 2.0 * ref + 1.0) - ref));
  }
  std::vector<double> xm;
  for (double v : x)
    if (v >= -0.5) xm.push_back(v);
  expm1Lanes(xm.data(), z.data(), static_cast<int>(xm.size()));
  for (size_t i = 0; i < xm.size(); ++i) {
    const double ref = std::expm1(xm[i]);
    worstExpm1 = std::max(worstExpm1, std::abs(z[i] - ref) / std::abs(std::nextafter(ref, 0.0) - ref));
  }
  EXPECT_LE(worstExp, 2.0);
  EXPECT_LE(worstExpm1, 2.0);
  if (std::getenv("CAMSIM_VERBOSE")) std::printf("worst: exp %.2f ulp, expm1 %.2f ulp\n", worstExp, worstExpm1);
}

TEST(PoissonLanes, VectorLogAndLog1pAreWithinTwoUlpsOfLibm) {
  // PTRS's test in lanes compares logs: glibc's log and log1p (correctly rounded in all but rare
  // cases, < 1 ulp) are the reference, over every octave PTRS reaches (V and the hat's argument
  // from 2⁻⁵³ up, 2πk up to 2πˑ2⁵³) and log1p's argument from −1 + 2⁻²⁰ to 10⁶.
  std::vector<double> x, y;
  for (int i = 0; i < 200000; ++i) x.push_back(std::pow(2.0, -53.0 + 110.0 * i / 199999.0) * (1.0 + 1e-7 * (i % 97)));
  x.push_back(1.0);
  x.push_back(0x1p-53);
  for (int i = 0; i < 100000; ++i) y.push_back(-1.0 + std::pow(2.0, -20.0 + 40.0 * i / 99999.0));
  for (int i = 0; i < 100000; ++i) y.push_back((i % 2 ? -1.0 : 1.0) * std::pow(10.0, -300.0 + 299.5 * i / 99999.0));
  std::vector<double> lx(x.size()), ly(y.size());
  logLanes(x.data(), lx.data(), static_cast<int>(x.size()));
  log1pLanes(y.data(), ly.data(), static_cast<int>(y.size()));
  auto ulps = [](double got, double ref) {
    if (got == ref) return 0.0;
    return std::abs(got - ref) / std::abs(std::nextafter(ref, std::numeric_limits<double>::infinity()) - ref);
  };
  double worstLog = 0, worstLog1p = 0;
  for (size_t i = 0; i < x.size(); ++i) worstLog = std::max(worstLog, ulps(lx[i], std::log(x[i])));
  for (size_t i = 0; i < y.size(); ++i) worstLog1p = std::max(worstLog1p, ulps(ly[i], std::log1p(y[i])));
  double zero[1] = {0.0}, logZero[1];
  logLanes(zero, logZero, 1);
  EXPECT_EQ(logZero[0], -std::numeric_limits<double>::infinity());
  EXPECT_LE(worstLog, 2.0);
  EXPECT_LE(worstLog1p, 2.0);
  if (std::getenv("CAMSIM_VERBOSE")) std::printf("worst: log %.2f ulp, log1p %.2f ulp\n", worstLog, worstLog1p);
}

TEST(PoissonLanes, DecidedLanesAreTheScalarDrawOfTheSameWords) {
  // Lanes of many means across both branches: where the lanes decide, the count and the words
  // consumed are those of poissonVariate on a Sampler of the same stream.
  constexpr int N = kPoissonLanes;
  const double means[] = {0.0, 1e-9, 0.3, 0.5, 2.0, 7.0, 11.99, 12.0, 20.0, 50.0, 300.0, 3000.0, 9000.0, 1e5, 2e6, 5e6, 1e17};
  int decidedCount = 0, lanesCount = 0;
  for (double mu0 : means) {
    // With `deferred` given (PTRS stopped at its first trial's squeeze): the lanes it decides are
    // decided alike without it, and the lanes it defers are PTRS's lanes that the squeeze did not
    // accept, a share 1 − (1 − 2·0.07)·v_r of them (the squeeze accepts |U| ≤ 0.43 and
    // V ≤ v_r = 0.9277 − 3.6224/(b − 2), b = 0.931 + 2.53·√μ: Hörmann 1993, algorithm PTRS).
    double deferredLanes = 0, squeezeExpected = 0, ptrsLanes = 0;
    for (int g = 0; g < 4000; ++g) {
      uint32_t ctr[4][N], b0[4][N], b1[4][N];
      double mu[N], k[N];
      int used[N];
      for (int l = 0; l < N; ++l) {
        const uint64_t key = static_cast<uint64_t>(g) * N + l;
        ctr[0][l] = static_cast<uint32_t>(key);
        ctr[1][l] = static_cast<uint32_t>(key >> 32);
        ctr[2][l] = 9u;
        ctr[3][l] = 0u;
        mu[l] = mu0 * (1.0 + 0.01 * l);  // one mean per lane
      }
      philox4x32x10Lanes(ctr, 5u, 6u, b0);
      for (int l = 0; l < N; ++l) ctr[3][l] = 1u;
      philox4x32x10Lanes(ctr, 5u, 6u, b1);
      const uint32_t decided = poissonLanes(mu, b0, b1, k, used);
      double kFirst[N];
      int usedFirst[N];
      uint32_t deferred = ~0u;
      const uint32_t decidedFirst = poissonLanes(mu, b0, b1, kFirst, usedFirst, &deferred);
      for (int l = 0; l < N; ++l) {
        const bool ptrs = mu[l] >= 12.0 && mu[l] <= 0x1p52;
        if (decidedFirst >> l & 1u) {
          ASSERT_TRUE(decided >> l & 1u) << "mean " << mu[l];
          ASSERT_EQ(kFirst[l], k[l]) << "mean " << mu[l];
          ASSERT_EQ(usedFirst[l], used[l]) << "mean " << mu[l];
          ASSERT_LE(usedFirst[l], 4);  // the first trial's words at most
        }
#if defined(__AVX512F__) && defined(__AVX512DQ__) && defined(__AVX512CD__)
        ASSERT_EQ((deferred >> l & 1u) != 0, ptrs && !(decidedFirst >> l & 1u)) << "mean " << mu[l];
#else
        ASSERT_EQ(deferred, 0u);
#endif
        if (ptrs) {
          const double b = 0.931 + 2.53 * std::sqrt(mu[l]);
          squeezeExpected += (1.0 - 2.0 * 0.07) * (0.9277 - 3.6224 / (b - 2.0));
          deferredLanes += deferred >> l & 1u;
          ++ptrsLanes;
        }
      }
      for (int l = 0; l < N; ++l) {
        ++lanesCount;
        if (!(decided >> l & 1u)) continue;
        ++decidedCount;
        Sampler s(0x0000000600000005ull, static_cast<uint64_t>(g) * N + l, 9u);
        ASSERT_EQ(k[l], poissonVariate(mu[l], s)) << "mean " << mu[l];
        // The word after the draw is the lane's word used[l] (past both blocks: the stream's next).
        PrefetchedStream after(0x0000000600000005ull, static_cast<uint64_t>(g) * N + l, 9u, b0, b1, l);
        ASSERT_LE(used[l], 4 * kPoissonLanesTrials);
        after.skip(used[l]);
        ASSERT_EQ(s.nextU32(), after.nextU32()) << "mean " << mu[l];
      }
    }
#if defined(__AVX512F__) && defined(__AVX512DQ__) && defined(__AVX512CD__)
    // 64 000 lanes a mean: the binomial share's σ is below 0.0018, so 0.01 is over 5σ.
    if (ptrsLanes > 0) {
      EXPECT_NEAR(deferredLanes / ptrsLanes, 1.0 - squeezeExpected / ptrsLanes, 0.01) << "mean " << mu0;
    }
#endif
  }
  if (std::getenv("CAMSIM_VERBOSE")) std::printf("decided %d of %d lanes\n", decidedCount, lanesCount);
#if defined(__AVX512F__) && defined(__AVX512DQ__) && defined(__AVX512CD__)
  // Most lanes are decided: all but the 1e17 ones (1/17), PTRS's that its first
  // kPoissonLanesTrials = 2 trials do not settle (~1.5 % of them: each trial accepts ~0.88) and
  // 2⁻¹² of the inversion's (at most 16/17 = 0.941; measured 0.927).
  EXPECT_GT(decidedCount, 0.92 * lanesCount);
#endif
}

TEST(PoissonLanes, TheTestsSinglePrecisionPassIsSureOnlyWhereTheExactTestAgrees) {
  // PTRS's test, log V + log(1/α) − log(a/us² + b) ≤ log pmf(k; μ), against the same in long
  // double with lgammal (the exact test, independently written), at uniforms V placed a relative
  // δ from the test's boundary V*: wherever the single-precision pass says it is sure, its answer
  // must be the exact one; it must be sure well away from the boundary (δ = 1 %, μ ≤ 10⁴) and never within
  // 10⁻⁹ of it (its bound is 2⁻¹⁷ of the terms' magnitudes).
#if defined(__AVX512F__) && defined(__AVX512DQ__) && defined(__AVX512CD__)
  std::vector<double> mu, k, U, V, delta;
  std::vector<long double> margin;  // exact lhs − rhs
  for (double m : {12.0, 12.5, 20.0, 50.0, 300.0, 3000.0, 1e4, 1e5, 1e6, 1e8})
    for (double z = -5.0; z <= 5.0; z += 0.5)
      for (double u : {-0.49, -0.3, -0.1, 0.05, 0.2, 0.45})
        for (double d : {-1e-2, -1e-4, -1e-5, -1e-6, -1e-9, 1e-9, 1e-6, 1e-5, 1e-4, 1e-2}) {
          const double kk = std::floor(m + z * std::sqrt(m));
          if (kk < 0.0) continue;
          // a and b as the draw computes them (doubles): the test's inputs.
          const double b = 0.931 + 2.53 * std::sqrt(m), a = -0.059 + 0.02483 * b, us = 0.5 - std::abs(u);
          const long double logInvAlpha = std::log(1.1239L + 1.1328L / (b - 3.4L));
          const long double logPmf = kk * std::log(static_cast<long double>(m)) - m - std::lgamma(kk + 1.0L);
          const long double shape = std::log(static_cast<long double>(a) / (static_cast<long double>(us) * us) + b);
          const long double logVStar = logPmf - logInvAlpha + shape;
          const double v = static_cast<double>(std::exp(logVStar) * (1.0L + d));
          if (!(v > 0.0 && v < 1.0)) continue;
          mu.push_back(m), k.push_back(kk), U.push_back(u), V.push_back(v), delta.push_back(d);
          margin.push_back(std::log(static_cast<long double>(v)) + logInvAlpha - shape - logPmf);
        }
  int sureCount = 0, wideSure = 0, wide = 0, narrowSure = 0;
  for (size_t i0 = 0; i0 < mu.size(); i0 += 16) {
    const int n = static_cast<int>(std::min<size_t>(16, mu.size() - i0));
    uint32_t accept = 0;
    const uint32_t sure = ptrsFloatTestLanes(&mu[i0], &k[i0], &U[i0], &V[i0], n, &accept);
    for (int l = 0; l < n; ++l) {
      const size_t i = i0 + l;
      const bool isSure = sure >> l & 1u, exactAccepts = margin[i] <= 0;
      if (isSure) {
        ++sureCount;
        ASSERT_EQ(static_cast<bool>(accept >> l & 1u), exactAccepts)
            << "mu " << mu[i] << " k " << k[i] << " U " << U[i] << " delta " << delta[i];
      }
      if (std::abs(delta[i]) == 1e-2 && mu[i] <= 1e4) ++wide, wideSure += isSure;
      if (std::abs(delta[i]) == 1e-9) narrowSure += isSure;
    }
  }
  if (std::getenv("CAMSIM_VERBOSE"))
    std::printf("%zu lanes, %d sure; 1e-2 from the boundary: %d of %d sure\n", mu.size(), sureCount, wideSure, wide);
  // 1 % from the boundary is beyond the bound up to μ = 10⁴ (5σ from μ, 2⁻¹⁷ of ~10³ is 0.8 %);
  // from 10⁵ on the pass leaves more and more lanes to the test in doubles.
  EXPECT_GT(wide, 1000);
  EXPECT_EQ(wideSure, wide);
  EXPECT_EQ(narrowSure, 0);
#else
  GTEST_SKIP() << "no AVX-512: poissonLanes decides no lane";
#endif
}

TEST(PoissonLanes, SensorShotNoiseIsPoissonInEveryRegime) {
  // The sensor stage end to end, shot noise alone (unit gain, no offsets, a 16-bit ADC and a
  // well that never fills): its DN are the Poisson counts, χ² against the pmf (Boost) at means on
  // both sides of each branch of the lanes and of the scalar draw.
  SensorDesc d;
  d.qe = {Spectrum::constant(1.0)};
  d.exposureTime_s = 1.0;
  d.readNoise_e = 0.0;
  d.noise.read = false;
  d.noise.rowColumn = false;
  d.noise.dsnu = d.noise.prnu = false;
  d.noise.fullWell = false;
  d.systemGain_DN_per_e = 1.0;
  d.adcBits = 16;
  const int W = 320, H = 250;  // 80 000 pixels
  const WavelengthGrid grid(550.0, 551.0, 1);
  const Sensor sensor(d, test::pixelArray(W, H, 1e-12), grid);
  const float unit = 1.0f;
  const double ePerIrradiance = sensor.meanPhotoElectrons(&unit, 0);
  for (double mu : {0.02, 0.45, 0.55, 3.0, 11.9, 12.1, 300.0, 20000.0}) {
    IrradianceImage image;
    image.width = W, image.height = H, image.bands = 1;
    image.E.assign(static_cast<size_t>(W) * H, static_cast<float>(mu / ePerIrradiance));
    const double exact = sensor.meanPhotoElectrons(image.E.data(), 0);  // the float-rounded mean
    const RawFrame f = exposeFrame(sensor, image, 31, 2).raw;
    const std::vector<double> counts(f.dn.begin(), f.dn.end());
    const Chi2 c = chi2OfCounts(exact, counts);
    EXPECT_LT(c.stat, chi2Critical(c.dof)) << "mu " << exact << " dof " << c.dof;
    if (std::getenv("CAMSIM_VERBOSE")) std::printf("sensor mu %.6g: chi2 %.1f on %d dof (critical %.1f)\n", exact, c.stat, c.dof, chi2Critical(c.dof));
  }
}
