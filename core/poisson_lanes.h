// Poisson variates for 16 pixels at once (the sensor's shot noise), from the first two Philox
// blocks of each pixel's stream: the common cases in vector lanes (AVX-512), the rest left to
// poissonVariate (core/random_variates.h), which draws them from the same words.
#pragma once

#include <cstdint>

namespace camsim {

inline constexpr int kPoissonLanes = 16;

/// \brief Lane l's stream is given by its first two Philox blocks: word w of block 0 at
/// b0[w][l], of block 1 at b1[w][l]. For each lane l with mean mu[l]: where a vector fast path decides it, its count in
/// k[l], the words of its stream it consumed in used[l] (at most 4·kPoissonLanesTrials), and bit
/// l set in the result. The fast paths are poissonVariate's own: below a mean of 12 the inversion
/// (when the full-resolution uniform needs no more than its first two words), from 12 to 2⁵²
/// PTRS's first kPoissonLanesTrials trials (the squeeze, else the test against the log pmf, by a
/// vector log within 1 ulp of libm's: a count can differ from the scalar draw's only where the
/// two sides of that test agree to a few ulps, about one draw in 10¹⁵ at moderate means); a mean
/// ≤ 0 (or NaN) gives 0 from no words. The other lanes (bit clear): the caller draws
/// poissonVariate(mu[l], stream) from the lane's first word, as if no lane had been tried.
/// Without AVX-512 no lane is decided (0). b1 is read only when some lane's mean is at least
/// kPoissonRejectionFrom (its second trial): below that, b1 may be left unset.
/// Two trials: a third (for the ~1.5 % of lanes two leave undecided) ran for the whole group
/// in a fifth of groups and cost more than drawing those lanes one by one (bench/RESULTS.md).
/// A trial takes one block, so two trials are what b0 and b1 hold. For lanes of mean ≥ 12 alone
/// b0 and b1 may be any two consecutive blocks t and t + 1 of their streams: PTRS's trials are
/// alike, so these are its trials t + 1 and t + 2, and used[l] counts from block t (the sensor
/// gathers the lanes two trials leave open and draws them so from blocks 2 and 3).
/// With `deferred` given, PTRS stops at its first trial's squeeze: a lane of mean ≥ 12 that the
/// squeeze does not accept is left undecided with its bit set in *deferred, for the caller to
/// gather with others alike and draw in full later (by poissonLanes again, from the same words);
/// b1 is not read. Without AVX-512, *deferred is 0.
inline constexpr int kPoissonLanesTrials = 2;
uint32_t poissonLanes(const double (&mu)[kPoissonLanes], const uint32_t (&b0)[4][kPoissonLanes],
                      const uint32_t (&b1)[4][kPoissonLanes], double (&k)[kPoissonLanes], int (&used)[kPoissonLanes],
                      uint32_t* deferred = nullptr);

/// The first pass of poissonLanes' PTRS test, in single precision, for tests of its error
/// bound: n ≤ 16 lanes of mean mu[l] ≥ 12, candidate count k[l] ≥ 0 (an integer), the trial's
/// uniforms U[l] in [−½, ½) and V[l] in [0, 1). Bit l of the result is set where the pass is
/// sure of the test's answer, and bit l of *accept where it accepts. 0 without AVX-512.
uint32_t ptrsFloatTestLanes(const double* mu, const double* k, const double* U, const double* V, int n,
                            uint32_t* accept);

/// e^x and e^x − 1 in vector lanes as poissonLanes computes them (x ≤ 0; e^x − 1 for |x| ≤ ½),
/// n values; std::exp and std::expm1 without AVX-512. For tests of their accuracy.
void expLanes(const double* x, double* out, int n);
void expm1Lanes(const double* x, double* out, int n);
/// log x (x ≥ 0) and log(1 + y) (y > −1) as poissonLanes' test computes them; std::log and
/// std::log1p without AVX-512. For tests of their accuracy.
void logLanes(const double* x, double* out, int n);
void log1pLanes(const double* x, double* out, int n);

}  // namespace camsim
