// Random variates for the sensor: Poisson (exact up to 2⁵², normal with a stated bound beyond),
// Gaussian and Tukey-lambda, all drawn from a counter-based Sampler.
#pragma once

#include <algorithm>
#include <array>
#include <cmath>

#include "core/sampler.h"

namespace camsim {

/// log P(k) of a Poisson distribution of mean mu, accurate to about 10⁻¹⁰ absolute for every
/// k and mu up to 2⁵²: beyond k = 10 by Stirling's series in the form
/// (k − μ) − k·log1p((k − μ)/μ) − ½·log(2πk) − δ(k), which keeps the O(1) result of terms that
/// are each ~μ (the plain −μ + k·log μ − lgamma(k+1) loses ~10⁻³ at μ = 10¹²).
inline double poissonLogPmf(double k, double mu) {
  if (k < 10.0) return -mu + k * std::log(mu) - std::lgamma(k + 1.0);
  const double d = k - mu, ik = 1.0 / k, ik2 = ik * ik;
  // δ(k) = lgamma(k+1) − Stirling: 1/(12k) − 1/(360k³) + 1/(1260k⁵), truncation < 1/(1680k⁷).
  const double delta = ik * (1.0 / 12.0 - ik2 * (1.0 / 360.0 - ik2 / 1260.0));
  return d - k * std::log1p(d / mu) - 0.5 * std::log(6.283185307179586 * k) - delta;
}

/// 1/k for k = 0 … 200 (0 at k = 0), for the inversion's recurrence.
inline constexpr std::array<double, 201> kReciprocals = [] {
  std::array<double, 201> r{};
  for (int k = 1; k <= 200; ++k) r[k] = 1.0 / k;
  return r;
}();

/// The largest mean camsim samples exactly: integers stay exact in a double below 2⁵³.
inline constexpr double kPoissonExactLimit = 0x1p52;
/// Below this mean poissonVariate inverts the CDF (one uniform); from it on, PTRS (trials).
inline constexpr double kPoissonRejectionFrom = 12.0;

/// \brief A Poisson variate of mean mu ≥ 0, as a double.
/// mu < 12: inversion of the CDF with one uniform of full resolution near 0 (Sampler::nextOpenFine),
/// so P(k ≥ 1) = 1 − e^−μ holds to a relative 2⁻⁵² even at μ = 10⁻¹² (a 32-bit uniform gives 0
/// below μ = 2⁻³²). 12 ≤ mu ≤ 2⁵² (4.5·10¹⁵): Hörmann's transformed rejection with squeeze,
/// PTRS (W. Hörmann, "The transformed rejection method for generating Poisson random
/// variables", Insurance: Mathematics and Economics 12, 1993) with 53-bit uniforms and the
/// Stirling-form log pmf; exact up to the rounding of doubles. Beyond 2⁵²: round(μ + √μ·z), z
/// standard normal, whose distribution function is within 0.4748/√μ < 7.1·10⁻⁹ of the Poisson
/// one (the Berry–Esseen bound with Shevtsova's constant, applied to μ as a sum of many small
/// Poisson terms) — and a mean that large saturates any pixel well camsim accepts.
/// S is a Sampler, or in tests anything with nextOpenFine() and next53().
template <class S>
double poissonVariate(double mu, S& s) {
  if (!(mu > 0.0)) return 0.0;
  if (mu < kPoissonRejectionFrom) {
    const double u = s.nextOpenFine();
    // P(k ≥ 1) = 1 − e^−μ: by expm1 for small μ, where 1 − e^−μ would lose digits (from μ = ½
    // on it loses under one ulp, and e^−μ is needed anyway).
    const double e0 = std::exp(-mu);
    const double tail = mu < 0.5 ? -std::expm1(-mu) : 1.0 - e0;
    if (u >= tail) return 0.0;
    // Given k ≥ 1, w = 1 − u / P(k ≥ 1) is uniform in (0, 1): invert the zero-truncated pmf.
    // (1 − … keeps k a decreasing function of u throughout: the smallest u give the largest k.)
    const double invTail = 1.0 / tail;
    const double w = 1.0 - u * invTail;
    double p = mu * e0 * invTail, cdf = p;
    int k = 1;
    while (w > cdf && k < 200) {
      ++k;
      p *= mu * kReciprocals[k];  // P(k) = P(k−1)·μ/k, without a division per step
      cdf += p;
    }
    return k;
  }
  if (mu <= kPoissonExactLimit) {
    const double smu = std::sqrt(mu);
    const double b = 0.931 + 2.53 * smu;
    const double a = -0.059 + 0.02483 * b;
    const double vr = 0.9277 - 3.6224 / (b - 2.0);
    double logInvAlpha = 0.0;  // log(1/α), needed only past the squeeze: computed there, once
    bool haveLogInvAlpha = false;
    for (;;) {
      const double U = s.next53() - 0.5;
      const double V = s.next53();
      const double us = 0.5 - std::abs(U);
      const double k = std::floor((2.0 * a / us + b) * U + mu + 0.43);
      if (us >= 0.07 && V <= vr) return k;
      if (k < 0.0 || (us < 0.013 && V > us)) continue;
      if (!haveLogInvAlpha) {
        logInvAlpha = std::log(1.1239 + 1.1328 / (b - 3.4));
        haveLogInvAlpha = true;
      }
      if (std::log(V) + logInvAlpha - std::log(a / (us * us) + b) <= poissonLogPmf(k, mu)) return k;
    }
  }
  const double u1 = 1.0 - s.next53(), u2 = s.next53();
  const double z = std::sqrt(-2.0 * std::log(u1)) * std::cos(6.283185307179586 * u2);
  return std::max(0.0, std::floor(mu + std::sqrt(mu) * z + 0.5));
}

/// Standard normal variate (Box–Muller).
inline double normalVariate(Sampler& s) {
  const double u1 = 1.0 - s.next1D(), u2 = s.next1D();  // u1 in (0, 1]
  return std::sqrt(-2.0 * std::log(u1)) * std::cos(6.283185307179586 * u2);
}

/// \brief The ziggurat of the standard normal (G. Marsaglia and W. W. Tsang, "The ziggurat
/// method for generating random variables", J. Statistical Software 5(8), 2000): 256 layers of
/// equal area v under e^(−x²/2), the base layer holding the tail beyond r. r and v are solved
/// here to double precision (bisection on r until the top layer closes at x = 0), not taken
/// rounded from the paper (r = 3.6541528853610088, v = 4.92867323399·10⁻³).
struct NormalZiggurat {
  static constexpr int kLayers = 256;
  double r = 0.0, v = 0.0;
  double x[kLayers + 1];  ///< x[0] = v/f(r) (the base layer's width), x[1] = r, …, x[256] = 0
  double f[kLayers + 1];  ///< f[i] = e^(−x[i]²/2); f[256] = 1
  NormalZiggurat();
};
/// The tables, built once.
const NormalZiggurat& normalZiggurat();

/// \brief A standard normal variate by the ziggurat, exact up to the rounding of doubles.
/// One 64-bit draw decides ~99 % of the variates: bits 0–7 the layer, bit 8 the sign, bits 11–63
/// the 53-bit position in it (disjoint bits, so the layer and the value are independent, the
/// flaw Doornik 2005 found in the 32-bit original). The rest: the wedge test by a second
/// uniform, or Marsaglia's exact tail beyond r. S: Sampler or PrefetchedStream.
template <class S>
double zigguratNormal(S& s, const NormalZiggurat& z);

/// The ziggurat's rare cases (about 1 % of draws), kept out of line so the common one inlines:
/// layer i's point x, not inside its rectangle.
template <class S>
[[gnu::noinline]] double zigguratOutside(S& s, const NormalZiggurat& z, int i, double sign, double x) {
  if (i == 0) {
    // The tail beyond r: x = r + a with density ∝ e^(−(r+a)²/2) ≤ e^(−r²/2)·e^(−r·a), sampled by
    // rejection from the exponential of rate r (accept when 2b > a², b exponential).
    for (;;) {
      const double a = -std::log(1.0 - s.next53()) / z.r;
      const double b = -std::log(1.0 - s.next53());
      if (b + b > a * a) return sign * (z.r + a);
    }
  }
  // The wedge between x[i+1] and x[i]: a point uniform in the layer's height, under the curve?
  const double y = z.f[i] + s.next53() * (z.f[i + 1] - z.f[i]);
  if (y < std::exp(-0.5 * x * x)) return sign * x;
  return zigguratNormal(s, z);  // rejected: a new draw from the start
}

template <class S>
inline double zigguratNormal(S& s, const NormalZiggurat& z) {
  const uint64_t w = s.nextU64();
  const int i = static_cast<int>(w & 0xFFu);
  const double sign = (w & 0x100u) ? -1.0 : 1.0;
  const double x = static_cast<double>(w >> 11) * 0x1p-53 * z.x[i];
  if (x < z.x[i + 1]) [[likely]] return sign * x;
  return zigguratOutside(s, z, i, sign, x);
}
template <class S>
double zigguratNormal(S& s) {
  return zigguratNormal(s, normalZiggurat());
}

/// \brief Standard deviation of the Tukey-lambda distribution with shape λ (λ > −1/2):
/// σ² = (2/λ²)·(1/(1+2λ) − Γ(λ+1)²/Γ(2λ+2)); the logistic π/√3 at λ = 0.
inline double tukeyLambdaStdDev(double lambda) {
  if (std::abs(lambda) < 1e-6) return 3.14159265358979323846 / std::sqrt(3.0);
  const double g = std::exp(2.0 * std::lgamma(lambda + 1.0) - std::lgamma(2.0 * lambda + 2.0));
  return std::sqrt(2.0 / (lambda * lambda) * (1.0 / (1.0 + 2.0 * lambda) - g));
}

/// A Tukey-lambda variate with unit variance: Q(u) = (u^λ − (1−u)^λ)/λ, divided by σ(λ).
template <class S>
double tukeyLambdaVariate(double lambda, double invStdDev, S& s) {
  double u = s.next1D();
  if (u <= 0.0) u = 0x1p-33;
  const double q = std::abs(lambda) < 1e-6 ? std::log(u / (1.0 - u))
                                          : (std::pow(u, lambda) - std::pow(1.0 - u, lambda)) / lambda;
  return q * invStdDev;
}

}  // namespace camsim
