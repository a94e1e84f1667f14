// Random variates for the sensor: Poisson (exact up to 2⁵², normal with a stated bound beyond),
// Gaussian and Tukey-lambda, all drawn from a counter-based Sampler.
#pragma once

#include <algorithm>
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

/// The largest mean camsim samples exactly: integers stay exact in a double below 2⁵³.
inline constexpr double kPoissonExactLimit = 0x1p52;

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
  if (mu < 12.0) {
    const double u = s.nextOpenFine();
    const double tail = -std::expm1(-mu);  // P(k ≥ 1), exact for tiny mu
    if (u >= tail) return 0.0;
    // Given k ≥ 1, w = 1 − u / P(k ≥ 1) is uniform in (0, 1): invert the zero-truncated pmf.
    // (1 − … keeps k a decreasing function of u throughout: the smallest u give the largest k.)
    const double w = 1.0 - u / tail;
    double p = mu * std::exp(-mu) / tail, cdf = p;
    int k = 1;
    while (w > cdf && k < 200) {
      ++k;
      p *= mu / k;
      cdf += p;
    }
    return k;
  }
  if (mu <= kPoissonExactLimit) {
    const double smu = std::sqrt(mu);
    const double b = 0.931 + 2.53 * smu;
    const double a = -0.059 + 0.02483 * b;
    const double logInvAlpha = std::log(1.1239 + 1.1328 / (b - 3.4));
    const double vr = 0.9277 - 3.6224 / (b - 2.0);
    for (;;) {
      const double U = s.next53() - 0.5;
      const double V = s.next53();
      const double us = 0.5 - std::abs(U);
      const double k = std::floor((2.0 * a / us + b) * U + mu + 0.43);
      if (us >= 0.07 && V <= vr) return k;
      if (k < 0.0 || (us < 0.013 && V > us)) continue;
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

/// \brief Standard deviation of the Tukey-lambda distribution with shape λ (λ > −1/2):
/// σ² = (2/λ²)·(1/(1+2λ) − Γ(λ+1)²/Γ(2λ+2)); the logistic π/√3 at λ = 0.
inline double tukeyLambdaStdDev(double lambda) {
  if (std::abs(lambda) < 1e-6) return 3.14159265358979323846 / std::sqrt(3.0);
  const double g = std::exp(2.0 * std::lgamma(lambda + 1.0) - std::lgamma(2.0 * lambda + 2.0));
  return std::sqrt(2.0 / (lambda * lambda) * (1.0 / (1.0 + 2.0 * lambda) - g));
}

/// A Tukey-lambda variate with unit variance: Q(u) = (u^λ − (1−u)^λ)/λ, divided by σ(λ).
inline double tukeyLambdaVariate(double lambda, double invStdDev, Sampler& s) {
  double u = s.next1D();
  if (u <= 0.0) u = 0x1p-33;
  const double q = std::abs(lambda) < 1e-6 ? std::log(u / (1.0 - u))
                                          : (std::pow(u, lambda) - std::pow(1.0 - u, lambda)) / lambda;
  return q * invStdDev;
}

}  // namespace camsim
