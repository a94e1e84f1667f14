#include "core/cpus.h"
#include "sensor/sensor.h"

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>
#include <tbb/task_arena.h>

#include <algorithm>
#include <cmath>
#include <map>
#if defined(__AVX512F__)
#include <immintrin.h>
#if defined(__GNUC__) && !defined(__clang__)
// GCC 12 flags the _mm512_undefined_* inside its own AVX-512 intrinsics (a false positive).
#pragma GCC diagnostic ignored "-Wmaybe-uninitialized"
#pragma GCC diagnostic ignored "-Wuninitialized"
#endif
#endif
#include <mutex>
#include <stdexcept>
#include <tuple>

#include "core/finite_check.h"
#include "core/huge_pages.h"
#include "core/poisson_lanes.h"
#include "core/sampler.h"
#include "core/units.h"
#include "core/random_variates.h"

namespace camsim {

namespace {
// Stream tags in the sample slot of the counter, so temporal, fixed-pattern, row and column
// draws never share random numbers.
constexpr uint32_t kTemporalStream = 0x53450001u;
constexpr uint32_t kFpnStream = 0x53450002u;
constexpr uint32_t kRowStream = 0x53450003u;
constexpr uint32_t kColumnStream = 0x53450004u;
constexpr uint32_t kDefectStream = 0x53450005u;

constexpr int kLanes = kPoissonLanes;

// Bit l set where v[l] > t (or, kOrEqual, v[l] ≥ t) of 16 lanes (NaN: clear).
template <bool kOrEqual>
inline uint32_t lanesOver(const double (&v)[kLanes], double t) {
#if defined(__AVX512F__)
  constexpr int kCmp = kOrEqual ? _CMP_GE_OQ : _CMP_GT_OQ;
  const __m512d T = _mm512_set1_pd(t);
  return _mm512_cmp_pd_mask(_mm512_loadu_pd(v), T, kCmp) |
         static_cast<uint32_t>(_mm512_cmp_pd_mask(_mm512_loadu_pd(v + 8), T, kCmp)) << 8;
#else
  uint32_t m = 0;
  for (int l = 0; l < kLanes; ++l) m |= static_cast<uint32_t>(kOrEqual ? v[l] >= t : v[l] > t) << l;
  return m;
#endif
}
inline uint32_t lanesAbove(const double (&v)[kLanes], double t) { return lanesOver<false>(v, t); }
inline uint32_t lanesAtLeast(const double (&v)[kLanes], double t) { return lanesOver<true>(v, t); }
// Bit l set where v[l] = c, of 16 lanes.
inline uint32_t lanesEqual(const int (&v)[kLanes], int c) {
#if defined(__AVX512F__)
  return _mm512_cmpeq_epi32_mask(_mm512_loadu_si512(v), _mm512_set1_epi32(c));
#else
  uint32_t m = 0;
  for (int l = 0; l < kLanes; ++l) m |= static_cast<uint32_t>(v[l] == c) << l;
  return m;
#endif
}

// The first Philox blocks of 16 consecutive pixels' streams, Sampler(seed, key0 + l, tag) for
// lane l: word w of lane l at b0[w][l] (block 0), b1[w][l] (block 1) and b2[w][l] (block 2).
// Blocks 1 and 2 are computed only when asked for (second(), third()): many pixels draw
// everything from block 0.
struct GroupBlocks {
  // b1 and b2 start zeroed and then hold the last group's blocks until asked for again: what a
  // select reads from them is always a determinate value.
  alignas(64) uint32_t b0[4][kLanes];
  alignas(64) uint32_t b1[4][kLanes] = {};
  alignas(64) uint32_t b2[4][kLanes] = {};
  alignas(64) uint32_t ctr[4][kLanes];
  uint32_t seedLo, seedHi;
  uint32_t base = 0;  // the block b0 holds: 0, or 2 for PTRS's third and fourth trials
  bool haveSecond = false, haveThird = false;
  const uint32_t (&second())[4][kLanes] {
    if (!haveSecond) make(base + 1, b1), haveSecond = true;
    return b1;
  }
  // Block base + 2, for what follows a count of two PTRS trials from b0 and b1.
  const uint32_t (&third())[4][kLanes] {
    if (!haveThird) make(base + 2, b2), haveThird = true;
    return b2;
  }
  // Out of line: called for some groups only.
  [[gnu::noinline]] void make(uint32_t block, uint32_t (&out)[4][kLanes]) {
    for (int l = 0; l < kLanes; ++l) ctr[3][l] = block;
    philox4x32x10Lanes(ctr, seedLo, seedHi, out);
  }
};

// For x = 0 … count − 1 the stream of Sampler(seed, firstKey + x, tag) (a frame row's pixel
// keys are consecutive), its first block computed by Philox for 16 pixels at once in vector
// lanes: g(x0, n, blocks) for the n ≤ 16 pixels from x0, lane l being pixel x0 + l.
template <class G>
void forEachGroup(uint64_t seed, uint32_t tag, uint64_t firstKey, int count, G&& g) {
  GroupBlocks blocks;
  blocks.seedLo = static_cast<uint32_t>(seed);
  blocks.seedHi = static_cast<uint32_t>(seed >> 32);
  for (int x0 = 0; x0 < count; x0 += kLanes) {
    for (int l = 0; l < kLanes; ++l) {
      const uint64_t k = firstKey + static_cast<uint64_t>(x0 + l);
      blocks.ctr[0][l] = static_cast<uint32_t>(k);
      blocks.ctr[1][l] = static_cast<uint32_t>(k >> 32);
      blocks.ctr[2][l] = tag;
      blocks.ctr[3][l] = 0u;
    }
    philox4x32x10Lanes(blocks.ctr, blocks.seedLo, blocks.seedHi, blocks.b0);
    blocks.haveSecond = blocks.haveThird = false;
    g(x0, std::min(kLanes, count - x0), blocks);
  }
}

// Lane l's stream of a group, as a PrefetchedStream of its two blocks.
PrefetchedStream laneStream(uint64_t seed, uint64_t firstKey, uint32_t tag, GroupBlocks& blocks, int l) {
  return PrefetchedStream(seed, firstKey + static_cast<uint64_t>(l), tag, blocks.b0, blocks.second(), l);
}

// The same pixel by pixel: f(x, stream), the stream a PrefetchedStream of those blocks.
template <class F>
void forEachStream(uint64_t seed, uint32_t tag, uint64_t firstKey, int count, F&& f) {
  forEachGroup(seed, tag, firstKey, count, [&](int x0, int n, GroupBlocks& blocks) {
    for (int l = 0; l < n; ++l) {
      PrefetchedStream s = laneStream(seed, firstKey + static_cast<uint64_t>(x0), tag, blocks, l);
      f(x0 + l, s);
    }
  });
}

// Each lane's mean photo-electrons Σ_b E_b·w_b over a row of `bands` bands per pixel, for the 16
// pixels from x0 (lanes past the row's n pixels repeat its last), band by band in the order
// meanPhotoElectrons takes; w is wEven's for even lanes, wOdd's for odd ones (x0 is even).
// With AVX-512, 16 bands at a time: each pixel's bands are one load, the 16 × 16 block is
// transposed in registers, and the sums run on its columns (the compiler's gathers by lane
// cost ~4 ns per pixel at 16 bands where a sweep's small frames sit in cache).
#if defined(__AVX512F__) && defined(__GNUC__) && !defined(__clang__)
#pragma GCC diagnostic push
// GCC 12 flags the _mm512_undefined_* inside its own AVX-512 intrinsics (a false positive).
#pragma GCC diagnostic ignored "-Wmaybe-uninitialized"
#endif
void bandSums(const float* row, int bands, int x0, int n, const float* wEven, const float* wOdd, double (&own)[kLanes]) {
#if defined(__AVX512F__)
  __m512d sum[2] = {_mm512_setzero_pd(), _mm512_setzero_pd()};
  for (int b0 = 0; b0 < bands; b0 += kLanes) {
    const int count = std::min(kLanes, bands - b0);
    __m512 r[kLanes];
    // A partial block of bands through a zeroed copy: a masked load that crosses a cache line
    // costs far more than a plain one on this machine kind, and a copy reads only the image.
    for (int l = 0; l < kLanes; ++l) {
      const float* p = row + static_cast<size_t>(x0 + std::min(l, n - 1)) * bands + b0;
      if (count == kLanes) {
        r[l] = _mm512_loadu_ps(p);
      } else {
        float part[kLanes] = {};
        std::copy(p, p + count, part);
        r[l] = _mm512_loadu_ps(part);
      }
    }
    // Rows to columns in four steps: pairs of rows interleaved, then pairs of pairs, then the
    // 128-bit quarters twice (r[l] holds pixel l's bands; col[b] holds band b's pixels).
    __m512 t[kLanes], u[kLanes], col[kLanes];
    for (int i = 0; i < kLanes; i += 2) {
      t[i] = _mm512_unpacklo_ps(r[i], r[i + 1]);
      t[i + 1] = _mm512_unpackhi_ps(r[i], r[i + 1]);
    }
    for (int i = 0; i < kLanes; i += 4) {
      u[i] = _mm512_shuffle_ps(t[i], t[i + 2], 0x44);
      u[i + 1] = _mm512_shuffle_ps(t[i], t[i + 2], 0xEE);
      u[i + 2] = _mm512_shuffle_ps(t[i + 1], t[i + 3], 0x44);
      u[i + 3] = _mm512_shuffle_ps(t[i + 1], t[i + 3], 0xEE);
    }
    // u[4q + j]: bands j, 4 + j, 8 + j, 12 + j (one per quarter) of pixels 4q … 4q + 3.
    for (int j = 0; j < 4; ++j) {
      const __m512 v0 = _mm512_shuffle_f32x4(u[j], u[4 + j], 0x88), v1 = _mm512_shuffle_f32x4(u[j], u[4 + j], 0xDD);
      const __m512 v2 = _mm512_shuffle_f32x4(u[8 + j], u[12 + j], 0x88), v3 = _mm512_shuffle_f32x4(u[8 + j], u[12 + j], 0xDD);
      col[j] = _mm512_shuffle_f32x4(v0, v2, 0x88);
      col[8 + j] = _mm512_shuffle_f32x4(v0, v2, 0xDD);
      col[4 + j] = _mm512_shuffle_f32x4(v1, v3, 0x88);
      col[12 + j] = _mm512_shuffle_f32x4(v1, v3, 0xDD);
    }
    // sum += E·w, fused as the compiler fuses meanPhotoElectrons' e += E[b]·w[b].
    for (int b = 0; b < count; ++b) {
      const __m512d w = _mm512_mask_blend_pd(0xAA, _mm512_set1_pd(wEven[b0 + b]), _mm512_set1_pd(wOdd[b0 + b]));
      const __m256 lo = _mm512_castps512_ps256(col[b]);
      const __m256 hi = _mm256_castpd_ps(_mm512_extractf64x4_pd(_mm512_castps_pd(col[b]), 1));
      sum[0] = _mm512_fmadd_pd(_mm512_cvtps_pd(lo), w, sum[0]);
      sum[1] = _mm512_fmadd_pd(_mm512_cvtps_pd(hi), w, sum[1]);
    }
  }
  _mm512_storeu_pd(own, sum[0]);
  _mm512_storeu_pd(own + 8, sum[1]);
#else
  int xl[kLanes];
  for (int l = 0; l < kLanes; ++l) {
    own[l] = 0.0;
    xl[l] = (x0 + std::min(l, n - 1)) * bands;
  }
  for (int b = 0; b < bands; ++b) {
    const double wE = wEven[b], wO = wOdd[b];
    const float* const Eb = row + b;
    for (int l = 0; l < kLanes; ++l) own[l] += static_cast<double>(Eb[xl[l]]) * ((l & 1) ? wO : wE);
  }
#endif
}
#if defined(__AVX512F__) && defined(__GNUC__) && !defined(__clang__)
#pragma GCC diagnostic pop
#endif

// A row's values at a group's 16 lanes from x0: for a group of n < 16 pixels (a row's last),
// the lanes past them repeat its last pixel.
template <class T, class U>
void loadLanes(const T* row, int x0, int n, U (&lanes)[kLanes]) {
  if (n == kLanes) {
    for (int l = 0; l < kLanes; ++l) lanes[l] = static_cast<U>(row[x0 + l]);
  } else {
    for (int l = 0; l < kLanes; ++l) lanes[l] = static_cast<U>(row[x0 + std::min(l, n - 1)]);
  }
}

// Each lane's own photo-electron mean (meanPhotoElectrons): its band irradiance weighted by its
// channel's band weights (w is wEven's for even lanes, wOdd's for odd ones; x0 is even).
[[gnu::always_inline]] inline void ownMeans(const float* Erow, int bands, int x0, int n, const float* wEven,
                                            const float* wOdd, double (&own)[kLanes]) {
  if (bands == 1) {
    const double wE = wEven[0], wO = wOdd[0];
    loadLanes(Erow, x0, n, own);
    for (int l = 0; l < kLanes; ++l) own[l] *= (l & 1) ? wO : wE;
  } else {
    bandSums(Erow, bands, x0, n, wEven, wOdd, own);
  }
}

// What the chain from the means on takes of a group's 16 lanes (lanes past its n pixels repeat
// its last): each lane's electrons (photo and dark), the mean its Poisson draw takes (0 where
// the well is certainly full), its DSNU, column offset, whether it is stuck, and its column.
struct LaneInputs {
  double total[kLanes], drawMean[kLanes];
  float dsnu[kLanes], col[kLanes];
  int64_t stuck[kLanes];  // 64-bit flags beside the doubles, for the vectoriser
  int x[kLanes];
};
// A row's pixels whose PTRS draw the first trial's squeeze leaves open (about a quarter of
// those of mean ≥ 12), with their inputs and their stream's first two blocks: gathered from the
// row's groups and drawn 16 at a time, so that PTRS's test against the log pmf and its second
// trial run on full vectors rather than for whole groups (bench/RESULTS.md, 2026-12-24,
// evening); and, on a second ring without the blocks, those the first two trials leave open.
// A ring of two halves: pixels are added after the waiting ones, and 16 are taken from the
// first half-ring (`head`) as soon as they are waiting, so a full group is contiguous.
struct Deferred {
  static constexpr int kCapacity = 2 * kLanes;
  int head = 0, count = 0;  // head: 0 or kLanes
  int x[kCapacity];
  double total[kCapacity];
  float dsnu[kCapacity], col[kCapacity];
  int64_t stuck[kCapacity];
  uint32_t b0[4][kCapacity], b1[4][kCapacity];  // when kept: the stream's first two blocks
  // Lane l of a group, with its blocks when given.
  void put(const LaneInputs& in, int l, const GroupBlocks* blocks) {
    const int i = (head + count++) & (kCapacity - 1);
    x[i] = in.x[l];
    total[i] = in.total[l];
    dsnu[i] = in.dsnu[l];
    col[i] = in.col[l];
    stuck[i] = in.stuck[l];
    if (blocks)
      for (int w = 0; w < 4; ++w) {
        b0[w][i] = blocks->b0[w][l];
        b1[w][i] = blocks->b1[w][l];
      }
  }
  // The first n (≤ 16) as a group's lanes (the lanes past them repeat the last), and into
  // `blocks` their first two blocks when asked; taken off the ring.
  void take(int n, LaneInputs& in, GroupBlocks* blocks) {
    const int h = head;
    if (n == kLanes) {  // contiguous from the head: plain copies
      std::copy_n(total + h, kLanes, in.total);
      std::copy_n(total + h, kLanes, in.drawMean);  // below the certainly-full mean: drawn
      std::copy_n(dsnu + h, kLanes, in.dsnu);
      std::copy_n(col + h, kLanes, in.col);
      std::copy_n(stuck + h, kLanes, in.stuck);
      std::copy_n(x + h, kLanes, in.x);
      if (blocks)
        for (int w = 0; w < 4; ++w) {
          std::copy_n(b0[w] + h, kLanes, blocks->b0[w]);
          std::copy_n(b1[w] + h, kLanes, blocks->b1[w]);
        }
    } else {
      for (int l = 0; l < kLanes; ++l) {
        const int j = h + std::min(l, n - 1);
        in.total[l] = in.drawMean[l] = total[j];
        in.dsnu[l] = dsnu[j];
        in.col[l] = col[j];
        in.stuck[l] = stuck[j];
        in.x[l] = x[j];
        if (blocks)
          for (int w = 0; w < 4; ++w) {
            blocks->b0[w][l] = b0[w][j];
            blocks->b1[w][l] = b1[w][j];
          }
      }
    }
    head ^= kLanes;
    count -= n;
  }
};

// How Sensor::expose's finish draws a group: a row's (kSqueeze), the first ring's (kTrials),
// the second ring's (kLater).
constexpr int kSqueeze = 0, kTrials = 1, kLater = 2;
template <int M>
using Mode = std::integral_constant<int, M>;
// The smallest mean μ whose Poisson count is below k with probability under 2⁻¹¹⁰, by the
// Chernoff bound P(X ≤ k) ≤ exp(−(μ − k − k·ln(μ/k))) for k < μ (0 for k ≤ 0: e^−μ). Two 53-bit
// uniforms, the most a Poisson draw of PTRS consumes per trial, resolve no event below 2⁻¹⁰⁶:
// a pixel of such a mean reads the full well whatever the draw, so it needs none.
double certainlyAbove(double k) {
  const double target = 110.0 * std::log(2.0);
  auto exponent = [k](double mu) { return k > 0.0 ? mu - k - k * std::log(mu / k) : mu; };
  double lo = std::max(k, 0.0), hi = lo + target + 1.0;
  while (exponent(hi) < target) hi = lo + 2.0 * (hi - lo);
  for (int i = 0; i < 200 && hi - lo > 1e-9 * hi; ++i) {
    const double mid = 0.5 * (lo + hi);
    (exponent(mid) < target ? lo : hi) = mid;
  }
  return hi;
}
}  // namespace

const char* cfaName(Cfa c) {
  switch (c) {
    case Cfa::Mono: return "mono";
    case Cfa::RGGB: return "RGGB";
    case Cfa::BGGR: return "BGGR";
    case Cfa::GRBG: return "GRBG";
    case Cfa::GBRG: return "GBRG";
  }
  return "mono";
}

Cfa cfaSeenFrom(Cfa c, int x0, int y0) {
  if (c == Cfa::Mono) return c;
  // Each pattern is a 2×2 block, row-major: an odd x0 swaps its columns, an odd y0 its rows.
  const bool dx = (x0 & 1) != 0, dy = (y0 & 1) != 0;
  switch (c) {
    case Cfa::RGGB: return dx ? (dy ? Cfa::BGGR : Cfa::GRBG) : (dy ? Cfa::GBRG : Cfa::RGGB);
    case Cfa::BGGR: return dx ? (dy ? Cfa::RGGB : Cfa::GBRG) : (dy ? Cfa::GRBG : Cfa::BGGR);
    case Cfa::GRBG: return dx ? (dy ? Cfa::GBRG : Cfa::RGGB) : (dy ? Cfa::BGGR : Cfa::GRBG);
    case Cfa::GBRG: return dx ? (dy ? Cfa::GRBG : Cfa::BGGR) : (dy ? Cfa::RGGB : Cfa::GBRG);
    case Cfa::Mono: break;
  }
  return c;
}

double SensorDesc::darkCurrentAtTemperature_e_per_s() const {
  return darkCurrent_e_per_s * std::exp2((temperature_C - darkReferenceTemperature_C) / darkDoublingTemperature_C);
}

double photonCount(double irradiance_W_per_m2, double wavelength_nm, double area_m2, double time_s) {
  const double photonEnergy_J = units::kPlanck_Js * units::kSpeedOfLight_mps / (wavelength_nm * 1e-9);
  return area_m2 * time_s * irradiance_W_per_m2 / photonEnergy_J;
}

struct Sensor::FixedPattern {
  std::unique_ptr<float[]> prnu, dsnu;  // per frame pixel; null when off
  float dsnuMin = 0.0f;
};

namespace {
// Live fixed patterns by what fixes them: the sensor seed, the frame's place on the array, the
// rms of each map. A sweep's instances of one sensor draw its pattern once.
using FpnKey = std::tuple<uint64_t, int, int, int, int, int, double, double>;
std::mutex gFpnMutex;
std::map<FpnKey, std::weak_ptr<const Sensor::FixedPattern>> gFpnCache;
// The last pattern made or found stays alive without a sensor: a sweep's points each build
// their sensor after the last one is gone. One map pair at most (8 bytes per pixel).
std::shared_ptr<const Sensor::FixedPattern> gLastFpn;
}  // namespace

std::shared_ptr<const Sensor::FixedPattern> Sensor::fixedPattern(double prnuRms, double dsnuRms) const {
  const FpnKey key{desc_.seed, fullWidth_, x0_, y0_, width_, height_, prnuRms, dsnuRms};
  std::lock_guard<std::mutex> lock(gFpnMutex);
  if (auto it = gFpnCache.find(key); it != gFpnCache.end())
    if (auto live = it->second.lock()) return gLastFpn = live;
  gLastFpn.reset();  // the last pattern lives on only if a sensor holds it
  std::erase_if(gFpnCache, [](const auto& e) { return e.second.expired(); });
  auto fp = std::make_shared<FixedPattern>();
  const size_t n = pixelCount();
  // Left uninitialised (no serial zero-fill): every pixel is written below, rows in parallel,
  // each keyed by its sensor coordinates, so any order gives the same maps.
  if (prnuRms > 0.0) fp->prnu.reset(new float[n]);
  if (dsnuRms > 0.0) fp->dsnu.reset(new float[n]);
  adviseHugePages(fp->prnu.get(), n * sizeof(float));  // before the first touch: see core/huge_pages.h
  adviseHugePages(fp->dsnu.get(), n * sizeof(float));
  const NormalZiggurat& zig = normalZiggurat();
  float* prnu = fp->prnu.get();
  float* dsnu = fp->dsnu.get();
  // Isolated: a thread waiting here under the lock must not pick up another task that takes it.
  tbb::this_task_arena::isolate([&] {
   tbb::parallel_for(tbb::blocked_range<int>(0, height_, 16), [&](const tbb::blocked_range<int>& r) {
    for (int y = r.begin(); y != r.end(); ++y) {
      const uint64_t rowKey = keyOf(0, y);
      const size_t row = static_cast<size_t>(y) * width_;
      // Each pixel's two normals (zigguratNormal twice), the first from its words 0–1, the
      // second from 2–3: the ziggurat's common case in lanes; a lane outside a layer's rectangle
      // draws from its stream what the scalar variate would.
      forEachGroup(desc_.seed, kFpnStream, rowKey, width_, [&](int x0, int n, GroupBlocks& blocks) {
        const auto& b0 = blocks.b0;
        double z[2][kLanes];
        uint32_t outside[2] = {0, 0};
        for (int v = 0; v < 2; ++v)
          for (int l = 0; l < kLanes; ++l) {
            const uint64_t w = static_cast<uint64_t>(b0[2 * v][l]) << 32 | b0[2 * v + 1][l];
            const int i = static_cast<int>(w & 0xFFu);
            const double x = static_cast<double>(static_cast<int64_t>(w >> 11)) * 0x1p-53 * zig.x[i];
            z[v][l] = (w & 0x100u) ? -x : x;
            outside[v] |= static_cast<uint32_t>(!(x < zig.x[i + 1])) << l;
          }
        const uint32_t mine = (1u << n) - 1u;
        for (uint32_t lanes = (outside[0] | outside[1]) & mine; lanes; lanes &= lanes - 1) {
          const int l = std::countr_zero(lanes);
          PrefetchedStream s = laneStream(desc_.seed, rowKey + static_cast<uint64_t>(x0), kFpnStream, blocks, l);
          if (outside[0] >> l & 1u) {  // the first from its stream, then the second after it
            z[0][l] = zigguratNormal(s, zig);
            z[1][l] = zigguratNormal(s, zig);
          } else {
            const uint64_t w = static_cast<uint64_t>(b0[2][l]) << 32 | b0[3][l];
            s.skip(4);
            z[1][l] = zigguratOutside(s, zig, static_cast<int>(w & 0xFFu), (w & 0x100u) ? -1.0 : 1.0,
                                      static_cast<double>(w >> 11) * 0x1p-53 * zig.x[w & 0xFFu]);
          }
        }
        if (prnu)
          for (int l = 0; l < n; ++l) prnu[row + x0 + l] = static_cast<float>(std::max(0.0, 1.0 + prnuRms * z[0][l]));
        if (dsnu)
          for (int l = 0; l < n; ++l) dsnu[row + x0 + l] = static_cast<float>(dsnuRms * z[1][l]);
      });
    }
   });
  });
  if (dsnu) fp->dsnuMin = *std::min_element(dsnu, dsnu + n);
  gFpnCache[key] = fp;
  gLastFpn = fp;
  return fp;
}

Sensor::Sensor(const SensorDesc& desc, const PixelArray& pixels, const WavelengthGrid& grid)
    : desc_(desc), width_(pixels.imageWidth()), height_(pixels.imageHeight()), bands_(grid.bands()),
      x0_(pixels.roiX0), y0_(pixels.roiY0), fullWidth_(pixels.width) {
  const double pixelArea_m2 = pixels.pixelArea_m2();
  // Per band: photons per (W/m²) are A·t·λ/(hc); weight by QE·T_IR averaged over the band with
  // λ inside the integral (the band's irradiance is taken as flat within it).
  const double hc = units::kPlanck_Js * units::kSpeedOfLight_mps;
  for (const Spectrum& qe : desc_.qe) {
    BandValues w(bands_);
    for (int b = 0; b < bands_; ++b) {
      const double lo = grid.lower_nm(b), hi = grid.upper_nm(b);
      const int steps = std::max(8, static_cast<int>(std::ceil((hi - lo) / 0.25)));
      double acc = 0.0;
      for (int i = 0; i < steps; ++i) {
        const double nm = lo + (i + 0.5) * (hi - lo) / steps;
        acc += nm * 1e-9 * qe.eval(nm) * desc_.irCut.eval(nm);
      }
      w[b] = static_cast<float>(pixelArea_m2 * desc_.exposureTime_s * (acc / steps) / hc);
    }
    weights_.push_back(w);
  }
  if (desc_.noise.dark) darkElectrons_ = desc_.darkCurrentAtTemperature_e_per_s() * desc_.exposureTime_s;
  const size_t n = static_cast<size_t>(width_) * height_;
  // Fixed pattern: a property of this sensor instance, drawn once from the sensor seed.
  const double prnuRms = desc_.noise.prnu ? desc_.prnu : 0.0, dsnuRms = desc_.noise.dsnu ? desc_.dsnu_e : 0.0;
  if (prnuRms > 0.0 || dsnuRms > 0.0) {
    fpn_ = fixedPattern(prnuRms, dsnuRms);
    prnuGain_ = fpn_->prnu.get();
    dsnu_ = fpn_->dsnu.get();
  }
  if (desc_.defects.any()) {
    // Each pixel's defect from one uniform of the sensor seed, keyed by its sensor coordinates
    // (a region of interest sees the same map): dead below the dead fraction, then hot, then stuck.
    defects_.assign(n, kNoDefect);
    const auto& df = desc_.defects;
    tbb::parallel_for(tbb::blocked_range<int>(0, height_, 16), [&](const tbb::blocked_range<int>& r) {
      for (int y = r.begin(); y != r.end(); ++y)
        forEachStream(desc_.seed, kDefectStream, keyOf(0, y), width_, [&](int x, PrefetchedStream& s) {
          const double u = s.next53();
          uint8_t d = kNoDefect;
          if (u < df.deadFraction) d = kDead;
          else if (u < df.deadFraction + df.hotFraction) d = kHot;
          else if (u < df.deadFraction + df.hotFraction + df.stuckFraction) d = kStuck;
          defects_[static_cast<size_t>(y) * width_ + x] = d;
        });
    });
  }
  // Beyond this mean a pixel's photo- and dark electrons fill the well whatever its DSNU offset.
  if (desc_.noise.fullWell && desc_.noise.shot) {
    const float dsnuMin = dsnu_ ? std::min(0.0f, fpn_->dsnuMin) : 0.0f;
    clipCertainAbove_ = certainlyAbove(desc_.fullWell_e - dsnuMin);
  }
  if (desc_.readNoiseTukey) tukeyInvStd_ = 1.0 / tukeyLambdaStdDev(desc_.tukeyLambda);
}

const std::array<double, 9>& Sensor::crosstalkKernel(int x, int y) const {
  if (desc_.crosstalk.size() == 1) return desc_.crosstalk[0];
  // R, Gr, Gb, B: the site of the pixel in the sensor's 2×2 pattern, by its colour and row.
  const int c = channelAt(x, y);
  if (c == 0) return desc_.crosstalk[0];
  if (c == 2) return desc_.crosstalk[3];
  // A green pixel shares its row with red (Gr) or with blue (Gb).
  const int neighbour = channelAt(x ^ 1, y);
  return desc_.crosstalk[neighbour == 0 ? 1 : 2];
}

int Sensor::channelAt(int x, int y) const {
  // Channel of each 2×2 position, row-major: R = 0, G = 1, B = 2.
  static constexpr int kPattern[5][4] = {{0, 0, 0, 0}, {0, 1, 1, 2}, {2, 1, 1, 0}, {1, 0, 2, 1}, {1, 2, 0, 1}};
  return kPattern[static_cast<int>(desc_.cfa)][((y + y0_) & 1) * 2 + ((x + x0_) & 1)];
}

double Sensor::meanPhotoElectrons(const float* E, int channel) const {
  const BandValues& w = weights_[channel];
  double e = 0.0;
  for (int b = 0; b < bands_; ++b) e += static_cast<double>(E[b]) * w[b];
  return e;
}

std::vector<std::string> Sensor::stages() const {
  std::vector<std::string> s = {"photons", "quantum_efficiency"};
  if (desc_.noise.shot) s.push_back("shot_noise");
  if (darkElectrons_ > 0.0) s.push_back(desc_.noise.shot ? "dark_current_shot_noise" : "dark_current");
  if (prnuGain_) s.push_back("prnu");
  if (dsnu_) s.push_back("dsnu");
  if (desc_.noise.fullWell) s.push_back("full_well");
  if (desc_.nonlinearity > 0.0) s.push_back("response_nonlinearity");
  if (desc_.noise.read && desc_.readNoise_e > 0.0) s.push_back(desc_.readNoiseTukey ? "read_noise_tukey" : "read_noise");
  if (desc_.noise.rowColumn && (desc_.rowNoise_e > 0.0 || desc_.columnNoise_e > 0.0)) s.push_back("row_column_noise");
  s.push_back("gain");
  if (desc_.noise.read && desc_.readNoisePostGain_e > 0.0) s.push_back("read_noise_post_gain");
  if (!defects_.empty()) s.push_back("pixel_defects");
  if (!desc_.crosstalk.empty()) s.insert(s.begin() + 2, "crosstalk");
  s.insert(s.end(), {"black_level", "adc"});
  return s;
}

NoiseBudget Sensor::noiseBudget(double fraction) const {
  NoiseBudget b;
  b.fraction = fraction;
  for (int y = 0; y < 2; ++y)
    for (int x = 0; x < 2; ++x) b.channelTile[y * 2 + x] = channelAt(x, y);
  b.electronsPerIrradiance = weights_;
  b.darkElectrons = darkElectrons_;
  const double read = desc_.noise.read ? desc_.readNoise_e : 0.0;
  const double post = desc_.noise.read ? desc_.readNoisePostGain_e / desc_.analogueGain : 0.0;
  b.readVariance_e2 = read * read + post * post;  // input-referred
  return b;
}

std::string Sensor::meansKey() const {
  std::string k;
  auto put = [&k](const auto& v) { k.append(reinterpret_cast<const char*>(&v), sizeof v); };
  put(width_), put(height_), put(bands_);
  for (int y = 0; y < 2; ++y)
    for (int x = 0; x < 2; ++x) put(channelAt(x, y));
  for (const BandValues& w : weights_)
    for (int b = 0; b < bands_; ++b) put(w[b]);
  return k;
}

PhotoMeans Sensor::photoMeans(const float* E, int threads) const {
  PhotoMeans m;
  m.E = E;
  m.key = meansKey();
  assignOnHugePages(m.e, static_cast<size_t>(width_) * height_, 0.0);  // 8 bytes a pixel: few page faults
  auto rows = [&](const tbb::blocked_range<int>& r) {
    for (int y = r.begin(); y != r.end(); ++y) {
      const size_t row = static_cast<size_t>(y) * width_;
      const float* const wEven = weights_[channelAt(0, y)].v.data();
      const float* const wOdd = weights_[channelAt(1, y)].v.data();
      for (int x0 = 0; x0 < width_; x0 += kLanes) {
        const int n = std::min(kLanes, width_ - x0);
        double own[kLanes];
        ownMeans(E + row * bands_, bands_, x0, n, wEven, wOdd, own);
        std::copy(own, own + n, m.e.data() + row + x0);
      }
    }
  };
  const int t = usableThreads(threads);
  if (t == 1) {
    rows(tbb::blocked_range<int>(0, height_));
  } else {
    tbb::task_arena arena(t);
    arena.execute([&] { tbb::parallel_for(tbb::blocked_range<int>(0, height_, 8), rows); });
  }
  return m;
}

ExposedFrame exposeFrame(const Sensor& sensor, const IrradianceImage& image, uint64_t frameSeed, int threads,
                         bool electrons, const PhotoMeans* means) {
  if (image.width != sensor.width() || image.height != sensor.height() || image.bands != sensor.bands() ||
      image.E.size() != image.pixels() * static_cast<size_t>(image.bands))
    throw std::invalid_argument("exposeFrame: the irradiance image does not fit the sensor");
  // The irradiance is checked where it is made (renderFrame) or read (readIrradianceInput), not
  // again for every exposure of it (a sweep exposes each render twice per point).
  ExposedFrame f;
  f.raw = sensor.expose(image.E.data(), frameSeed, threads, electrons ? &f.electrons : nullptr, means);
  if (electrons)
    requireFinite(f.electrons, image.width, 1, "sensor", "the expected electrons",
                  "the irradiance times the pixel area (sensor.pixel_pitch_um) and exposure (sensor.exposure_time_ms) "
                  "overflows");
  return f;
}

RawFrame Sensor::expose(const float* E, uint64_t frameSeed, int threads, std::vector<float>* meanElectrons,
                        const PhotoMeans* means) const {
  if (means && (means->E != E || means->e.size() != static_cast<size_t>(width_) * height_ || means->key != meansKey()))
    throw std::invalid_argument("Sensor::expose: the photo-electron means are of another irradiance or sensor");
  const double* const ownOf = means ? means->e.data() : nullptr;  // the means per pixel, when given
  RawFrame f;
  f.width = width_;
  f.height = height_;
  f.bits = desc_.adcBits;
  const size_t n = static_cast<size_t>(width_) * height_;
  assignOnHugePages(f.dn, n, uint16_t{0});
  if (meanElectrons) assignOnHugePages(*meanElectrons, n, 0.0f);
  const double K = desc_.K(), black = desc_.blackLevel_DN;
  const double maxDn = std::ldexp(1.0, desc_.adcBits) - 1.0;
  const bool shot = desc_.noise.shot;
  const bool read = desc_.noise.read && desc_.readNoise_e > 0.0;
  const bool postRead = desc_.noise.read && desc_.readNoisePostGain_e > 0.0;
  const bool nonlinear = desc_.nonlinearity > 0.0;
  const double beta = desc_.nonlinearity;
  // In electrons before K = K₁·g, post-gain noise of σ_post e⁻ (at g = 1) is σ_post/g.
  const double postSigma_e = desc_.readNoisePostGain_e / desc_.analogueGain;
  const double hotElectrons = desc_.defects.hotDarkCurrent_e_per_s * desc_.exposureTime_s;
  const double stuckDn = desc_.defects.stuckDN < 0.0 ? maxDn : std::min(desc_.defects.stuckDN, maxDn);
  const bool rowCol = desc_.noise.rowColumn && (desc_.rowNoise_e > 0.0 || desc_.columnNoise_e > 0.0);
  // Row and column noise: one temporal draw per row and per column of this frame.
  std::vector<float> rowOff, colOff;
  if (rowCol) {
    rowOff.resize(height_);
    colOff.resize(width_);
    for (int y = 0; y < height_; ++y) {
      Sampler s(frameSeed, static_cast<uint64_t>(y + y0_), kRowStream);
      rowOff[y] = static_cast<float>(desc_.rowNoise_e * normalVariate(s));
    }
    for (int x = 0; x < width_; ++x) {
      Sampler s(frameSeed, static_cast<uint64_t>(x + x0_), kColumnStream);
      colOff[x] = static_cast<float>(desc_.columnNoise_e * normalVariate(s));
    }
  }
  std::vector<uint32_t> clippedPerRow(height_, 0);
  tbb::task_arena arena(usableThreads(threads));  // never more than the CPUs the process may use
  // Each pixel's mean photo-electrons: its own response (η, and PRNU when asked); a dead pixel has none.
  auto generated = [&](int x, int y, bool prnu) {
    const size_t p = static_cast<size_t>(y) * width_ + x;
    if (!defects_.empty() && defects_[p] == kDead) return 0.0;
    double mu = meanPhotoElectrons(E + p * bands_, channelAt(x, y));
    if (prnu && prnuGain_) mu *= prnuGain_[p];  // PRNU scales the photo-response (η)
    return mu;
  };
  // Crosstalk moves photo-charge to the neighbours before it is counted: the mean each pixel
  // collects is Σ over its neighbours of their kernel's fraction of their charge. Splitting a
  // Poisson count among neighbours leaves independent Poisson counts (thinning), so drawing
  // Poisson on the collected means is exact. Charge from beyond the frame is not there.
  auto collect = [&](bool prnu) {
    const size_t n = static_cast<size_t>(width_) * height_;
    std::vector<double> gen(n), collected(n, 0.0);
    arena.execute([&] {
      tbb::parallel_for(tbb::blocked_range<int>(0, height_, 8), [&](const tbb::blocked_range<int>& r) {
        for (int y = r.begin(); y != r.end(); ++y)
          for (int x = 0; x < width_; ++x) gen[static_cast<size_t>(y) * width_ + x] = generated(x, y, prnu);
      });
    });
    arena.execute([&] {
      tbb::parallel_for(tbb::blocked_range<int>(0, height_, 8), [&](const tbb::blocked_range<int>& r) {
        for (int y = r.begin(); y != r.end(); ++y)
          for (int x = 0; x < width_; ++x) {
            double c = 0.0;
            for (int dy = -1; dy <= 1; ++dy)
              for (int dx = -1; dx <= 1; ++dx) {
                const int sx = x - dx, sy = y - dy;  // the source whose (dx, dy) neighbour this is
                if (sx < 0 || sy < 0 || sx >= width_ || sy >= height_) continue;
                c += crosstalkKernel(sx, sy)[(dy + 1) * 3 + (dx + 1)] * gen[static_cast<size_t>(sy) * width_ + sx];
              }
            collected[static_cast<size_t>(y) * width_ + x] = c;
          }
      });
    });
    return collected;
  };
  std::vector<double> collected, collectedMean;  // with PRNU; without (the expectation electrons.exr holds)
  if (!desc_.crosstalk.empty()) {
    collected = collect(true);
    if (meanElectrons) collectedMean = !prnuGain_ ? collected : collect(false);
  }
  const NormalZiggurat& zig = normalZiggurat();
  const double gaussianSigma_e = std::sqrt((read ? desc_.readNoise_e * desc_.readNoise_e : 0.0) +
                                           (postRead ? postSigma_e * postSigma_e : 0.0));
  // Loop-invariant operands in locals (not through the closure, whose stores may alias them).
  const double fullWell = desc_.fullWell_e, clipAbove = clipCertainAbove_, sigma = gaussianSigma_e;
  const bool wellOn = desc_.noise.fullWell, tukey = desc_.readNoiseTukey, gaussian = read || postRead;
  // q → q·(1 − β·q/FW): the sense node's response compresses as it fills (β = 0: none).
  const double betaPerWell = nonlinear ? beta / fullWell : 0.0;
  const double wellCap = wellOn ? fullWell : std::numeric_limits<double>::infinity();  // clips at and above
  const bool noDefects = defects_.empty();
  auto rows = [&](const tbb::blocked_range<int>& r) {
    Deferred later, laterStill;  // after PTRS's first squeeze; after its first two trials
    for (int y = r.begin(); y != r.end(); ++y) {
      uint32_t clippedInRow = 0;
      const uint64_t rowKey = keyOf(0, y);
      const size_t row = static_cast<size_t>(y) * width_;
      uint16_t* const dn = f.dn.data() + row;
      const float* const dsnu = dsnu_ ? dsnu_ + row : nullptr;
      const float* const prnu = prnuGain_ ? prnuGain_ + row : nullptr;
      const uint8_t* const defects = noDefects ? nullptr : defects_.data() + row;
      const float* const Erow = E + row * bands_;
      const int bands = bands_;
      // The row's two channels' band weights, by the parity of x.
      const float* const wEven = weights_[channelAt(0, y)].v.data();
      const float* const wOdd = weights_[channelAt(1, y)].v.data();
      const double rowOffset = rowCol ? rowOff[y] : 0.0;
      // The chain from the means on, for a group's lanes: their Poisson counts in vector lanes
      // where poissonLanes decides them; the read noise's normal from the word after the count
      // (the ziggurat's common case in lanes); the rest of the chain, the same arithmetic for
      // every lane; the codes written at the lanes' columns. A lane whose count or normal needs
      // more draws them by the scalar variates from the same stream (PrefetchedStream), so every
      // pixel's result is its stream's whatever path it took. Returns how many of its pixels
      // clipped. By the mode: kSqueeze (a row's group), the lanes PTRS's first squeeze leaves
      // open are set in `deferred` and neither drawn nor counted: their codes, written here too,
      // are overwritten when they are drawn with others (drawDeferred). kTrials (such a group of
      // 16): PTRS's first two trials, and the lanes they leave open deferred alike (drawLater).
      // kLater (those, 16 at a time): the third and fourth trials from blocks 2 and 3 (`blocks`
      // holds them); the lanes still open drawn by the scalar variates.
      auto finish = [&](auto modeTag, GroupBlocks& blocks, const LaneInputs& in, int n,
                        uint32_t& deferred) __attribute__((always_inline)) -> uint32_t {
        constexpr int kMode = decltype(modeTag)::value;
        constexpr bool kDefer = kMode == kSqueeze;
        constexpr int kBaseWords = kMode == kLater ? 8 : 0;  // where b0 starts in the stream
        const auto& b0 = blocks.b0;
        const auto& b1 = blocks.b1;  // block 1 as far as blocks.second() has made it
        auto stream = [&](int l) {
          return PrefetchedStream(frameSeed, rowKey + static_cast<uint64_t>(in.x[l]), kTemporalStream, blocks.b0,
                                  blocks.second(), l);
        };
        const auto& b2 = blocks.b2;  // block 2 as far as blocks.third() has made it
        // The 64-bit word at stream position a (0, 2, 4 or 8: after a count of 0, 2, 4 or 8 words) of lane l.
        auto wordAt = [&](int a, int l) {
          uint32_t hi = a == 0 ? b0[0][l] : a == 2 ? b0[2][l] : b1[0][l];
          uint32_t lo = a == 0 ? b0[1][l] : a == 2 ? b0[3][l] : b1[1][l];
          if constexpr (!kDefer) {
            hi = a == 8 ? b2[0][l] : hi;
            lo = a == 8 ? b2[1][l] : lo;
          }
          return static_cast<uint64_t>(hi) << 32 | lo;
        };
        double noise[kLanes];
        int at[kLanes];
        // The ziggurat's common case (zigguratNormal) on the 64-bit word at each lane's place
        // (at): the normal in noise, and the lanes outside their layer's rectangle.
        auto zigguratLanes = [&]() __attribute__((always_inline)) {
          const NormalZiggurat& z = zig;
#if defined(__AVX512F__) && defined(__AVX512DQ__)
          // In vector lanes: each lane's word picked by its place, then two halves of 8 (the
          // arithmetic is the loop's below; the comparisons give the mask at once).
          const __m512i place = _mm512_loadu_si512(at);
          const __mmask16 at0 = _mm512_cmpeq_epi32_mask(place, _mm512_setzero_si512()),
                          at2 = _mm512_cmpeq_epi32_mask(place, _mm512_set1_epi32(2)),
                          at4 = _mm512_cmpeq_epi32_mask(place, _mm512_set1_epi32(4));
          __m512i hi = _mm512_maskz_loadu_epi32(at0, b0[0]), lo = _mm512_maskz_loadu_epi32(at0, b0[1]);
          hi = _mm512_mask_loadu_epi32(hi, at2, b0[2]), lo = _mm512_mask_loadu_epi32(lo, at2, b0[3]);
          hi = _mm512_mask_loadu_epi32(hi, at4, b1[0]), lo = _mm512_mask_loadu_epi32(lo, at4, b1[1]);
          if constexpr (!kDefer) {
            const __mmask16 at8 = _mm512_cmpeq_epi32_mask(place, _mm512_set1_epi32(8));
            hi = _mm512_mask_loadu_epi32(hi, at8, b2[0]), lo = _mm512_mask_loadu_epi32(lo, at8, b2[1]);
          }
          const __m512d sig = _mm512_set1_pd(sigma), scale = _mm512_set1_pd(0x1p-53);
          uint32_t outsideV = 0;
          for (int h = 0; h < 2; ++h) {
            const __m512i H = _mm512_cvtepu32_epi64(h ? _mm512_extracti64x4_epi64(hi, 1) : _mm512_castsi512_si256(hi));
            const __m512i L = _mm512_cvtepu32_epi64(h ? _mm512_extracti64x4_epi64(lo, 1) : _mm512_castsi512_si256(lo));
            const __m512i w = _mm512_or_si512(_mm512_slli_epi64(H, 32), L);
            const __m512i i = _mm512_and_si512(w, _mm512_set1_epi64(0xFF));
            const __m512d xi = _mm512_i64gather_pd(i, z.x, 8), xi1 = _mm512_i64gather_pd(i, z.x + 1, 8);
            const __m512d x = _mm512_mul_pd(_mm512_mul_pd(_mm512_cvtepi64_pd(_mm512_srli_epi64(w, 11)), scale), xi);
            const __m512d sx = _mm512_castsi512_pd(
                _mm512_xor_si512(_mm512_castpd_si512(x), _mm512_slli_epi64(_mm512_and_si512(w, _mm512_set1_epi64(0x100)), 55)));
            _mm512_storeu_pd(noise + 8 * h, _mm512_mul_pd(sig, sx));
            outsideV |= static_cast<uint32_t>(_mm512_cmp_pd_mask(x, xi1, _CMP_NLT_UQ)) << (8 * h);
          }
          return outsideV;
#else
          uint32_t outside = 0;
          for (int l = 0; l < kLanes; ++l) {
            const int a = at[l];
            const uint64_t w = wordAt(a, l);
            const int i = static_cast<int>(w & 0xFFu);
            const double x = static_cast<double>(static_cast<int64_t>(w >> 11)) * 0x1p-53 * z.x[i];
            const double sx = (w & 0x100u) ? -x : x;
            noise[l] = sigma * sx;
            outside |= static_cast<uint32_t>(!(x < z.x[i + 1])) << l;
          }
          return outside;
#endif
        };
        int used[kLanes] = {};  // poissonLanes writes every lane with AVX-512, none without
        double count[kLanes] = {};
        uint32_t outsideAll = 0;
        const uint32_t drawn = shot ? lanesAbove(in.drawMean, 0.0) : 0u;  // the lanes of positive mean
        if constexpr (kDefer) {
          // Where a lane's stream will stand after its count is known here before the count: a
          // count decided in lanes takes 2 words below a mean of 12 (the inversion), 4 from 12
          // (PTRS's first trial's squeeze), none for a mean of 0 (no charge, or the well
          // certainly full); the other lanes are drawn by the scalar variates or deferred. So
          // the normals need not wait for the counts.
          const uint32_t ptrs = shot ? lanesAtLeast(in.drawMean, kPoissonRejectionFrom) : 0u;
#if defined(__AVX512F__)
          _mm512_storeu_si512(at, _mm512_mask_mov_epi32(_mm512_maskz_mov_epi32(drawn, _mm512_set1_epi32(2)), ptrs,
                                                        _mm512_set1_epi32(4)));
#else
          for (int l = 0; l < kLanes; ++l) at[l] = (ptrs >> l & 1u) ? 4 : (drawn >> l & 1u) ? 2 : 0;
#endif
          if (ptrs) blocks.second();  // PTRS's first trial's normal is block 1's
          if (gaussian && !tukey) outsideAll = zigguratLanes();
        } else if (shot) {  // block 1 holds PTRS's second trial (poissonLanes reads it only for such lanes)
          if (lanesAtLeast(in.drawMean, kPoissonRejectionFrom)) blocks.second();
        }
        uint32_t deferredHere = 0;
        // No lane of positive mean (no charge, or the well certainly full): every count is 0, from no
        // words, as poissonLanes would decide them.
        const uint32_t decided = !shot   ? 0u
                                 : !drawn ? (1u << kLanes) - 1u
                                          : poissonLanes(in.drawMean, b0, b1, count, used, kDefer ? &deferredHere : nullptr);
        if constexpr (kMode == kTrials) {  // PTRS's lanes that two trials leave open
          deferredHere = lanesAtLeast(in.drawMean, kPoissonRejectionFrom) & ~lanesAbove(in.drawMean, kPoissonExactLimit) &
                         ~decided;
        }
        // Each lane's electrons before the fixed pattern, whether the well is certainly full, and
        // where its stream stands (the words a decided count took: 0 when none was drawn; 2, 4 or
        // 8 when drawn, so the normal's word is in block 0, 1 or 2).
        static_assert(kPoissonLanesTrials == 2, "a decided count takes at most blocks 0 and 1");
        double e0[kLanes];
        int64_t full[kLanes];
        uint32_t scalarLanes = 0;  // the count drawn by poissonVariate
        if (!shot) {
          for (int l = 0; l < kLanes; ++l) {
            full[l] = 0;
            e0[l] = in.total[l];
            if constexpr (!kDefer) at[l] = 0;
          }
        } else {
          const double FW = fullWell, above = clipAbove;
          for (int l = 0; l < kLanes; ++l) {
            full[l] = in.total[l] >= above;
            e0[l] = full[l] ? FW : count[l];
            if constexpr (!kDefer) at[l] = full[l] ? 0 : used[l];
          }
          scalarLanes = ~(lanesAtLeast(in.total, above) | decided | deferredHere);  // (full's lanes)
        }
        const uint32_t mine = (1u << n) - 1u;  // the lanes of the group's pixels (n ≤ 16)
        scalarLanes &= mine;
        deferredHere &= mine;
        if (gaussian && !tukey) {
          const NormalZiggurat& z = zig;
          if constexpr (!kDefer) {
            // After two PTRS trials (8 words) the normal's word is block 2's first: made for the
            // group in lanes.
            if (lanesEqual(at, 8)) blocks.third();
            outsideAll = zigguratLanes();
          }
          uint32_t outside = outsideAll & ~(scalarLanes | deferredHere) & mine;
          for (; outside; outside &= outside - 1) {
            const int l = std::countr_zero(outside);
            const uint64_t w = wordAt(at[l], l);
            const int i = static_cast<int>(w & 0xFFu);
            const double x = static_cast<double>(w >> 11) * 0x1p-53 * z.x[i];
            // Without block 1 made, the lane's own is computed if the draw gets to it (a
            // ziggurat's draw outside the rectangle mostly takes one more word pair).
            PrefetchedStream s = kMode == kSqueeze && !blocks.haveSecond
                                     ? PrefetchedStream(frameSeed, rowKey + static_cast<uint64_t>(in.x[l]),
                                                        kTemporalStream, blocks.b0, l)
                                     : stream(l);
            s.skip(kBaseWords + at[l] + 2);  // (past the blocks given: the block holding it is computed)
            noise[l] = sigma * zigguratOutside(s, z, i, (w & 0x100u) ? -1.0 : 1.0, x);
          }
        } else {
          for (int l = 0; l < kLanes; ++l) noise[l] = 0.0;
        }
        // The lanes left to the scalar variates: the count, then the read noise, from the stream.
        // A Tukey-lambda read noise: every lane's drawn so.
        for (uint32_t lanes = tukey ? mine & ~deferredHere : scalarLanes; lanes; lanes &= lanes - 1) {
          const int l = std::countr_zero(lanes);
          auto readNoise = [&](auto& s) {
            if (tukey) {
              noise[l] = (read ? desc_.readNoise_e * tukeyLambdaVariate(desc_.tukeyLambda, tukeyInvStd_, s) : 0.0) +
                         (postRead ? postSigma_e * zigguratNormal(s, zig) : 0.0);
            } else if (gaussian) {
              noise[l] = sigma * zigguratNormal(s, zig);
            }
          };
          if (kMode == kLater && (scalarLanes >> l & 1u)) {  // from the stream's start: blocks 0 and 1 are not here
            Sampler s(frameSeed, rowKey + static_cast<uint64_t>(in.x[l]), kTemporalStream);
            e0[l] = poissonVariate(in.total[l], s);
            readNoise(s);
            continue;
          }
          PrefetchedStream s = stream(l);
          if (scalarLanes >> l & 1u) e0[l] = poissonVariate(in.total[l], s);
          else s.skip(kBaseWords + at[l]);
          readNoise(s);
        }
        // The chain on from the count, lane by lane alike: DSNU, the well, the response's
        // compression, read noise, row and column offsets, gain, black level, ADC (round to the
        // nearest code and clip to [0, 2^bits − 1]). A stuck pixel reads its code whatever it
        // collected; a pixel is counted saturated when its well or its ADC is full.
        double code[kLanes];
        int64_t clipped[kLanes];
        // The operands as values here: read through the closure's references inside a select,
        // a load would be conditional, and the loop would not vectorise.
        const double FW = fullWell, cap = wellCap, bpw = betaPerWell, offset = rowOffset, gainK = K, blackDn = black,
                     stuckCode = stuckDn, topCode = maxDn;
        for (int l = 0; l < kLanes; ++l) {
          const double withDsnu = e0[l] + static_cast<double>(in.dsnu[l]);
          const int64_t sat = full[l] | static_cast<int64_t>(withDsnu >= cap);
          double e = sat ? FW : withDsnu;
          e = e > 0.0 ? e * (1.0 - bpw * e) : e;
          e += noise[l] + (offset + static_cast<double>(in.col[l]));
          const double rounded = std::rint(gainK * e + blackDn);  // the rounding mode is to nearest
          const double y_dn = in.stuck[l] ? stuckCode : rounded;
          code[l] = std::min(std::max(y_dn, 0.0), topCode);
          clipped[l] = sat | static_cast<int64_t>(y_dn >= topCode);
        }
        uint32_t clippedHere = 0;
        if constexpr (kDefer) {  // the group's pixels are consecutive
          uint16_t* const out = dn + in.x[0];
#if defined(__AVX512F__)
          if (n == kLanes) {  // the 16 codes (integers in [0, 2^16 − 1]) as one store; the count by a mask
            const __m512i codes = _mm512_inserti64x4(_mm512_castsi256_si512(_mm512_cvttpd_epi32(_mm512_loadu_pd(code))),
                                                     _mm512_cvttpd_epi32(_mm512_loadu_pd(code + 8)), 1);
            _mm256_storeu_si256(reinterpret_cast<__m256i*>(out), _mm512_cvtepi32_epi16(codes));
            const __m512i zero = _mm512_setzero_si512();
            const uint32_t clippedLanes =
                _mm512_cmpneq_epi64_mask(_mm512_loadu_si512(clipped), zero) |
                static_cast<uint32_t>(_mm512_cmpneq_epi64_mask(_mm512_loadu_si512(clipped + 8), zero)) << 8;
            deferred = deferredHere;
            return static_cast<uint32_t>(std::popcount(clippedLanes & ~deferredHere));
          }
#endif
          for (int l = 0; l < n; ++l) {
            out[l] = static_cast<uint16_t>(code[l]);
            clippedHere += static_cast<uint32_t>(clipped[l]);
          }
        } else {
          for (int l = 0; l < n; ++l) {
            dn[in.x[l]] = static_cast<uint16_t>(code[l]);
            clippedHere += static_cast<uint32_t>(clipped[l]);
          }
        }
        for (uint32_t d = deferredHere; d; d &= d - 1) clippedHere -= static_cast<uint32_t>(clipped[std::countr_zero(d)]);
        deferred = deferredHere;
        return clippedHere;
      };
      // The first `count` (≤ 16) pixels deferred by the row's groups, drawn as a group of their
      // own (each from its own stream, so the grouping changes nothing); those its two trials
      // leave open wait for two more (drawLater).
      auto drawLater = [&](int count) __attribute__((noinline)) {
        GroupBlocks blocks;
        blocks.seedLo = static_cast<uint32_t>(frameSeed);
        blocks.seedHi = static_cast<uint32_t>(frameSeed >> 32);
        blocks.base = 2;
        LaneInputs in;
        laterStill.take(count, in, nullptr);
        for (int l = 0; l < kLanes; ++l) {
          const uint64_t key = rowKey + static_cast<uint64_t>(in.x[l]);
          blocks.ctr[0][l] = static_cast<uint32_t>(key);
          blocks.ctr[1][l] = static_cast<uint32_t>(key >> 32);
          blocks.ctr[2][l] = kTemporalStream;
        }
        blocks.make(2, blocks.b0);
        blocks.make(3, blocks.b1);
        blocks.haveSecond = true;
        uint32_t none = 0;
        clippedInRow += finish(Mode<kLater>{}, blocks, in, count, none);
      };
      auto drawDeferred = [&](int count) __attribute__((noinline)) {
        GroupBlocks blocks;
        blocks.seedLo = static_cast<uint32_t>(frameSeed);
        blocks.seedHi = static_cast<uint32_t>(frameSeed >> 32);
        LaneInputs in;
        later.take(count, in, &blocks);
        for (int l = 0; l < kLanes; ++l) {
          const uint64_t key = rowKey + static_cast<uint64_t>(in.x[l]);
          blocks.ctr[0][l] = static_cast<uint32_t>(key);
          blocks.ctr[1][l] = static_cast<uint32_t>(key >> 32);
          blocks.ctr[2][l] = kTemporalStream;
          blocks.ctr[3][l] = 0u;
        }
        blocks.haveSecond = true;
        uint32_t open = 0;
        clippedInRow += finish(Mode<kTrials>{}, blocks, in, count, open);
        for (; open; open &= open - 1) laterStill.put(in, std::countr_zero(open), nullptr);
        if (laterStill.count >= kLanes) drawLater(kLanes);
      };
      // (The group's body out of line: inlined into the row loop, GCC 12 spilled more and every
      // regime ran 10–15 % slower, bench/RESULTS.md of 2026-12-24.)
      forEachGroup(frameSeed, kTemporalStream, rowKey, width_, [&](int x0, int n, GroupBlocks& blocks) __attribute__((noinline)) {
        // Each lane's inputs; then the chain (finish); then the lanes it defers put aside.
        LaneInputs in;
        double own[kLanes];
        float prnuL[kLanes];  // each lane's PRNU
        int64_t hot[kLanes], dead[kLanes];   // 64-bit flags beside the doubles, for the vectoriser
        // Lanes past the row repeat its last pixel and are not written.
        if (defects) {
          uint8_t defectL[kLanes];
          loadLanes(defects, x0, n, defectL);
          for (int l = 0; l < kLanes; ++l) {
            hot[l] = defectL[l] == kHot;
            in.stuck[l] = defectL[l] == kStuck;
            dead[l] = defectL[l] == kDead;
          }
        } else {
          for (int l = 0; l < kLanes; ++l) hot[l] = in.stuck[l] = dead[l] = 0;
        }
        if (dsnu) loadLanes(dsnu, x0, n, in.dsnu);
        else std::fill(in.dsnu, in.dsnu + kLanes, 0.0f);
        if (rowCol) loadLanes(colOff.data(), x0, n, in.col);
        else std::fill(in.col, in.col + kLanes, 0.0f);
        if (prnu) loadLanes(prnu, x0, n, prnuL);
        else std::fill(prnuL, prnuL + kLanes, 1.0f);
        for (int l = 0; l < kLanes; ++l) in.x[l] = x0 + std::min(l, n - 1);
        // Each pixel's own mean (the means given, else from its bands), or with crosstalk what it
        // collects (the means given are not used: collect computes its own).
        if (!collected.empty()) loadLanes(collected.data() + row, x0, n, own);
        else if (ownOf) loadLanes(ownOf + row, x0, n, own);
        else ownMeans(Erow, bands, x0, n, wEven, wOdd, own);
        {
          const double darkE = darkElectrons_, hotE = hotElectrons, above = clipAbove;
          const bool scale = collected.empty();  // PRNU scales the photo-response, for the noise draw only
          for (int l = 0; l < kLanes; ++l) {
            const double o = scale && dead[l] ? 0.0 : own[l];
            own[l] = o;
            const double mu = scale ? o * static_cast<double>(prnuL[l]) : o;
            // Photo- and dark electrons: independent Poisson counts, so one Poisson of their
            // summed mean (or, shot noise off, the expectation). None drawn where the well is
            // certainly full.
            in.total[l] = mu + (darkE + (hot[l] ? hotE : 0.0));
            in.drawMean[l] = in.total[l] < above ? in.total[l] : 0.0;
          }
        }
        if (meanElectrons)  // expected electrons before temporal noise and PRNU
          for (int l = 0; l < n; ++l) {
            const size_t p = row + static_cast<size_t>(x0 + l);
            (*meanElectrons)[p] = static_cast<float>((collected.empty() ? own[l] : collectedMean[p]) + darkElectrons_ +
                                                     (hot[l] ? hotElectrons : 0.0));
          }
        uint32_t deferred = 0;
        clippedInRow += finish(Mode<kSqueeze>{}, blocks, in, n, deferred);
        for (; deferred; deferred &= deferred - 1) later.put(in, std::countr_zero(deferred), &blocks);
        if (later.count >= kLanes) drawDeferred(kLanes);
      });
      if (later.count > 0) drawDeferred(later.count);
      if (laterStill.count > 0) drawLater(laterStill.count);
      clippedPerRow[y] = clippedInRow;
    }
  };
  if (usableThreads(threads) == 1) rows(tbb::blocked_range<int>(0, height_));  // one thread: no tasks
  else arena.execute([&] { tbb::parallel_for(tbb::blocked_range<int>(0, height_, 8), rows); });
  for (uint32_t c : clippedPerRow) f.saturated += c;
  return f;
}

}  // namespace camsim
