// Random variates for the sensor: Poisson (exact for small and moderate means, normal beyond
// 10⁷), Gaussian and Tukey-lambda, all drawn from a counter-based Sampler.
#pragma once

#include <cmath>

#include "core/sampler.h"

namespace camsim {

/// \brief A Poisson variate of mean mu ≥ 0, as a double so that means up to 10¹² fit.
/// mu < 12: inversion of the CDF with one uniform (exact). 12 ≤ mu < 10⁷: Hörmann's transformed
/// rejection with squeeze, PTRS (W. Hörmann, "The transformed rejection method for generating
/// Poisson random variables", Insurance: Mathematics and Economics 12, 1993), exact. mu ≥ 10⁷:
/// round(mu + √mu·z) with z standard normal; the neglected skewness is 1/√mu < 3·10⁻⁴.
inline double poissonVariate(double mu, Sampler& s) {
  if (!(mu > 0.0)) return 0.0;
  if (mu < 12.0) {
    double p = std::exp(-mu), cdf = p;
    const double u = s.next1D();
    int k = 0;
    while (u > cdf && k < 200) {
      ++k;
      p *= mu / k;
      cdf += p;
    }
    return k;
  }
  if (mu < 1e7) {
    const double smu = std::sqrt(mu), logMu = std::log(mu);
    const double b = 0.931 + 2.53 * smu;
    const double a = -0.059 + 0.02483 * b;
    const double invAlpha = 1.1239 + 1.1328 / (b - 3.4);
    const double vr = 0.9277 - 3.6224 / (b - 2.0);
    for (;;) {
      const double U = s.next1D() - 0.5;
      const double V = s.next1D();
      const double us = 0.5 - std::abs(U);
      const double k = std::floor((2.0 * a / us + b) * U + mu + 0.43);
      if (us >= 0.07 && V <= vr) return k;
      if (k < 0.0 || (us < 0.013 && V > us)) continue;
      if (std::log(V) + std::log(invAlpha) - std::log(a / (us * us) + b) <=
          -mu + k * logMu - std::lgamma(k + 1.0))
        return k;
    }
  }
  const double u1 = 1.0 - s.next1D(), u2 = s.next1D();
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
