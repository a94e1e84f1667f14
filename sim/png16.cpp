#include "sim/png16.h"

#include <zlib.h>

#include <algorithm>
#include <cstdlib>
#include <cstring>
#include <functional>
#include <queue>
#include <utility>
#include <vector>

namespace camsim {

namespace {

void putBigEndian32(std::string& out, uint32_t v) {
  for (int s = 24; s >= 0; s -= 8) out += static_cast<char>(static_cast<uint8_t>(v >> s));
}

// Appends the chunk of `type` around data[0..n) without copying the data for its CRC.
void appendChunk(std::string& out, const char* type, const char* data, size_t n) {
  putBigEndian32(out, static_cast<uint32_t>(n));
  out.append(type, 4);
  out.append(data, n);
  uLong crc = crc32(0L, reinterpret_cast<const Bytef*>(type), 4);
  for (size_t done = 0; done < n;) {  // crc32 takes a uInt length
    const size_t step = std::min<size_t>(n - done, size_t{1} << 30);
    crc = crc32(crc, reinterpret_cast<const Bytef*>(data + done), static_cast<uInt>(step));
    done += step;
  }
  putBigEndian32(out, static_cast<uint32_t>(crc));
}

// Huffman code lengths for the symbols of freq[0..n) that occur, none longer than maxLen:
// Huffman's construction (ties by order, so the result is deterministic); while the longest
// code is too long, every frequency is halved (an occurring symbol's kept at least 1) and the
// code made again. Equal frequencies give a balanced code, so this ends.
void huffmanLengths(const uint32_t* freq, int n, int maxLen, uint8_t* len) {
  std::vector<uint64_t> f(freq, freq + n);
  std::vector<int> used;
  for (int i = 0; i < n; ++i)
    if (f[i]) used.push_back(i);
  for (;;) {
    std::fill(len, len + n, uint8_t{0});
    if (used.size() == 1) {
      len[used[0]] = 1;
      return;
    }
    using Item = std::pair<uint64_t, int>;
    std::priority_queue<Item, std::vector<Item>, std::greater<>> q;
    std::vector<int> parent(2 * used.size(), -1);
    for (size_t k = 0; k < used.size(); ++k) q.push({f[static_cast<size_t>(used[k])], static_cast<int>(k)});
    int next = static_cast<int>(used.size());
    while (q.size() > 1) {
      const Item a = q.top();
      q.pop();
      const Item b = q.top();
      q.pop();
      parent[static_cast<size_t>(a.second)] = parent[static_cast<size_t>(b.second)] = next;
      q.push({a.first + b.first, next++});
    }
    int longest = 0;
    for (size_t k = 0; k < used.size(); ++k) {
      int d = 0;
      for (int p = static_cast<int>(k); parent[static_cast<size_t>(p)] >= 0; p = parent[static_cast<size_t>(p)]) ++d;
      len[used[k]] = static_cast<uint8_t>(d);
      longest = std::max(longest, d);
    }
    if (longest <= maxLen) return;
    for (int i : used) f[static_cast<size_t>(i)] = (f[static_cast<size_t>(i)] >> 1) | 1u;
  }
}

// The canonical codes of the lengths (RFC 1951 §3.2.2), bit-reversed: deflate sends a Huffman
// code from its first bit, and the bit writer fills from the low end.
void canonicalCodes(const uint8_t* len, int n, uint16_t* code) {
  int count[16] = {};
  for (int i = 0; i < n; ++i) ++count[len[i]];
  count[0] = 0;
  int next[16] = {};
  for (int bits = 1, c = 0; bits < 16; ++bits) {
    c = (c + count[bits - 1]) << 1;
    next[bits] = c;
  }
  for (int i = 0; i < n; ++i) {
    code[i] = 0;
    if (!len[i]) continue;
    const int c = next[len[i]]++;
    int r = 0;
    for (int b = 0; b < len[i]; ++b) r |= ((c >> b) & 1) << (len[i] - 1 - b);
    code[i] = static_cast<uint16_t>(r);
  }
}

// Bits from the low end of each byte up (RFC 1951 §3.1.1).
struct BitWriter {
  uint8_t* p;
  uint64_t acc = 0;
  int n = 0;
  void put(uint32_t v, int len) {
    acc |= static_cast<uint64_t>(v) << n;
    n += len;
    if (n >= 32) {
      const uint32_t w = static_cast<uint32_t>(acc);
      p[0] = static_cast<uint8_t>(w), p[1] = static_cast<uint8_t>(w >> 8), p[2] = static_cast<uint8_t>(w >> 16),
      p[3] = static_cast<uint8_t>(w >> 24);
      p += 4;
      acc >>= 32;
      n -= 32;
    }
  }
  void flush() {
    for (; n > 0; n -= 8, acc >>= 8) *p++ = static_cast<uint8_t>(acc);
    n = 0;
  }
};

// Deflate's length codes 257-285 (RFC 1951 §3.2.5): each one's first length and extra bits.
constexpr int kLengthBase[29] = {3,  4,  5,  6,  7,  8,  9,  10, 11,  13,  15,  17,  19,  23, 27,
                                 31, 35, 43, 51, 59, 67, 83, 99, 115, 131, 163, 195, 227, 258};
constexpr int kLengthExtra[29] = {0, 0, 0, 0, 0, 0, 0, 0, 1, 1, 1, 1, 2, 2, 2, 2, 3, 3, 3, 3, 4, 4, 4, 4, 5, 5, 5, 5, 0};
constexpr int kMaxRun = 258, kMinRun = 3;

int lengthCode(int length) {  // the index into kLengthBase of a match of `length` (3-258)
  int k = 28;
  while (kLengthBase[k] > length) --k;
  return k;
}

// A block's tokens: a run of kMinRun or more bytes equal to the byte before (a match at distance
// 1: a saturated or flat stretch, which the filters turn into repeats), else a literal.
template <class Literal, class Run>
void forEachToken(const uint8_t* data, size_t begin, size_t end, Literal&& literal, Run&& run) {
  for (size_t i = begin; i < end;) {
    if (i > 0 && data[i] == data[i - 1]) {
      size_t n = 1;
      while (i + n < end && n < static_cast<size_t>(kMaxRun) && data[i + n] == data[i - 1]) ++n;
      if (n >= static_cast<size_t>(kMinRun)) {
        run(static_cast<int>(n));
        i += n;
        continue;
      }
    }
    literal(data[i++]);
  }
}

// One deflate block: its codes and its size in bits.
struct Block {
  size_t begin = 0, end = 0;
  int hlit = 257;         // literal/length codes sent
  uint8_t len[286] = {};  // literals 0-255, end of block 256, lengths 257-285
  uint16_t code[286] = {};
  uint8_t clen[19] = {};  // the code-length code
  uint16_t ccode[19] = {};
  int hclen = 4;
  uint64_t bits = 0;
};

constexpr int kCodeLengthOrder[19] = {16, 17, 18, 0, 8, 7, 9, 6, 10, 5, 11, 4, 12, 3, 13, 2, 14, 1, 15};

void planBlock(const uint8_t* data, Block& b) {
  uint32_t freq[286] = {};
  uint64_t extraBits = 0;
  forEachToken(data, b.begin, b.end, [&](uint8_t v) { ++freq[v]; },
               [&](int n) {
                 const int k = lengthCode(n);
                 ++freq[257 + k];
                 extraBits += static_cast<uint64_t>(kLengthExtra[k]) + 1;  // and the one-bit distance code
               });
  freq[256] = 1;
  huffmanLengths(freq, 286, 15, b.len);
  canonicalCodes(b.len, 286, b.code);
  b.hlit = 257;
  for (int v = 257; v < 286; ++v)
    if (b.len[v]) b.hlit = v + 1;
  // The code lengths sent: hlit of the literal/length code, then the distance code's one.
  uint32_t cfreq[19] = {};
  for (int i = 0; i < b.hlit; ++i) ++cfreq[b.len[i]];
  ++cfreq[1];
  huffmanLengths(cfreq, 19, 7, b.clen);
  canonicalCodes(b.clen, 19, b.ccode);
  b.hclen = 4;
  for (int i = 0; i < 19; ++i)
    if (b.clen[kCodeLengthOrder[i]]) b.hclen = std::max(b.hclen, i + 1);
  b.bits = 3 + 5 + 5 + 4 + 3 * static_cast<uint64_t>(b.hclen) + extraBits;
  for (int v = 0; v < 19; ++v) b.bits += static_cast<uint64_t>(cfreq[v]) * b.clen[v];
  for (int v = 0; v < 286; ++v) b.bits += static_cast<uint64_t>(freq[v]) * b.len[v];
}

void emitBlock(const uint8_t* data, const Block& b, bool last, BitWriter& w) {
  w.put(last ? 1u : 0u, 1);
  w.put(2u, 2);  // dynamic Huffman codes
  w.put(static_cast<uint32_t>(b.hlit - 257), 5);
  w.put(0u, 5);  // one distance code: distance 1, one bit (RFC 1951 §3.2.7)
  w.put(static_cast<uint32_t>(b.hclen - 4), 4);
  for (int i = 0; i < b.hclen; ++i) w.put(b.clen[kCodeLengthOrder[i]], 3);
  for (int i = 0; i < b.hlit; ++i) w.put(b.ccode[b.len[i]], b.clen[b.len[i]]);
  w.put(b.ccode[1], b.clen[1]);
  forEachToken(data, b.begin, b.end, [&](uint8_t v) { w.put(b.code[v], b.len[v]); },
               [&](int n) {
                 const int k = lengthCode(n);
                 w.put(b.code[257 + k], b.len[257 + k]);
                 w.put(static_cast<uint32_t>(n - kLengthBase[k]), kLengthExtra[k]);
                 w.put(0u, 1);  // distance code 0: distance 1
               });
  w.put(b.code[256], b.len[256]);
}

}  // namespace

std::string pngChunk(const std::string& type, const std::string& data) {
  std::string c;
  appendChunk(c, type.data(), data.data(), data.size());
  return c;
}

std::string png16Literal(const uint16_t* px, int width, int height, const std::string& chunks, double minShare) {
  const size_t rowBytes = 2 * static_cast<size_t>(width), H = static_cast<size_t>(height);
  const size_t N = H * (rowBytes + 1);
  // Filtered rows (ISO/IEC 15948 §9): each row the filter whose bytes, read as signed, have the
  // smallest sum of magnitudes (the standard's heuristic), of none, sub and up.
  std::vector<uint8_t> data(N), prev(rowBytes, 0), cur(rowBytes), cand[3];  // cand[0] unused: none is cur
  for (auto& c : cand) c.resize(rowBytes);
  for (size_t y = 0; y < H; ++y) {
    const uint16_t* row = px + y * static_cast<size_t>(width);
    for (int x = 0; x < width; ++x) {
      cur[2 * static_cast<size_t>(x)] = static_cast<uint8_t>(row[x] >> 8);
      cur[2 * static_cast<size_t>(x) + 1] = static_cast<uint8_t>(row[x]);
    }
    // Each candidate in its own loop, so that each vectorises.
    uint8_t* const sub = cand[1].data();
    uint8_t* const up = cand[2].data();
    sub[0] = cur[0], sub[1] = cur[1];
    for (size_t i = 2; i < rowBytes; ++i) sub[i] = static_cast<uint8_t>(cur[i] - cur[i - 2]);
    for (size_t i = 0; i < rowBytes; ++i) up[i] = static_cast<uint8_t>(cur[i] - prev[i]);
    uint64_t sum[3] = {};
    for (int k = 0; k < 3; ++k) {
      const uint8_t* const v = k == 0 ? cur.data() : cand[static_cast<size_t>(k)].data();
      uint32_t rowSum = 0;  // at most 128 per byte and 2¹⁷ bytes a row: within 32 bits
      for (size_t i = 0; i < rowBytes; ++i) rowSum += static_cast<uint32_t>(std::abs(static_cast<int>(static_cast<int8_t>(v[i]))));
      sum[k] = rowSum;
    }
    const int best = static_cast<int>(std::min_element(sum, sum + 3) - sum);
    uint8_t* out = data.data() + y * (rowBytes + 1);
    out[0] = static_cast<uint8_t>(best);
    std::memcpy(out + 1, best == 0 ? cur.data() : cand[static_cast<size_t>(best)].data(), rowBytes);
    std::swap(prev, cur);
  }
  // Blocks of 256 kB, each its own code (a frame's statistics change across it).
  constexpr size_t kBlock = size_t{1} << 18;
  std::vector<Block> blocks((N + kBlock - 1) / kBlock);
  uint64_t bits = 0;
  for (size_t k = 0; k < blocks.size(); ++k) {
    blocks[k].begin = k * kBlock;
    blocks[k].end = std::min(N, (k + 1) * kBlock);
    planBlock(data.data(), blocks[k]);
    bits += blocks[k].bits;
  }
  if (static_cast<double>(bits) < minShare * 8.0 * static_cast<double>(N)) return {};
  // The zlib stream (RFC 1950): header (deflate, 32 kB window, fastest), blocks, Adler-32.
  std::string z(2 + bits / 8 + 16, '\0');
  z[0] = 0x78, z[1] = 0x01;
  BitWriter w{reinterpret_cast<uint8_t*>(z.data()) + 2};
  for (size_t k = 0; k < blocks.size(); ++k) emitBlock(data.data(), blocks[k], k + 1 == blocks.size(), w);
  w.flush();
  z.resize(static_cast<size_t>(w.p - reinterpret_cast<uint8_t*>(z.data())));
  uLong adler = adler32(0L, Z_NULL, 0);
  for (size_t done = 0; done < N;) {
    const size_t step = std::min<size_t>(N - done, size_t{1} << 30);
    adler = adler32(adler, data.data() + done, static_cast<uInt>(step));
    done += step;
  }
  putBigEndian32(z, static_cast<uint32_t>(adler));
  // The file: signature, IHDR (16-bit greyscale), the caller's chunks, IDAT (in chunks of at
  // most 16 MiB), IEND.
  std::string png("\x89PNG\r\n\x1a\n", 8);
  png.reserve(8 + 25 + chunks.size() + z.size() + 12 * (z.size() / (1u << 24) + 2));
  std::string ihdr;
  putBigEndian32(ihdr, static_cast<uint32_t>(width));
  putBigEndian32(ihdr, static_cast<uint32_t>(height));
  ihdr += std::string("\x10\x00\x00\x00\x00", 5);  // bit depth 16, greyscale, deflate, filters, no interlace
  appendChunk(png, "IHDR", ihdr.data(), ihdr.size());
  png += chunks;
  for (size_t at = 0; at < z.size(); at += size_t{1} << 24)
    appendChunk(png, "IDAT", z.data() + at, std::min(z.size() - at, size_t{1} << 24));
  appendChunk(png, "IEND", "", 0);
  return png;
}

}  // namespace camsim
