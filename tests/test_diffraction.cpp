// Diffraction: the Airy pattern's first zero sits at 1.22·λ·N, its energy sums to 1, and the FFT
// convolution conserves the focal-plane power while spreading a point into the sampled PSF.
#include <gtest/gtest.h>

#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <complex>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <numeric>

#include "core/units.h"
#include "optics/diffraction.h"
#include "sim/exr_io.h"
#include "sim/pipeline.h"
#include "test_util.h"

namespace fs = std::filesystem;

namespace camsim {

TEST(Airy, FirstZeroAtOnePointTwoTwoLambdaNWithinOneSample) {
  const double lambda = 550e-9, N = 16.0, pitch = 1e-6;
  // The continuous pattern vanishes at the first zero of J₁ (3.8317), r = 1.21967·λN.
  const double r0 = 3.831705970 / 3.14159265358979 * lambda * N;
  EXPECT_LT(airyPsf(r0, lambda, N), 1e-9 * airyPsf(0.0, lambda, N));
  const int radius = airyRadius99(lambda, N, pitch);
  const std::vector<float> k = diffractionKernel(lambda, N, pitch, pitch, StopShape{}, radius).k;
  const int side = 2 * radius + 1;
  const float* row = &k[static_cast<size_t>(radius) * side + radius];  // centre, stepping +x
  int first = 1;
  while (first < radius && row[first + 1] < row[first]) ++first;
  EXPECT_LE(std::abs(first * pitch - 1.22 * lambda * N), pitch) << "first minimum at sample " << first;
}

TEST(Airy, KernelHoldsTheEncircledEnergyItsRadiusHolds) {
  // Not renormalised: a kernel holds what the continuous pattern puts on it. Reference: the
  // encircled energy 1 − J₀²(x) − J₁²(x) (Rayleigh), x = πr/(λN), with std::cyl_bessel_j; a
  // square kernel of half-side r holds a little more than the inscribed disc and less than the
  // circumscribed one. 99 % at the core radius, ≈ 99.9 % with the 10× tail.
  auto ee = [](double x) {
    const double j0 = std::cyl_bessel_j(0.0, x), j1 = std::cyl_bessel_j(1.0, x);
    return 1.0 - j0 * j0 - j1 * j1;
  };
  for (double N : {2.0, 8.0}) {
    const double lambda = 600e-9, pitch = 2e-6, ln = lambda * N;
    for (int mult : {1, 10}) {
      const int r = mult * airyRadius99(lambda, N, pitch);
      const DiffractionKernel K = diffractionKernel(lambda, N, pitch, pitch, StopShape{}, r);
      const double inner = ee(M_PI * (r + 0.5) * pitch / ln), outer = ee(M_PI * (r + 0.5) * pitch * std::sqrt(2.0) / ln);
      EXPECT_GT(K.energy, inner - 2e-4) << "N " << N << " r " << r;
      EXPECT_LT(K.energy, outer + 2e-4) << "N " << N << " r " << r;
      EXPECT_NEAR(std::accumulate(K.k.begin(), K.k.end(), 0.0), K.energy, 1e-6);
    }
  }
}

TEST(Airy, ConvolutionConservesPowerAndSpreadsAPointIntoThePsf) {
  const int W = 96, H = 80;
  const WavelengthGrid grid(540.0, 560.0, 1);
  std::vector<float> E(W * H, 0.0f);
  E[40 * W + 48] = 1000.0f;
  const DiffractionReport rep = applyDiffraction(E, W, H, grid, 8.0, 3e-6, 3e-6, StopShape{}, W, H);
  double total = 0.0;
  for (float e : E) {
    ASSERT_GE(e, 0.0f);
    total += e;
  }
  // What lands on the frame: the kernel's energy within it (the tail beyond the frame is lost).
  const int radius = rep.kernelRadius_px;
  const std::vector<float> k = diffractionKernel(550e-9, 8.0, 3e-6, 3e-6, StopShape{}, radius).k;
  const int side = 2 * radius + 1;
  double onFrame = 0.0;
  for (int j = -radius; j <= radius; ++j)
    for (int i = -radius; i <= radius; ++i)
      if (48 + i >= 0 && 48 + i < W && 40 + j >= 0 && 40 + j < H) onFrame += k[static_cast<size_t>(j + radius) * side + i + radius];
  EXPECT_NEAR(total, 1000.0 * onFrame, 1.0);  // 0.1 %: the pixel-box correction moves light, keeps its sum
  EXPECT_GT(onFrame, 0.99);
  // The pixel was already integrated over its area, so the stage applies the PSF alone: the
  // line spread (the frame summed over its rows) has the circular pupil's closed-form MTF
  // (2/π)(acos s − s√(1 − s²)), s = f·λN/p, cutoff 0.68 cy/px here; below 1 − 0.68 cy/px no
  // alias folds in. The kernel's tail beyond the frame (1 − onFrame = 0.6 %) is missing from
  // the DC but, spread over tens of pixels, hardly from f ≥ 1/W: the closed form over onFrame.
  // 0.005 (measured at most 0.0042, at 0.3 cy/px): the inverse box's series (10⁻⁴ below 0.2
  // cy/px, 0.1 % at 0.25, 0.6 % at 0.3) and the kernel's dark rings set to zero (the pixel-box
  // correction rings there) take a little off the high frequencies.
  std::vector<double> lsf(W, 0.0);
  for (int y = 0; y < H; ++y)
    for (int x = 0; x < W; ++x) lsf[x] += E[y * W + x];
  double dc = 0.0;
  for (double v : lsf) dc += v;
  for (int m = 1; m <= 30; ++m) {
    const double f = static_cast<double>(m) / W;  // cycles per pixel
    std::complex<double> acc = 0.0;
    for (int x = 0; x < W; ++x) acc += lsf[x] * std::polar(1.0, -2.0 * units::kPi * f * (x - 48));
    const double s = f * 550e-9 * 8.0 / 3e-6;
    const double mtf = 2.0 / units::kPi * (std::acos(s) - s * std::sqrt(1.0 - s * s));
    EXPECT_NEAR(std::abs(acc) / dc, mtf / onFrame, 0.005) << "f = " << f << " cy/px";
  }
}

}  // namespace camsim

namespace camsim {

TEST(Airy, DiffractionIsAStageOnlyWhenAskedFor) {
  const std::string base = R"(
render: {spp: 2, max_bounces: 0}
camera: {position_m: [0, 0, 1], look_at_m: [0, 0, 0], up: [0, 1, 0], f_number: 11}
sensor: {resolution_px: [48, 36], pixel_pitch_um: 2, enabled: false}
materials: {c: {type: lambert, albedo: {checker: {a: 0.9, b: 0.05, square_size_m: 0.0005}}}}
objects: [{shape: rectangle, size_m: [1, 1], material: c}]
lights: [{type: environment, radiance_W_per_sr_m2: 1}]
output: {preview_png: false}
)";
  auto run = [&](bool on) {
    const fs::path d = fs::temp_directory_path() / ("camsim_diff_" + std::to_string(::getpid()) + (on ? "_on" : "_off"));
    fs::remove_all(d);
    Config cfg = test::configFrom(base);
    cfg.camera.diffraction = on;
    RunOptions opts;
    opts.outDir = d.string();
    runRender(cfg, opts);
    std::ifstream mf(d / "metadata.json");
    const auto m = nlohmann::json::parse(mf);
    bool stage = false;
    for (const auto& s : m["stages"]) stage |= s["stage"] == "diffraction";
    EXPECT_EQ(stage, on);
    return readExr((d / "irradiance.exr").string()).channels.at("E.b00");
  };
  const std::vector<float> sharp = run(false), blurred = run(true);
  // f/11 at 555 nm: the Airy core (2.44λN = 15 µm) spans several 2 µm pixels, so the checker's
  // contrast drops; the mean over the frame (minus the border band the PSF spills over) stays.
  auto contrast = [](const std::vector<float>& v) {
    const auto [lo, hi] = std::minmax_element(v.begin(), v.end());
    return (*hi - *lo) / (*hi + *lo);
  };
  EXPECT_LT(contrast(blurred), 0.8 * contrast(sharp));
  double ms = 0, mb = 0;
  for (int y = 10; y < 26; ++y)
    for (int x = 10; x < 38; ++x) {
      ms += sharp[y * 48 + x];
      mb += blurred[y * 48 + x];
    }
  EXPECT_NEAR(mb / ms, 1.0, 0.05);
}

}  // namespace camsim

namespace camsim {
namespace {

// The Fourier transform of a regular n-gon of unit equal-area radius, P̂(k) = ∫∫ e^{−ik·u} d²u,
// by Gauss–Legendre quadrature over its n triangles (centre, v_j, v_j+1), each mapped from the
// unit square (Duffy) — separate from camsim's edge-sum formula.
double polygonTransform2ByQuadrature(int n, double rot, double kx, double ky) {
  static std::vector<double> x, w;
  if (x.empty()) {
    // 48-point Gauss–Legendre nodes on [0, 1] by Newton's method on P₄₈.
    const int m = 48;
    for (int i = 0; i < m; ++i) {
      double t = std::cos(M_PI * (i + 0.75) / (m + 0.5)), dp = 0.0;
      for (int it = 0; it < 100; ++it) {
        double p0 = 1.0, p1 = t;
        for (int k = 2; k <= m; ++k) {
          const double p2 = ((2.0 * k - 1.0) * t * p1 - (k - 1.0) * p0) / k;
          p0 = p1;
          p1 = p2;
        }
        dp = m * (t * p1 - p0) / (t * t - 1.0);
        const double dt = p1 / dp;
        t -= dt;
        if (std::abs(dt) < 1e-15) break;
      }
      x.push_back(0.5 * (1.0 - t));
      w.push_back(1.0 / ((1.0 - t * t) * dp * dp));  // = 2/((1−t²)P'²) / 2 on [0, 1]
    }
  }
  const double rho = std::sqrt(2.0 * M_PI / (n * std::sin(2.0 * M_PI / n)));
  double re = 0.0, im = 0.0;
  for (int j = 0; j < n; ++j) {
    const double a0 = rot + 2 * M_PI * j / n, a1 = a0 + 2 * M_PI / n;
    const double ax = rho * std::cos(a0), ay = rho * std::sin(a0), bx = rho * std::cos(a1), by = rho * std::sin(a1);
    const double jac = std::abs(ax * by - ay * bx);  // twice the triangle's area
    for (size_t p = 0; p < x.size(); ++p)
      for (size_t q = 0; q < x.size(); ++q) {
        // u = s·(a + t(b − a)), s, t ∈ [0, 1]; d²u = s·jac ds dt.
        const double s = x[p], t = x[q];
        const double ux = s * (ax + t * (bx - ax)), uy = s * (ay + t * (by - ay));
        const double ph = kx * ux + ky * uy, wt = w[p] * w[q] * s * jac;
        re += wt * std::cos(ph);
        im -= wt * std::sin(ph);
      }
  }
  return re * re + im * im;
}

}  // namespace

TEST(PolygonStop, PsfIsTheSquaredTransformOfTheStop) {
  // stopPsf = |P̂(k)|²/(π·4λ²N²), k = π(x, y)/(λN): checked against quadrature of the Fourier
  // integral for 5 and 6 blades, at the centre, along the spikes and between them.
  const double lambda = 550e-9, N = 4.0, s = M_PI / (lambda * N);
  for (int n : {5, 6}) {
    const StopShape stop{n, 0.3};
    for (double kr : {0.0, 1.5, 4.0, 9.0, 17.0}) {
      for (double phi : {0.0, 0.3 + M_PI / n, 1.0, 2.5}) {
        const double kx = kr * std::cos(phi), ky = kr * std::sin(phi);
        const double ref = polygonTransform2ByQuadrature(n, 0.3, kx, ky) / (M_PI * 4 * lambda * lambda * N * N);
        const double got = stopPsf(kx / s, ky / s, lambda, N, stop);
        EXPECT_NEAR(got, ref, 1e-7 * stopPsf(0, 0, lambda, N, stop)) << n << " blades, k " << kr << " at " << phi;
      }
    }
    // The peak equals the equal-area circle's: π/(4(λN)²).
    EXPECT_NEAR(stopPsf(0, 0, lambda, N, stop) / airyPsf(0, lambda, N), 1.0, 1e-12);
  }
}

TEST(PolygonStop, SpikesRunAcrossTheEdgesAndManyBladesGiveTheAiryPattern) {
  // An edge's transform falls as 1/k along its normal and as 1/k² elsewhere: the PSF has spikes
  // normal to the edges (6 for a hexagon, 10 for a pentagon: each edge's and its opposite
  // direction). At k = 40 a spike is far brighter than the directions between.
  const double lambda = 550e-9, N = 4.0, s = M_PI / (lambda * N);
  for (int n : {5, 6}) {
    const StopShape stop{n, 0.0};
    const double normal = M_PI / n;  // the first edge's outward normal: between vertices 0 and 1
    double spike = 0, between = 0;
    // Averaged over a ring period, so the fringes' zeros do not decide.
    for (int i = 0; i < 64; ++i) {
      const double k = 40.0 + M_PI * i / 64.0;
      spike += stopPsf(k * std::cos(normal) / s, k * std::sin(normal) / s, lambda, N, stop);
      const double off = normal + M_PI / (2 * n);
      between += stopPsf(k * std::cos(off) / s, k * std::sin(off) / s, lambda, N, stop);
    }
    EXPECT_GT(spike, 30.0 * between) << n << " blades";
  }
  // 64 blades: within 1 % of the Airy peak of the circle's kernel, pixel by pixel.
  const int r = airyRadius99(550e-9, 4.0, 1e-6);
  const DiffractionKernel c = diffractionKernel(550e-9, 4.0, 1e-6, 1e-6, StopShape{}, r);
  const DiffractionKernel p = diffractionKernel(550e-9, 4.0, 1e-6, 1e-6, StopShape{64, 0.0}, r);
  const float peak = *std::max_element(c.k.begin(), c.k.end());
  double worst = 0;
  for (size_t i = 0; i < c.k.size(); ++i) worst = std::max(worst, static_cast<double>(std::abs(c.k[i] - p.k[i])));
  EXPECT_LT(worst, 0.01 * peak);
  // A hexagon's kernel holds about the circle's energy at 4× the core radius.
  const DiffractionKernel hex =
      diffractionKernel(550e-9, 4.0, 2e-6, 2e-6, StopShape{6, 0.0}, diffractionKernelRadius(550e-9, 4.0, 2e-6, StopShape{6, 0.0}, 4000, 3000));
  EXPECT_GT(hex.energy, 0.99);
  EXPECT_LT(hex.energy, 1.0);
}

}  // namespace camsim
