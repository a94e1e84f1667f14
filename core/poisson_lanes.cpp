#include "core/poisson_lanes.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>

#include "core/random_variates.h"
#include "core/sampler.h"

#if defined(__AVX512F__) && defined(__AVX512DQ__) && defined(__AVX512CD__)
#include <immintrin.h>
#define CAMSIM_POISSON_LANES 1
#if defined(__GNUC__) && !defined(__clang__)
// GCC 12 flags the _mm512_undefined_* inside its own AVX-512 intrinsics (a false positive).
#pragma GCC diagnostic ignored "-Wmaybe-uninitialized"
#pragma GCC diagnostic ignored "-Wuninitialized"
#endif
#else
#define CAMSIM_POISSON_LANES 0
#endif

namespace camsim {

#if CAMSIM_POISSON_LANES
namespace {

// 1/j! for j = 0 … 18.
constexpr std::array<double, 19> kInvFactorial = [] {
  std::array<double, 19> c{};
  double f = 1.0;
  for (int j = 0; j < 19; ++j) {
    if (j > 0) f *= j;
    c[j] = 1.0 / f;
  }
  return c;
}();

inline __m512d set1(double v) { return _mm512_set1_pd(v); }

// lgamma(k + 1) for k = 0 … 9, std::lgamma's own values (poissonLogPmf's below k = 10).
const std::array<double, 10>& logFactorials() {
  static const std::array<double, 10> t = [] {
    std::array<double, 10> v{};
    for (int k = 0; k < 10; ++k) v[k] = std::lgamma(k + 1.0);
    return v;
  }();
  return t;
}

// fdlibm's two-part ln 2: the high part's low 21 bits are zero, so n·kLn2Hi is exact for |n| < 2²¹.
constexpr double kLn2Hi = 6.93147180369123816490e-01;
constexpr double kLn2Lo = 1.90821492927058770002e-10;

// e^x for −708 ≤ x ≤ 0: x = n·ln 2 + r with |r| ≤ ½·ln 2 (Cody–Waite, fdlibm's two-part ln 2,
// whose high part times n is exact), e^r by its Taylor series to r¹³ (the first term left out,
// r¹⁴/14!, is below 4·10⁻¹⁸ of e^r), then times 2ⁿ exactly (scalef).
inline __m512d vexp(__m512d x) {
  const __m512d n = _mm512_roundscale_pd(_mm512_mul_pd(x, set1(1.4426950408889634)),
                                         _MM_FROUND_TO_NEAREST_INT | _MM_FROUND_NO_EXC);
  __m512d r = _mm512_fnmadd_pd(n, set1(kLn2Hi), x);
  r = _mm512_fnmadd_pd(n, set1(kLn2Lo), r);
  __m512d p = set1(kInvFactorial[13]);
  for (int j = 12; j >= 0; --j) p = _mm512_fmadd_pd(p, r, set1(kInvFactorial[j]));
  return _mm512_scalef_pd(p, n);
}

// e^x − 1 for |x| ≤ ½: x·Σ_{j=0}^{17} x^j/(j+1)! (the first term left out is below 10⁻²² of it).
inline __m512d vexpm1(__m512d x) {
  __m512d p = set1(kInvFactorial[18]);
  for (int j = 17; j >= 1; --j) p = _mm512_fmadd_pd(p, x, set1(kInvFactorial[j]));
  return _mm512_mul_pd(x, p);
}

// log(1 + f) for f in [√½ − 1, √2 − 1], as in fdlibm's __ieee754_log: with s = f/(2 + f),
// log(1 + f) = 2·atanh(s) = f − h + s·(h + R), h = f²/2, R = Σ_{j≥1} 2·s^{2j}/(2j + 1) (the
// series to j = 11: |s| ≤ 0.1716, and the first term left out, 2s²⁴/25, is below 10⁻¹⁹ of R's
// first). Returned as its two parts: f and the rest, so that the caller adds them last.
inline __m512d vlog1pKernel(__m512d f, __m512d& rest) {
  const __m512d s = _mm512_div_pd(f, _mm512_add_pd(set1(2.0), f));
  const __m512d z = _mm512_mul_pd(s, s);
  __m512d R = set1(2.0 / 23.0);
  for (int j = 10; j >= 1; --j) R = _mm512_fmadd_pd(R, z, set1(2.0 / (2 * j + 1)));
  R = _mm512_mul_pd(R, z);
  const __m512d h = _mm512_mul_pd(set1(0.5), _mm512_mul_pd(f, f));
  rest = _mm512_sub_pd(_mm512_mul_pd(s, _mm512_add_pd(h, R)), h);
  return f;
}

// log x for x > 0 finite (0 gives −∞): x = 2^E·m with m in [√½, √2), then E·ln 2 (its high part
// exact) + log(1 + (m − 1)) (m − 1 is exact).
inline __m512d vlog(__m512d x) {
  const __m512d m0 = _mm512_getmant_pd(x, _MM_MANT_NORM_1_2, _MM_MANT_SIGN_zero);  // [1, 2)
  __m512d E = _mm512_getexp_pd(x);
  const __mmask8 big = _mm512_cmp_pd_mask(m0, set1(1.4142135623730951), _CMP_GE_OQ);
  const __m512d m = _mm512_mask_mul_pd(m0, big, m0, set1(0.5));
  E = _mm512_mask_add_pd(E, big, E, set1(1.0));
  __m512d rest;
  const __m512d f = vlog1pKernel(_mm512_sub_pd(m, set1(1.0)), rest);
  const __m512d lo = _mm512_fmadd_pd(E, set1(kLn2Lo), rest);
  const __m512d r = _mm512_fmadd_pd(E, set1(kLn2Hi), _mm512_add_pd(f, lo));
  return _mm512_mask_blend_pd(_mm512_cmp_pd_mask(x, _mm512_setzero_pd(), _CMP_EQ_OQ), r,
                              set1(-std::numeric_limits<double>::infinity()));
}

// log(1 + y) for y > −1: the kernel on y itself where it lies in the kernel's range (no rounding
// of 1 + y), else log u of u = 1 + y plus the first-order correction (y − (u − 1))/u.
inline __m512d vlog1p(__m512d y) {
  __m512d rest;
  const __m512d f = vlog1pKernel(y, rest);
  const __m512d direct = _mm512_add_pd(f, rest);
  const __mmask8 inside = _mm512_cmp_pd_mask(y, set1(-0.2928932188134524), _CMP_GE_OQ) &
                          _mm512_cmp_pd_mask(y, set1(0.41421356237309503), _CMP_LE_OQ);
  if (inside == 0xFF) return direct;
  const __m512d u = _mm512_add_pd(set1(1.0), y);
  const __m512d c = _mm512_div_pd(_mm512_sub_pd(y, _mm512_sub_pd(u, set1(1.0))), u);
  const __m512d viaLog = _mm512_add_pd(vlog(u), c);
  return _mm512_mask_blend_pd(inside, viaLog, direct);
}

// Single precision for the PTRS test's first pass (ptrsTestInFloat), 16 lanes at once.
inline __m512 set1f(float v) { return _mm512_set1_ps(v); }

// log(1 + f) for f in [√½ − 1, √2 − 1] in single precision: 2·atanh(s), s = f/(2 + f),
// |s| ≤ 0.1716, by the series to s⁹ (the first term left out, 2s¹¹/11, is below 2⁻²⁸ of 2s).
// Within a few units of 2⁻²⁴ of the result.
inline __m512 vlog1pKernelF(__m512 f) {
  const __m512 s = _mm512_div_ps(f, _mm512_add_ps(set1f(2.0f), f));
  const __m512 z = _mm512_mul_ps(s, s);
  __m512 R = set1f(1.0f / 9.0f);
  R = _mm512_fmadd_ps(R, z, set1f(1.0f / 7.0f));
  R = _mm512_fmadd_ps(R, z, set1f(1.0f / 5.0f));
  R = _mm512_fmadd_ps(R, z, set1f(1.0f / 3.0f));
  R = _mm512_fmadd_ps(R, z, set1f(1.0f));
  return _mm512_mul_ps(_mm512_add_ps(s, s), R);
}

// log x for x > 0 finite and normal, single precision: x = 2^E·m, m in [√½, √2), E·ln 2 +
// log(1 + (m − 1)); within a few units of 2⁻²⁴ of max(1, |log x|).
inline __m512 vlogF(__m512 x) {
  const __m512 m0 = _mm512_getmant_ps(x, _MM_MANT_NORM_1_2, _MM_MANT_SIGN_zero);  // [1, 2)
  __m512 E = _mm512_getexp_ps(x);
  const __mmask16 big = _mm512_cmp_ps_mask(m0, set1f(1.41421356f), _CMP_GE_OQ);
  const __m512 m = _mm512_mask_mul_ps(m0, big, m0, set1f(0.5f));
  E = _mm512_mask_add_ps(E, big, E, set1f(1.0f));
  return _mm512_fmadd_ps(E, set1f(0.693147181f), vlog1pKernelF(_mm512_sub_ps(m, set1f(1.0f))));
}

// log(1 + y) for y > −1, single precision: the kernel on y itself inside its range, else
// log(1 + y) (the rounding of 1 + y moves the result by at most 2⁻²⁴, and outside the kernel's
// range |log(1 + y)| ≥ 0.34).
// One kernel for both: where y is inside, its argument is y and E is 0; elsewhere vlogF's.
inline __m512 vlog1pF(__m512 y) {
  const __mmask16 inside = _mm512_cmp_ps_mask(y, set1f(-0.292893219f), _CMP_GE_OQ) &
                           _mm512_cmp_ps_mask(y, set1f(0.414213562f), _CMP_LE_OQ);
  if (inside == 0xFFFF) return vlog1pKernelF(y);
  const __m512 x = _mm512_add_ps(set1f(1.0f), y);
  const __m512 m0 = _mm512_getmant_ps(x, _MM_MANT_NORM_1_2, _MM_MANT_SIGN_zero);  // [1, 2)
  __m512 E = _mm512_getexp_ps(x);
  const __mmask16 big = _mm512_cmp_ps_mask(m0, set1f(1.41421356f), _CMP_GE_OQ);
  const __m512 m = _mm512_mask_mul_ps(m0, big, m0, set1f(0.5f));
  E = _mm512_mask_add_ps(E, big, E, set1f(1.0f));
  const __m512 f = _mm512_mask_blend_ps(inside, _mm512_sub_ps(m, set1f(1.0f)), y);
  E = _mm512_mask_blend_ps(inside, E, _mm512_setzero_ps());
  return _mm512_fmadd_ps(E, set1f(0.693147181f), vlog1pKernelF(f));
}

// Two halves of 8 doubles as 16 floats.
inline __m512 toFloats(__m512d lo, __m512d hi) {
  return _mm512_insertf32x8(_mm512_castps256_ps512(_mm512_cvtpd_ps(lo)), _mm512_cvtpd_ps(hi), 1);
}

// lgamma(k + 1) for k = 0 … 9 in single precision (the rest 0), for a table lookup in lanes.
const std::array<float, 16>& logFactorialsF() {
  static const std::array<float, 16> t = [] {
    std::array<float, 16> v{};
    for (int k = 0; k < 10; ++k) v[k] = static_cast<float>(logFactorials()[k]);
    return v;
  }();
  return t;
}

// log(1/α) = log(1.1239 + 1.1328/(b − 3.4)) in single precision, b − 3.4 ≥ 6.3 (μ ≥ 12): about
// 0.1–0.3; the same for every trial of a lane (so computed once for them).
[[gnu::always_inline]] inline __m512 logInvAlphaF(const __m512d (&b)[2]) {
  const __m512 bf = toFloats(b[0], b[1]);
  return vlogF(_mm512_add_ps(set1f(1.1239f), _mm512_div_ps(set1f(1.1328f), _mm512_sub_ps(bf, set1f(3.4f)))));
}

// The PTRS test of poissonLanes in single precision for the lanes of `test` (two halves of 8,
// k < 10 in smallK, k ≥ 10 in largeK): returns the lanes it is sure of, and adds those it
// accepts to `accepted`. It is sure of a lane when its two sides differ by more than 2⁻¹⁷ (128
// units of 2⁻²⁴) of S, the sum of the magnitudes of their terms (plus 1). Each single-precision
// side is within about 15·2⁻²⁴·S of the exact one: each input is rounded once, each operation
// once, the logs are within a few units of 2⁻²⁴ of max(1, |log|), and k·log1p(x) moves by at
// most 2⁻²⁴·|k − μ| as x = (k − μ)/μ is rounded (k·|x|/(1 + x) = |k − μ|). The double sides
// are within 10⁻¹⁴·S of exact, so where this pass is sure the test in doubles answers alike;
// the rest (two sides that close, an argument below 2⁻¹⁰⁰) are left to it. lia: logInvAlphaF(b).
[[gnu::always_inline]] inline __mmask16 ptrsTestInFloat(const __mmask8 (&test)[2], const __mmask8 (&smallK)[2], const __mmask8 (&largeK)[2],
                                 const __m512d (&V)[2], const __m512d (&us)[2], const __m512d (&a)[2],
                                 const __m512d (&b)[2], const __m512d (&kr)[2], const __m512d (&kk1)[2],
                                 const __m512d (&m)[2], const __m512 lia, __mmask8 (&accepted)[2]) {
  auto both = [](const __mmask8 (&x)[2]) { return static_cast<__mmask16>(x[0] | x[1] << 8); };
  // Beyond a mean of 2²² (4·10⁶) the bound, which grows with |k − μ| ~ √μ, would leave most
  // lanes undecided: those go straight to the test in doubles.
  const __m512 mf = toFloats(m[0], m[1]);
  __mmask16 usable = both(test) & _mm512_cmp_ps_mask(mf, set1f(0x1p22f), _CMP_LE_OQ);
  if (!usable) return 0;
  const __mmask16 large = both(largeK) & usable, small = both(smallK) & usable;
  const __m512 Vf = toFloats(V[0], V[1]), usf = toFloats(us[0], us[1]), af = toFloats(a[0], a[1]),
               bf = toFloats(b[0], b[1]), k1f = toFloats(kk1[0], kk1[1]);
  const __m512 us2 = _mm512_mul_ps(usf, usf);
  __m512 arg = _mm512_div_ps(_mm512_mul_ps(Vf, us2), _mm512_fmadd_ps(bf, us2, af));
  arg = _mm512_mask_mul_ps(arg, large, arg, _mm512_sqrt_ps(_mm512_mul_ps(set1f(6.28318531f), k1f)));
  usable &= _mm512_cmp_ps_mask(arg, set1f(0x1p-100f), _CMP_GE_OQ);
  const __m512 logArg = vlogF(arg);
  const __m512 lhs = _mm512_add_ps(logArg, lia);
  __m512 rhs = _mm512_setzero_ps();
  __m512 mag = _mm512_add_ps(_mm512_add_ps(_mm512_abs_ps(logArg), _mm512_abs_ps(lia)), set1f(1.0f));
  if (large & usable) {
    const __m512 d = toFloats(_mm512_sub_pd(kk1[0], m[0]), _mm512_sub_pd(kk1[1], m[1]));
    const __m512 x = _mm512_div_ps(d, mf);  // (k − μ)/μ
    const __m512 kL = _mm512_mul_ps(k1f, vlog1pF(x));
    const __m512 ik = _mm512_div_ps(set1f(1.0f), k1f), ik2 = _mm512_mul_ps(ik, ik);
    const __m512 delta = _mm512_mul_ps(
        ik, _mm512_sub_ps(set1f(1.0f / 12.0f),
                          _mm512_mul_ps(ik2, _mm512_fnmadd_ps(ik2, set1f(1.0f / 1260.0f), set1f(1.0f / 360.0f)))));
    rhs = _mm512_mask_blend_ps(large, rhs, _mm512_sub_ps(_mm512_sub_ps(d, kL), delta));
    mag = _mm512_mask_add_ps(mag, large, mag,
                             _mm512_add_ps(_mm512_add_ps(_mm512_abs_ps(d), _mm512_abs_ps(kL)), delta));
  }
  if (small & usable) {
    const __m512 kf = toFloats(kr[0], kr[1]);
    const __m512 klm = _mm512_mul_ps(kf, vlogF(mf));
    const __m512i idx = _mm512_cvttps_epi32(_mm512_maskz_mov_ps(small, kf));  // 0 … 9
    const __m512 lg = _mm512_permutexvar_ps(idx, _mm512_loadu_ps(logFactorialsF().data()));
    rhs = _mm512_mask_blend_ps(small, rhs, _mm512_sub_ps(_mm512_sub_ps(klm, mf), lg));
    mag = _mm512_mask_add_ps(mag, small, mag, _mm512_add_ps(_mm512_add_ps(_mm512_abs_ps(klm), mf), lg));
  }
  const __m512 diff = _mm512_sub_ps(lhs, rhs);
  const __mmask16 sure =
      usable & _mm512_cmp_ps_mask(_mm512_abs_ps(diff), _mm512_mul_ps(mag, set1f(0x1p-17f)), _CMP_GT_OQ);
  const __mmask16 acc = sure & _mm512_cmp_ps_mask(diff, _mm512_setzero_ps(), _CMP_LT_OQ);
  accepted[0] |= static_cast<__mmask8>(acc);
  accepted[1] |= static_cast<__mmask8>(acc >> 8);
  return sure;
}

// 8 lanes' 64-bit words from their 32-bit halves (the first word high, as Sampler::nextU64).
inline __m512i words64(const uint32_t* hi, const uint32_t* lo) {
  const __m512i H = _mm512_cvtepu32_epi64(_mm256_loadu_si256(reinterpret_cast<const __m256i*>(hi)));
  const __m512i L = _mm512_cvtepu32_epi64(_mm256_loadu_si256(reinterpret_cast<const __m256i*>(lo)));
  return _mm512_or_si512(_mm512_slli_epi64(H, 32), L);
}

}  // namespace
#endif

uint32_t poissonLanes(const double (&mu)[kPoissonLanes], const uint32_t (&b0)[4][kPoissonLanes],
                      const uint32_t (&b1)[4][kPoissonLanes], double (&k)[kPoissonLanes], int (&used)[kPoissonLanes],
                      uint32_t* deferred) {
#if CAMSIM_POISSON_LANES
  if (deferred) *deferred = 0u;
  static_assert(kPoissonLanesTrials == 2, "a trial per block: b0, then b1");
  const __m512d zero = _mm512_setzero_pd(), one = set1(1.0);
  // The two halves of the 16 lanes go through each step side by side: their chains of dependent
  // operations (the inversion's recurrence, the logs' series) overlap, and a loop whose length
  // depends on the draws ends once per group, not once per half. Every lane's arithmetic is
  // what it would be alone (masked operations leave the other lanes as they are).
  constexpr int H = kPoissonLanes / 8;
  __m512d m[H], kk[H];
  __m512i W01[H], W23[H], usedv[H];
  __mmask8 small[H], large[H], done[H];
  for (int h = 0; h < H; ++h) {
    const int o = 8 * h;
    m[h] = _mm512_loadu_pd(mu + o);
    W01[h] = words64(b0[0] + o, b0[1] + o);
    W23[h] = words64(b0[2] + o, b0[3] + o);
    const __mmask8 pos = _mm512_cmp_pd_mask(m[h], zero, _CMP_GT_OQ);
    small[h] = pos & _mm512_cmp_pd_mask(m[h], set1(kPoissonRejectionFrom), _CMP_LT_OQ);
    large[h] = _mm512_cmp_pd_mask(m[h], set1(kPoissonRejectionFrom), _CMP_GE_OQ) &
               _mm512_cmp_pd_mask(m[h], set1(kPoissonExactLimit), _CMP_LE_OQ);
    kk[h] = zero;
    usedv[h] = _mm512_setzero_si512();
    done[h] = static_cast<__mmask8>(~pos);  // a mean ≤ 0 or NaN: 0, from no words
  }
  if (small[0] | small[1]) {
    // The full-resolution uniform of its first two words (Sampler::nextOpenFine), where they
    // hold 53 bits below the leading one (leading zeros ≤ 11; else that lane falls back).
    __mmask8 fine[H], act[H];
    __m512d w[H], p[H], cdf[H], kf[H];
    for (int h = 0; h < H; ++h) {
      const __m512i lz = _mm512_lzcnt_epi64(W01[h]);
      fine[h] = small[h] & _mm512_cmple_epu64_mask(lz, _mm512_set1_epi64(11));
      const __m512i mant = _mm512_srli_epi64(_mm512_sllv_epi64(W01[h], lz), 11);
      const __m512d u = _mm512_scalef_pd(_mm512_cvtepu64_pd(mant),
                                         _mm512_cvtepi64_pd(_mm512_sub_epi64(_mm512_set1_epi64(-53), lz)));
      // The inversion of poissonVariate: k = 0 when u ≥ P(k ≥ 1), else the zero-truncated pmf.
      const __m512d x = _mm512_sub_pd(zero, m[h]);
      const __m512d e0 = vexp(x);
      const __mmask8 tiny = _mm512_cmp_pd_mask(m[h], set1(0.5), _CMP_LT_OQ);
      const __m512d oneMinus = _mm512_sub_pd(one, e0);  // (e^x − 1 only where a lane needs it)
      const __m512d tail = tiny ? _mm512_mask_blend_pd(tiny, oneMinus, _mm512_sub_pd(zero, vexpm1(x))) : oneMinus;
      const __mmask8 none = fine[h] & _mm512_cmp_pd_mask(u, tail, _CMP_GE_OQ);
      act[h] = fine[h] & static_cast<__mmask8>(~none);
      const __m512d invTail = _mm512_div_pd(one, tail);
      w[h] = _mm512_sub_pd(one, _mm512_mul_pd(u, invTail));
      p[h] = _mm512_mul_pd(_mm512_mul_pd(m[h], e0), invTail);
      cdf[h] = p[h];
      kf[h] = one;
    }
    const __mmask8 drawn[H] = {act[0], act[1]};  // the lanes with k ≥ 1
    // The pmf and cdf go on in every lane (a finished lane's are not read again): only the
    // count waits on each step's comparison, so the recurrence's chain is a multiply and an add
    // per step, not those and the comparison. Two steps per test of whether any lane goes on
    // (a lane that stopped at the first is not counted at the second: act only loses lanes).
    auto step = [&](int j) __attribute__((always_inline)) {
      for (int h = 0; h < H; ++h) act[h] &= _mm512_cmp_pd_mask(w[h], cdf[h], _CMP_GT_OQ);
      const __m512d r = set1(kReciprocals[j]);
      for (int h = 0; h < H; ++h) {
        kf[h] = _mm512_mask_add_pd(kf[h], act[h], kf[h], one);
        p[h] = _mm512_mul_pd(p[h], _mm512_mul_pd(m[h], r));
        cdf[h] = _mm512_add_pd(cdf[h], p[h]);
      }
    };
    for (int j = 2; j <= 200; j += 2) {  // k at most 200, as poissonVariate's
      step(j);
      if (!(act[0] | act[1]) || j == 200) break;
      step(j + 1);
    }
    for (int h = 0; h < H; ++h) {
      kk[h] = _mm512_mask_blend_pd(drawn[h], kk[h], kf[h]);
      usedv[h] = _mm512_mask_blend_epi64(fine[h], usedv[h], _mm512_set1_epi64(2));
      done[h] |= fine[h];
    }
  }
  if (large[0] | large[1]) {
    // PTRS (poissonVariate) trial by trial, each from four words: U and V from two 53-bit
    // uniforms, accepted by the squeeze or else by the test against the log pmf (as
    // poissonLogPmf computes it), rejected outright when
    // k < 0 or (us < 0.013 and V > us). One trial per block of the stream; a lane still
    // undecided after kPoissonLanesTrials is left to the scalar draw. A half without such lanes
    // goes through the steps too, all its lanes masked off.
    const __m512d scale = set1(0x1p-53);
    __m512d b[H], a[H], vr[H], invM[H], logInvAlpha[H];
    __mmask8 pending[H];
    for (int h = 0; h < H; ++h) {
      b[h] = _mm512_add_pd(set1(0.931), _mm512_mul_pd(set1(2.53), _mm512_sqrt_pd(m[h])));
      a[h] = _mm512_add_pd(set1(-0.059), _mm512_mul_pd(set1(0.02483), b[h]));
      vr[h] = _mm512_sub_pd(set1(0.9277), _mm512_div_pd(set1(3.6224), _mm512_sub_pd(b[h], set1(2.0))));
      invM[h] = logInvAlpha[h] = zero;
      pending[h] = large[h];
    }
    bool haveLogInvAlpha = false, haveLiaF = false;
    __m512 liaF = _mm512_setzero_ps();  // log(1/α) in single precision, once a trial needs it
    for (int t = 0; t < kPoissonLanesTrials && (pending[0] | pending[1]); ++t) {
      const auto& bt = t == 0 ? b0 : b1;
      __m512d U[H], V[H], us[H], kr[H];
      __mmask8 test[H], accepted[H];
      for (int h = 0; h < H; ++h) {
        const int o = 8 * h;
        const __m512i WU = t == 0 ? W01[h] : words64(bt[0] + o, bt[1] + o);
        const __m512i WV = t == 0 ? W23[h] : words64(bt[2] + o, bt[3] + o);
        U[h] = _mm512_sub_pd(_mm512_mul_pd(_mm512_cvtepu64_pd(_mm512_srli_epi64(WU, 11)), scale), set1(0.5));
        V[h] = _mm512_mul_pd(_mm512_cvtepu64_pd(_mm512_srli_epi64(WV, 11)), scale);
        us[h] = _mm512_sub_pd(set1(0.5), _mm512_abs_pd(U[h]));
        const __m512d tt = _mm512_add_pd(_mm512_div_pd(_mm512_add_pd(a[h], a[h]), us[h]), b[h]);
        kr[h] = _mm512_roundscale_pd(_mm512_add_pd(_mm512_add_pd(_mm512_mul_pd(tt, U[h]), m[h]), set1(0.43)),
                                     _MM_FROUND_TO_NEG_INF | _MM_FROUND_NO_EXC);
        const __mmask8 squeeze = pending[h] & _mm512_cmp_pd_mask(us[h], set1(0.07), _CMP_GE_OQ) &
                                 _mm512_cmp_pd_mask(V[h], vr[h], _CMP_LE_OQ);
        const __mmask8 reject =
            pending[h] & static_cast<__mmask8>(~squeeze) &
            (_mm512_cmp_pd_mask(kr[h], zero, _CMP_LT_OQ) |
             (_mm512_cmp_pd_mask(us[h], set1(0.013), _CMP_LT_OQ) & _mm512_cmp_pd_mask(V[h], us[h], _CMP_GT_OQ)));
        test[h] = pending[h] & static_cast<__mmask8>(~(squeeze | reject));
        accepted[h] = squeeze;
      }
      if (deferred) {  // the squeeze's lanes only: the rest are the caller's to gather
        for (int h = 0; h < H; ++h) {
          *deferred |= static_cast<uint32_t>(pending[h] & static_cast<__mmask8>(~accepted[h])) << (8 * h);
          test[h] = 0;
          pending[h] = 0;
        }
      }
      if (test[0] | test[1]) {
        // poissonVariate's test log V + log(1/α) − log(a/us² + b) ≤ poissonLogPmf(k, μ), its
        // logs gathered into one (the comparison is all that is kept, and it moves by a few
        // ulps of its terms): below k = 10 poissonLogPmf is −μ + k·log μ − lgamma(k + 1)
        // (lgamma from a table of its own values), from 10 on (k − μ) − k·log1p((k − μ)/μ) −
        // ½·log(2πk) − δ(k), whose ½·log(2πk) joins the left side as a factor √(2πk).
        __mmask8 smallK[H], largeK[H];
        __m512d kk1[H], lhs[H], rhs[H];
        for (int h = 0; h < H; ++h) {
          smallK[h] = test[h] & _mm512_cmp_pd_mask(kr[h], set1(10.0), _CMP_LT_OQ);
          largeK[h] = test[h] & static_cast<__mmask8>(~smallK[h]);
          kk1[h] = _mm512_mask_blend_pd(largeK[h], set1(10.0), kr[h]);  // else any k ≥ 10
        }
        // First the same test in single precision, all 16 lanes at once: where its two sides
        // differ by more than a bound on its error, the test in doubles decides the same way.
        if (!haveLiaF) liaF = logInvAlphaF(b), haveLiaF = true;
        const __mmask16 sure = ptrsTestInFloat(test, smallK, largeK, V, us, a, b, kr, kk1, m, liaF, accepted);
        for (int h = 0; h < H; ++h) {
          const __mmask8 s = static_cast<__mmask8>(sure >> (8 * h));
          test[h] &= static_cast<__mmask8>(~s);
          smallK[h] &= static_cast<__mmask8>(~s);
          largeK[h] &= static_cast<__mmask8>(~s);
        }
        if (test[0] | test[1]) {
        if (!haveLogInvAlpha) {  // 1/μ and log(1/α), once per group
          for (int h = 0; h < H; ++h) {
            invM[h] = _mm512_div_pd(one, m[h]);
            logInvAlpha[h] =
                vlog(_mm512_add_pd(set1(1.1239), _mm512_div_pd(set1(1.1328), _mm512_sub_pd(b[h], set1(3.4)))));
          }
          haveLogInvAlpha = true;
        }
        for (int h = 0; h < H; ++h) {
          const __m512d us2 = _mm512_mul_pd(us[h], us[h]);
          // V/(a/us² + b) = V·us²/(a + b·us²), times √(2πk) where k ≥ 10.
          __m512d arg = _mm512_div_pd(_mm512_mul_pd(V[h], us2), _mm512_fmadd_pd(b[h], us2, a[h]));
          arg = _mm512_mask_mul_pd(arg, largeK[h], arg, _mm512_sqrt_pd(_mm512_mul_pd(set1(6.283185307179586), kk1[h])));
          lhs[h] = _mm512_add_pd(vlog(arg), logInvAlpha[h]);
          rhs[h] = zero;
        }
        if (smallK[0] | smallK[1])
          for (int h = 0; h < H; ++h) {
            const __m512i ki = _mm512_cvttpd_epi64(_mm512_mask_blend_pd(smallK[h], zero, kr[h]));
            const __m512d lg = _mm512_mask_i64gather_pd(zero, smallK[h], ki, logFactorials().data(), 8);
            rhs[h] = _mm512_sub_pd(_mm512_fmadd_pd(kr[h], vlog(m[h]), _mm512_sub_pd(zero, m[h])), lg);
          }
        if (largeK[0] | largeK[1])
          for (int h = 0; h < H; ++h) {
            const __m512d d = _mm512_sub_pd(kk1[h], m[h]);
            const __m512d ik = _mm512_div_pd(one, kk1[h]), ik2 = _mm512_mul_pd(ik, ik);
            const __m512d delta = _mm512_mul_pd(
                ik, _mm512_sub_pd(set1(1.0 / 12.0),
                                  _mm512_mul_pd(ik2, _mm512_fnmadd_pd(ik2, set1(1.0 / 1260.0), set1(1.0 / 360.0)))));
            const __m512d big = _mm512_sub_pd(_mm512_fnmadd_pd(kk1[h], vlog1p(_mm512_mul_pd(d, invM[h])), d), delta);
            rhs[h] = _mm512_mask_blend_pd(largeK[h], rhs[h], big);
          }
        for (int h = 0; h < H; ++h) accepted[h] |= test[h] & _mm512_cmp_pd_mask(lhs[h], rhs[h], _CMP_LE_OQ);
        }
      }
      for (int h = 0; h < H; ++h) {
        kk[h] = _mm512_mask_blend_pd(accepted[h], kk[h], kr[h]);
        usedv[h] = _mm512_mask_blend_epi64(accepted[h], usedv[h], _mm512_set1_epi64(4 * (t + 1)));
        done[h] |= accepted[h];
        // On to the next trial: the rejected lanes and those the log test refused.
        pending[h] &= static_cast<__mmask8>(~accepted[h]);
      }
    }
  }
  uint32_t decided = 0;
  for (int h = 0; h < H; ++h) {
    const int o = 8 * h;
    _mm512_storeu_pd(k + o, kk[h]);
    _mm256_storeu_si256(reinterpret_cast<__m256i*>(used + o), _mm512_cvtepi64_epi32(usedv[h]));
    decided |= static_cast<uint32_t>(done[h]) << o;
  }
  return decided;
#else
  (void)mu, (void)b0, (void)b1, (void)k, (void)used;
  if (deferred) *deferred = 0u;
  return 0u;
#endif
}

uint32_t ptrsFloatTestLanes(const double* mu, const double* k, const double* U, const double* V, int n,
                            uint32_t* accept) {
#if CAMSIM_POISSON_LANES
  // As poissonLanes sets up its trial, for n lanes (the rest masked off).
  __mmask8 test[2], smallK[2], largeK[2], accepted[2] = {0, 0};
  __m512d m[2], kr[2], kk1[2], Uv[2], Vv[2], us[2], a[2], b[2];
  for (int h = 0; h < 2; ++h) {
    const int left = std::max(0, std::min(8, n - 8 * h));
    test[h] = static_cast<__mmask8>((1u << left) - 1u);
    m[h] = _mm512_mask_loadu_pd(set1(12.0), test[h], mu + 8 * h);
    kr[h] = _mm512_maskz_loadu_pd(test[h], k + 8 * h);
    Uv[h] = _mm512_maskz_loadu_pd(test[h], U + 8 * h);
    Vv[h] = _mm512_maskz_loadu_pd(test[h], V + 8 * h);
    us[h] = _mm512_sub_pd(set1(0.5), _mm512_abs_pd(Uv[h]));
    b[h] = _mm512_add_pd(set1(0.931), _mm512_mul_pd(set1(2.53), _mm512_sqrt_pd(m[h])));
    a[h] = _mm512_add_pd(set1(-0.059), _mm512_mul_pd(set1(0.02483), b[h]));
    smallK[h] = test[h] & _mm512_cmp_pd_mask(kr[h], set1(10.0), _CMP_LT_OQ);
    largeK[h] = test[h] & static_cast<__mmask8>(~smallK[h]);
    kk1[h] = _mm512_mask_blend_pd(largeK[h], set1(10.0), kr[h]);
  }
  const __mmask16 sure = ptrsTestInFloat(test, smallK, largeK, Vv, us, a, b, kr, kk1, m, logInvAlphaF(b), accepted);
  *accept = static_cast<uint32_t>(accepted[0]) | static_cast<uint32_t>(accepted[1]) << 8;
  return sure;
#else
  (void)mu, (void)k, (void)U, (void)V, (void)n;
  *accept = 0u;
  return 0u;
#endif
}

namespace {
// n values through the vector function in chunks of 8 lanes (the last one masked), or the scalar one.
template <class Vector, class Scalar>
void inLanes(const double* x, double* out, int n, Vector vector, Scalar scalar) {
#if CAMSIM_POISSON_LANES
  (void)scalar;
  for (int i = 0; i < n; i += 8) {
    const __mmask8 m = n - i >= 8 ? 0xFF : static_cast<__mmask8>((1u << (n - i)) - 1u);
    _mm512_mask_storeu_pd(out + i, m, vector(_mm512_maskz_loadu_pd(m, x + i)));
  }
#else
  (void)vector;
  for (int i = 0; i < n; ++i) out[i] = scalar(x[i]);
#endif
}
}  // namespace

#if CAMSIM_POISSON_LANES
void expLanes(const double* x, double* out, int n) {
  inLanes(x, out, n, [](__m512d v) { return vexp(v); }, [](double v) { return std::exp(v); });
}
void expm1Lanes(const double* x, double* out, int n) {
  inLanes(x, out, n, [](__m512d v) { return vexpm1(v); }, [](double v) { return std::expm1(v); });
}
void logLanes(const double* x, double* out, int n) {
  inLanes(x, out, n, [](__m512d v) { return vlog(v); }, [](double v) { return std::log(v); });
}
void log1pLanes(const double* x, double* out, int n) {
  inLanes(x, out, n, [](__m512d v) { return vlog1p(v); }, [](double v) { return std::log1p(v); });
}
#else
void expLanes(const double* x, double* out, int n) {
  inLanes(x, out, n, 0, [](double v) { return std::exp(v); });
}
void expm1Lanes(const double* x, double* out, int n) {
  inLanes(x, out, n, 0, [](double v) { return std::expm1(v); });
}
void logLanes(const double* x, double* out, int n) {
  inLanes(x, out, n, 0, [](double v) { return std::log(v); });
}
void log1pLanes(const double* x, double* out, int n) {
  inLanes(x, out, n, 0, [](double v) { return std::log1p(v); });
}
#endif

}  // namespace camsim
