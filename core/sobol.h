// Owen-scrambled Sobol points by hashing (Burley 2020, "Practical Hash-based Owen Scrambling",
// JCGT 9(4)): the first two Sobol dimensions, an index shuffled by a nested uniform scramble
// and each coordinate Owen-scrambled by a Laine–Karras-style hash. Every 2D draw of a path
// ("padding") takes its own seeds, so each pair of dimensions is a (0,2)-sequence per pixel and
// pairs are independent of one another.
#pragma once

#include <cstdint>

namespace camsim::sobol {

/// The bits of x in reverse order.
inline uint32_t reverseBits(uint32_t x) {
  x = __builtin_bswap32(x);
  x = ((x & 0x0F0F0F0Fu) << 4) | ((x >> 4) & 0x0F0F0F0Fu);
  x = ((x & 0x33333333u) << 2) | ((x >> 2) & 0x33333333u);
  x = ((x & 0x55555555u) << 1) | ((x >> 1) & 0x55555555u);
  return x;
}

/// \brief A hash whose output bit k depends only on input bits 0…k (products by even numbers,
/// an addition and a product by an odd number carry upward only): on bit-reversed values that
/// is a scramble of each binary digit depending on the digits before it, Owen's nested
/// uniform scramble. Constants: Burley 2020, §4 (after Vegdahl's tuning of Laine & Karras 2011).
inline uint32_t laineKarras(uint32_t x, uint32_t seed) {
  x ^= x * 0x3d20adeau;
  x += seed;
  x *= (seed >> 16) | 1u;
  x ^= x * 0x05526c56u;
  x ^= x * 0x53a22864u;
  return x;
}

/// Owen scramble (base 2) of a 32-bit fixed-point value in [0, 1).
inline uint32_t owenScramble(uint32_t v, uint32_t seed) { return reverseBits(laineKarras(reverseBits(v), seed)); }

/// Sobol dimension 0: the van der Corput sequence (the index's bits mirrored).
inline uint32_t dimension0(uint32_t i) { return reverseBits(i); }

/// \brief Sobol dimension 1 with its bits mirrored. Its generator matrix is Pascal's triangle
/// mod 2 (primitive polynomial x + 1, m₁ = 1: direction numbers v₁ = ½, vₖ = vₖ₋₁ ⊕ vₖ₋₁/2, Bratley
/// & Fox 1988), so by Lucas's theorem fraction digit j + 1 is the XOR of the index bits k whose
/// binary digits contain j's: a superset transform over the five digits of the bit position,
/// five shifted XORs, without a loop over the index's bits.
inline uint32_t dimension1Reversed(uint32_t i) {
  i ^= (i >> 1) & 0x55555555u;
  i ^= (i >> 2) & 0x33333333u;
  i ^= (i >> 4) & 0x0F0F0F0Fu;
  i ^= (i >> 8) & 0x00FF00FFu;
  i ^= (i >> 16) & 0x0000FFFFu;
  return i;
}
/// Sobol dimension 1 (0.32 fixed point).
inline uint32_t dimension1(uint32_t i) { return reverseBits(dimension1Reversed(i)); }

/// SplitMix64's finaliser (Steele, Lea & Flood 2014): 64 well-mixed bits from any 64.
inline uint64_t mix64(uint64_t z) {
  z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ull;
  z = (z ^ (z >> 27)) * 0x94d049bb133111ebull;
  return z ^ (z >> 31);
}

/// \brief Point `index` of the scrambled 2D sequence keyed by `key` (64 random bits): the
/// index shuffled by a nested scramble (aligned blocks of 2^m indices map to aligned blocks, so
/// every power-of-two prefix stays a (0,m,2)-net), then each coordinate Owen-scrambled.
inline void point2D(uint32_t index, uint64_t key, uint32_t& x, uint32_t& y) {
  const uint64_t k2 = mix64(key);
  // owenScramble(dimension0(i), s) = reverseBits(laineKarras(i, s)), and the mirrored dimension 1
  // needs no mirroring before its scramble: four bit reversals in all.
  const uint32_t i = owenScramble(index, static_cast<uint32_t>(key));
  x = reverseBits(laineKarras(i, static_cast<uint32_t>(key >> 32)));
  y = reverseBits(laineKarras(dimension1Reversed(i), static_cast<uint32_t>(k2)));
}

/// Point `index` of the scrambled 1D sequence (van der Corput) keyed by `key`.
inline uint32_t point1D(uint32_t index, uint64_t key) {
  return reverseBits(laineKarras(owenScramble(index, static_cast<uint32_t>(key)), static_cast<uint32_t>(key >> 32)));
}

}  // namespace camsim::sobol
