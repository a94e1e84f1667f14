// Counter-based random numbers keyed by seed, pixel, sample and dimension, so a frame is
// identical for any thread count or tile order: Random123's Philox 4x32-10, and for the
// renderer's pixel, lens, light, BSDF and roulette draws Owen-scrambled Sobol points
// (core/sobol.h).
#pragma once

#include <Random123/philox.h>
#if defined(__AVX2__)
#include <immintrin.h>
#endif

#include <bit>
#include <cmath>
#include <cstdint>
#include <glm/vec2.hpp>

#include "core/sobol.h"

namespace camsim {

/// \brief Philox4x32-10 (Salmon et al. 2011, the generator of Random123) for N counters at once
/// with a shared key. Bit-identical to r123::Philox4x32 (a test checks it). ctr[w][lane] in,
/// out[w][lane] out. With AVX-512, 16 lanes run in vector registers, with AVX2 8; otherwise lane by lane.
#if defined(__GNUC__) && !defined(__clang__)
#pragma GCC diagnostic push
// GCC 12 flags the _mm512_undefined_* inside its own AVX-512 intrinsics (a false positive).
#pragma GCC diagnostic ignored "-Wmaybe-uninitialized"
#pragma GCC diagnostic ignored "-Wuninitialized"
#endif
template <int N>
inline void philox4x32x10Lanes(const uint32_t (&ctr)[4][N], uint32_t key0, uint32_t key1,
                               uint32_t (&out)[4][N]) {
  constexpr uint32_t kM0 = 0xD2511F53u, kM1 = 0xCD9E8D57u;
  constexpr uint32_t kW0 = 0x9E3779B9u, kW1 = 0xBB67AE85u;
#if defined(__AVX512F__)
  if constexpr (N % 16 == 0) {
   // 16 lanes as two registers of 8 per word, each word in the low half of a 64-bit lane: a
   // 32 × 32-bit product is then one multiply, its high word one shift, and its low word the
   // product itself (what lies above the low half is never read: the multiplies take only
   // their operands' low halves, and the words are narrowed at the end).
   for (int g = 0; g < N; g += 16) {
    __m512i c[4][2];
    for (int w = 0; w < 4; ++w)
      for (int h = 0; h < 2; ++h)
        c[w][h] = _mm512_cvtepu32_epi64(_mm256_loadu_si256(reinterpret_cast<const __m256i*>(ctr[w] + g + 8 * h)));
    uint32_t k0 = key0, k1 = key1;
    const __m512i m0 = _mm512_set1_epi64(kM0), m1 = _mm512_set1_epi64(kM1);
    for (int r = 0; r < 10; ++r) {
      const __m512i key0v = _mm512_set1_epi32(static_cast<int>(k0)), key1v = _mm512_set1_epi32(static_cast<int>(k1));
      for (int h = 0; h < 2; ++h) {
        const __m512i p0 = _mm512_mul_epu32(c[0][h], m0), p1 = _mm512_mul_epu32(c[2][h], m1);
        // hi1 ^ c1 ^ key0 and hi0 ^ c3 ^ key1 (0x96: the three-way exclusive or)
        c[0][h] = _mm512_ternarylogic_epi32(_mm512_srli_epi64(p1, 32), c[1][h], key0v, 0x96);
        c[2][h] = _mm512_ternarylogic_epi32(_mm512_srli_epi64(p0, 32), c[3][h], key1v, 0x96);
        c[1][h] = p1;
        c[3][h] = p0;
      }
      k0 += kW0;
      k1 += kW1;
    }
    for (int w = 0; w < 4; ++w)
      for (int h = 0; h < 2; ++h)
        _mm256_storeu_si256(reinterpret_cast<__m256i*>(out[w] + g + 8 * h), _mm512_cvtepi64_epi32(c[w][h]));
   }
   return;
  }
#endif
#if defined(__AVX2__)
  if constexpr (N % 8 == 0) {
   for (int g = 0; g < N; g += 8) {
    __m256i c0 = _mm256_loadu_si256(reinterpret_cast<const __m256i*>(ctr[0] + g));
    __m256i c1 = _mm256_loadu_si256(reinterpret_cast<const __m256i*>(ctr[1] + g));
    __m256i c2 = _mm256_loadu_si256(reinterpret_cast<const __m256i*>(ctr[2] + g));
    __m256i c3 = _mm256_loadu_si256(reinterpret_cast<const __m256i*>(ctr[3] + g));
    uint32_t k0 = key0, k1 = key1;
    const __m256i m0 = _mm256_set1_epi64x(kM0), m1 = _mm256_set1_epi64x(kM1);
    // 32×32→64 products of all 8 lanes: even lanes directly, odd lanes shifted down.
    auto mulhilo = [](__m256i a, __m256i m, __m256i& hi, __m256i& lo) {
      const __m256i even = _mm256_mul_epu32(a, m);
      const __m256i odd = _mm256_mul_epu32(_mm256_srli_epi64(a, 32), m);
      lo = _mm256_blend_epi32(even, _mm256_slli_epi64(odd, 32), 0xAA);
      hi = _mm256_blend_epi32(_mm256_srli_epi64(even, 32), odd, 0xAA);
    };
    for (int r = 0; r < 10; ++r) {
      __m256i hi0, lo0, hi1, lo1;
      mulhilo(c0, m0, hi0, lo0);
      mulhilo(c2, m1, hi1, lo1);
      const __m256i key0 = _mm256_set1_epi32(static_cast<int>(k0));
      const __m256i key1 = _mm256_set1_epi32(static_cast<int>(k1));
      c0 = _mm256_xor_si256(_mm256_xor_si256(hi1, c1), key0);
      c1 = lo1;
      c2 = _mm256_xor_si256(_mm256_xor_si256(hi0, c3), key1);
      c3 = lo0;
      k0 += kW0;
      k1 += kW1;
    }
    _mm256_storeu_si256(reinterpret_cast<__m256i*>(out[0] + g), c0);
    _mm256_storeu_si256(reinterpret_cast<__m256i*>(out[1] + g), c1);
    _mm256_storeu_si256(reinterpret_cast<__m256i*>(out[2] + g), c2);
    _mm256_storeu_si256(reinterpret_cast<__m256i*>(out[3] + g), c3);
   }
   return;
  }
#endif
  for (int l = 0; l < N; ++l) {
    uint32_t c0 = ctr[0][l], c1 = ctr[1][l], c2 = ctr[2][l], c3 = ctr[3][l];
    uint32_t a = key0, b = key1;
    for (int r = 0; r < 10; ++r) {
      const uint64_t p0 = static_cast<uint64_t>(kM0) * c0, p1 = static_cast<uint64_t>(kM1) * c2;
      const uint32_t n0 = static_cast<uint32_t>(p1 >> 32) ^ c1 ^ a;
      const uint32_t n2 = static_cast<uint32_t>(p0 >> 32) ^ c3 ^ b;
      c1 = static_cast<uint32_t>(p1);
      c3 = static_cast<uint32_t>(p0);
      c0 = n0;
      c2 = n2;
      a += kW0;
      b += kW1;
    }
    out[0][l] = c0;
    out[1][l] = c1;
    out[2][l] = c2;
    out[3][l] = c3;
  }
}
#if defined(__GNUC__) && !defined(__clang__)
#pragma GCC diagnostic pop
#endif

/// \brief Draws made of 32-bit words, for any stream D with nextU32(): Sampler and
/// PrefetchedStream draw them the same way from the same words.
template <class D>
class WordDraws {
 public:
  /// 64 random bits (two words).
  uint64_t nextU64() {
    const uint64_t hi = self().nextU32();
    return hi << 32 | self().nextU32();
  }
  /// Uniform in [0, 1) on the grid of 2⁻⁵³ (two words): every double of that grid is equally likely.
  double next53() { return static_cast<double>(nextU64() >> 11) * 0x1p-53; }
  /// \brief Uniform in (0, 1) with a double's full resolution at every magnitude. The octave
  /// [2^-(j+1), 2^-j) is chosen with probability 2^-(j+1), from the leading zeros of a random bit
  /// string, and the 52 bits below its leading one are random; so P(u < q) = q to a relative
  /// 2⁻⁵² for every q ≥ 2⁻⁹⁶⁰, where a 32-bit uniform resolves nothing below 2⁻³². Takes two
  /// words, four when the first 12 bits are zero (probability 2⁻¹²).
  double nextOpenFine() {
    uint64_t w = nextU64();
    int octaves = 0;
    while (w == 0 && octaves < 896) {  // probability 2⁻⁶⁴ each
      octaves += 64;
      w = nextU64();
    }
    if (w == 0) return 0x1p-1000;
    const int lz = std::countl_zero(w);
    uint64_t m = w << lz;                        // leading one at bit 63
    if (lz > 11) m |= nextU64() >> (64 - lz);    // refill the bits below the 53 kept
    // × 2^−(53 + lz + octaves), an exponent ≤ 1012 whose power of two is a normal double: built
    // from its bits (what ldexp gives, without its call).
    const double scale = std::bit_cast<double>(static_cast<uint64_t>(1023 - (53 + lz + octaves)) << 52);
    return static_cast<double>(m >> 11) * scale;
  }

 private:
  D& self() { return static_cast<D&>(*this); }
};

/// \brief The random stream of one pixel sample. Each call consumes the next dimension.
/// Independent (Philox) by default; Sampler::sobol makes next1D and next2D low-discrepancy.
class Sampler : public WordDraws<Sampler> {
 public:
  /// \brief next1D and next2D from Owen-scrambled Sobol points: sample `sample` of a pixel's
  /// sequence, each call a new dimension (1D, or a 2D pair) with its own scramble keyed by
  /// (seed, pixel, stream, replicate, dimension), from dimension `firstDimension` on.
  /// Samples alternate between two independent replicates (even and odd sample indices, each
  /// its own scrambled sequence of index sample/2): the difference of their means is an
  /// unbiased measure of the error, which stratification hides from the sample variance.
  /// The other draws (nextU32 …) stay Philox.
  static Sampler sobol(uint64_t seed, uint64_t pixel, uint32_t sample, uint32_t stream, uint32_t firstDimension) {
    return sobolFromKey(seed, pixel, sample, sobolKey(seed, pixel, sample, stream), firstDimension);
  }
  /// The same, given sobolKey(seed, pixel, sample, stream).
  static Sampler sobolFromKey(uint64_t seed, uint64_t pixel, uint32_t sample, uint64_t key, uint32_t firstDimension) {
    Sampler s(seed, pixel, sample);
    s.sobolKey_ = key;
    s.sobolIndex_ = sample >> 1;
    s.dimension_ = firstDimension;
    s.isSobol_ = true;
    return s;
  }
  /// The key of a sample's replicate sequence.
  static uint64_t sobolKey(uint64_t seed, uint64_t pixel, uint32_t sample, uint32_t stream) {
    return sobol::mix64(seed ^ sobol::mix64(pixel ^ sobol::mix64((static_cast<uint64_t>(stream) << 1 | (sample & 1u)) +
                                                                 0x5DEECE66Dull)));
  }
  /// Dimension `dim` of that sequence's point for `sample` (no state): the camera's samples.
  static glm::dvec2 sobol2D(uint64_t key, uint32_t sample, uint32_t dim) {
    uint32_t x, y;
    sobol::point2D(sample >> 1, dimensionKey(key, dim + 1), x, y);
    return {x * 0x1p-32, y * 0x1p-32};
  }
  static double sobol1D(uint64_t key, uint32_t sample, uint32_t dim) {
    return sobol::point1D(sample >> 1, dimensionKey(key, dim + 1)) * 0x1p-32;
  }
  Sampler(uint64_t seed, uint64_t pixel, uint32_t sample) {
    key_ = {{static_cast<uint32_t>(seed), static_cast<uint32_t>(seed >> 32)}};
    ctr_ = {{static_cast<uint32_t>(pixel), static_cast<uint32_t>(pixel >> 32), sample, 0u}};
  }
  /// The same stream, given its first block (as philox4x32x10Lanes computed it for counter
  /// {pixel, sample, 0}): saves one Philox evaluation per camera ray.
  Sampler(uint64_t seed, uint64_t pixel, uint32_t sample, const uint32_t (&firstBlock)[4])
      : Sampler(seed, pixel, sample) {
    block_ = {{firstBlock[0], firstBlock[1], firstBlock[2], firstBlock[3]}};
    ctr_[3] = 1u;
    used_ = 0;
  }

  /// Uniform in [0, 1).
  double next1D() {
    if (isSobol_) return sobol::point1D(sobolIndex_, dimensionKey(sobolKey_, ++dimension_)) * 0x1p-32;
    if (used_ == 4) refill();
    return static_cast<double>(block_[used_++]) * 0x1p-32;
  }
  glm::dvec2 next2D() {
    if (isSobol_) {
      uint32_t x, y;
      sobol::point2D(sobolIndex_, dimensionKey(sobolKey_, ++dimension_), x, y);
      return {x * 0x1p-32, y * 0x1p-32};
    }
    const double a = next1D();
    return {a, next1D()};
  }
  uint32_t nextU32() {
    if (used_ == 4) refill();
    return block_[used_++];
  }
 private:
  static uint64_t dimensionKey(uint64_t key, uint32_t dim) { return sobol::mix64(key + 0x9E3779B97F4A7C15ull * dim); }
  void refill() {
    block_ = philox_(ctr_, key_);
    ++ctr_[3];
    used_ = 0;
  }
  r123::Philox4x32 philox_;
  r123::Philox4x32::key_type key_;
  r123::Philox4x32::ctr_type ctr_;
  r123::Philox4x32::ctr_type block_{};
  int used_ = 4;
  bool isSobol_ = false;
  uint32_t sobolIndex_ = 0, dimension_ = 0;
  uint64_t sobolKey_ = 0;
};

/// \brief The stream of Sampler(seed, pixel, sample) with its first two blocks given, as
/// philox4x32x10Lanes computes them for many pixels at once (counters {pixel, sample, 0} and
/// {pixel, sample, 1}); later words come from Philox as Sampler draws them. The same words in
/// the same order: nextU32, nextU64, next53 and nextOpenFine equal Sampler's.
class PrefetchedStream : public WordDraws<PrefetchedStream> {
 public:
  /// Lane `lane` of the two blocks b0 and b1 (word w of lane l at b[w][l]).
  template <int N>
  PrefetchedStream(uint64_t seed, uint64_t pixel, uint32_t sample, const uint32_t (&b0)[4][N],
                   const uint32_t (&b1)[4][N], int lane)
      : sample_(sample), seed_(seed), pixel_(pixel) {
    for (int w = 0; w < 4; ++w) {
      words_[w] = b0[w][lane];
      words_[4 + w] = b1[w][lane];
    }
  }
  /// Lane `lane` of block b0 alone: the next block is computed when the stream gets to it.
  template <int N>
  PrefetchedStream(uint64_t seed, uint64_t pixel, uint32_t sample, const uint32_t (&b0)[4][N], int lane)
      : used_(4), shift_(4), sample_(sample), nextBlock_(1), seed_(seed), pixel_(pixel) {
    for (int w = 0; w < 4; ++w) words_[4 + w] = b0[w][lane];
  }
  uint32_t nextU32() {
    if (used_ == 8) refill();
    return words_[used_++];
  }
  /// Uniform in [0, 1) from one word, as Sampler::next1D draws it without Sobol points.
  double next1D() { return static_cast<double>(nextU32()) * 0x1p-32; }
  /// Passes over the first n words (drawn elsewhere from the same stream); past the given
  /// blocks, the one holding word n is computed.
  void skip(int n) {
    if (n + shift_ <= 8) {
      used_ = n + shift_;
      return;
    }
    nextBlock_ = static_cast<uint32_t>(n / 4);
    refill();
    used_ = 4 + n % 4;
  }

 private:
  // Past the two given blocks: the next block by Philox into the second half.
  void refill() {
    const r123::Philox4x32::ctr_type ctr = {{static_cast<uint32_t>(pixel_), static_cast<uint32_t>(pixel_ >> 32),
                                             sample_, nextBlock_++}};
    const r123::Philox4x32::key_type key = {{static_cast<uint32_t>(seed_), static_cast<uint32_t>(seed_ >> 32)}};
    const r123::Philox4x32::ctr_type b = r123::Philox4x32()(ctr, key);
    for (int w = 0; w < 4; ++w) words_[4 + w] = b[w];
    used_ = 4;
  }
  uint32_t words_[8];
  int used_ = 0;
  int shift_ = 0;  // where word 0 sits in words_: 0 (two blocks given) or 4 (one)
  uint32_t sample_, nextBlock_ = 2;
  uint64_t seed_, pixel_;
};

}  // namespace camsim
