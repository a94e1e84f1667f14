#include "optics/diffraction.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <opencv2/core.hpp>

namespace camsim {

namespace {
constexpr double kPi = 3.14159265358979323846;

// The asymptotic series of J₁ (Abramowitz & Stegun 9.2.5, 9.2.9–10 with μ = 4):
// J₁(x) ≈ √(2/(πx))·(P cos χ − Q sin χ), χ = x − 3π/4, P = 1 + 15/(128x²), Q = 3/(8x) − 105/(1024x³);
// beyond x = 60 the next terms are below 10⁻⁷ relative.
void besselJ1Asymptotic(double x, double& P, double& Q) {
  const double ix = 1.0 / x, ix2 = ix * ix;
  P = 1.0 + 15.0 / 128.0 * ix2;
  Q = ix * (3.0 / 8.0 - 105.0 / 1024.0 * ix2);
}

// The Airy pattern [2J₁(x)/x]² from the asymptotic series (x ≥ 60).
double airyTailExact(double x) {
  double P, Q;
  besselJ1Asymptotic(x, P, Q);
  const double chi = x - 0.75 * kPi;
  const double j1 = std::sqrt(2.0 / (kPi * x)) * (P * std::cos(chi) - Q * std::sin(chi));
  const double a = 2.0 * j1 / x;
  return a * a;
}

// Its average over a ring period (cos² → ½): 4(P² + Q²)/(πx³).
double airyTailMean(double x) {
  double P, Q;
  besselJ1Asymptotic(x, P, Q);
  return 4.0 * (P * P + Q * Q) / (kPi * x * x * x);
}

// A regular polygon of unit equal-area radius (area π): vertices, edge midpoints and vectors.
struct Polygon {
  std::vector<double> mx, my, dx, dy, nx, ny, len;
  explicit Polygon(const StopShape& s) {
    const int n = s.blades;
    const double rho = std::sqrt(2.0 * kPi / (n * std::sin(2.0 * kPi / n)));
    for (int j = 0; j < n; ++j) {
      const double a0 = s.rotation_rad + 2.0 * kPi * j / n, a1 = a0 + 2.0 * kPi / n;
      const double ax = rho * std::cos(a0), ay = rho * std::sin(a0), bx = rho * std::cos(a1), by = rho * std::sin(a1);
      const double ex = bx - ax, ey = by - ay, l = std::hypot(ex, ey);
      mx.push_back(0.5 * (ax + bx));
      my.push_back(0.5 * (ay + by));
      dx.push_back(ex);
      dy.push_back(ey);
      nx.push_back(ey / l);  // outward for counter-clockwise vertices
      ny.push_back(-ex / l);
      len.push_back(l);
    }
  }
  // |P̂(k)|² of the polygon's indicator, by the divergence theorem: with ∇·(ik/|k|²·e^{−ik·u}) =
  // e^{−ik·u}, P̂(k) = (i/|k|²)·Σ_edges (k·n)·L·e^{−ik·m}·sinc(k·d/2).
  double transform2(double kx, double ky) const {
    const double k2 = kx * kx + ky * ky;
    if (k2 < 1e-8) return kPi * kPi;  // P̂(0) = area; the series' cancellation is below 10⁻⁸ here
    double re = 0.0, im = 0.0;
    for (size_t j = 0; j < mx.size(); ++j) {
      const double kn = kx * nx[j] + ky * ny[j];
      const double h = 0.5 * (kx * dx[j] + ky * dy[j]);
      const double sinc = std::abs(h) < 1e-8 ? 1.0 : std::sin(h) / h;
      const double ph = kx * mx[j] + ky * my[j];
      const double w = kn * len[j] * sinc;
      re += w * std::cos(ph);
      im -= w * std::sin(ph);
    }
    return (re * re + im * im) / (k2 * k2);
  }
};

}  // namespace

double airyPsf(double r, double lambda, double N) {
  const double ln = lambda * N;
  const double x = kPi * r / ln;
  const double a = x < 1e-8 ? 1.0 : 2.0 * std::cyl_bessel_j(1.0, x) / x;
  return kPi / (4.0 * ln * ln) * a * a;
}

double stopPsf(double x, double y, double lambda, double N, const StopShape& stop) {
  if (stop.blades < 3) return airyPsf(std::hypot(x, y), lambda, N);
  const Polygon p(stop);
  const double s = kPi / (lambda * N);
  return p.transform2(s * x, s * y) / (kPi * 4.0 * lambda * lambda * N * N);
}

int airyRadius99(double lambda, double N, double pitch) {
  return std::max(2, static_cast<int>(std::ceil(63.7 * lambda * N / kPi / pitch)));
}

int diffractionKernelRadius(double lambda, double N, double pitch, const StopShape& stop, int W, int H) {
  const int core = airyRadius99(lambda, N, pitch);
  const int tail = (stop.blades >= 3 ? 4 : 10) * core;
  const int diagonal = static_cast<int>(std::ceil(std::hypot(W, H)));
  return std::max(2, std::min(tail, diagonal));
}

DiffractionKernel diffractionKernel(double lambda, double N, double px, double py, const StopShape& stop, int radius) {
  DiffractionKernel K;
  K.radius = radius;
  const int side = 2 * radius + 1;
  K.k.assign(static_cast<size_t>(side) * side, 0.0f);
  const bool polygon = stop.blades >= 3;
  const Polygon poly = polygon ? Polygon(stop) : Polygon(StopShape{3, 0.0});
  const double ln = lambda * N, scale = kPi / ln;  // x = π·r/(λN)
  const double norm = polygon ? 1.0 / (kPi * 4.0 * ln * ln) : kPi / (4.0 * ln * ln);
  const double pmin = std::min(px, py), pmax = std::max(px, py);
  const double coreRadius_m = (airyRadius99(lambda, N, pmin) + 1) * pmin;
  const double disc = 2.44 * ln;  // diameter of the central disc
  auto exact = [&](double x, double y) {
    ++K.exactEvaluations;
    if (polygon) return norm * poly.transform2(scale * x, scale * y);
    const double u = scale * std::hypot(x, y);
    const double a = u < 1e-8 ? 1.0 : 2.0 * std::cyl_bessel_j(1.0, u) / u;
    return norm * a * a;
  };
  double sum = 0.0;
  for (int j = -radius; j <= radius; ++j)
    for (int i = -radius; i <= radius; ++i) {
      const double dist = std::hypot(i * px, j * py);
      int sub;
      double s = 0.0;
      if (dist <= coreRadius_m) {
        // The core: fine supersampling where the pattern changes fast, coarser outside.
        sub = dist < 2.0 * disc + 2.0 * pmax ? 16 : 4;
        for (int b = 0; b < sub; ++b)
          for (int a = 0; a < sub; ++a)
            s += exact((i - 0.5 + (a + 0.5) / sub) * px, (j - 0.5 + (b + 0.5) / sub) * py);
      } else if (polygon) {
        sub = std::clamp(static_cast<int>(std::ceil(2.0 * pmax / ln)), 2, 6);
        for (int b = 0; b < sub; ++b)
          for (int a = 0; a < sub; ++a)
            s += exact((i - 0.5 + (a + 0.5) / sub) * px, (j - 0.5 + (b + 0.5) / sub) * py);
      } else {
        // The Airy tail: rings one λN apart. A pixel spanning two or more holds their mean;
        // otherwise the asymptotic pattern itself, sampled a few times per ring.
        const bool mean = pmax >= 2.0 * ln;
        sub = mean ? 2 : std::clamp(static_cast<int>(std::ceil(4.0 * pmax / ln)), 2, 8);
        for (int b = 0; b < sub; ++b)
          for (int a = 0; a < sub; ++a) {
            const double u = scale * std::hypot((i - 0.5 + (a + 0.5) / sub) * px, (j - 0.5 + (b + 0.5) / sub) * py);
            s += norm * (mean ? airyTailMean(u) : airyTailExact(u));
          }
      }
      const double e = s / (sub * sub) * px * py;  // energy falling on this pixel
      K.k[static_cast<size_t>(j + radius) * side + (i + radius)] = static_cast<float>(e);
      sum += e;
    }
  K.energy = sum;
  return K;
}

namespace {

// The kernel holds the PSF integrated over each pixel, but the image it blurs has already been
// integrated over the pixels by the sample loop: convolving the two would count the pixel
// aperture twice (an edge's SFR would fall by another sinc f, 6 % at 0.2 cy/px). So the kernel
// is sharpened by the inverse of a pixel box, 1/sinc f = x/sin x with x = πf, written as the
// arcsine series in u² = sin²(πf) that it is — asin(u)/u = 1 + u²/6 + 3u⁴/40 + 5u⁶/112 +
// 35u⁸/1152 + … — cut after the u⁸ term: a 9-tap filter per axis, exact to 10⁻⁴ below
// 0.2 cy/px, 0.1 % at 0.25, 1.6 % low at 0.35 and 16 % low at Nyquist, where the series is slow.
// Negative values it leaves in the kernel's dark rings are set to zero and the kernel rescaled
// to its energy before, so the stage keeps irradiance non-negative and conserves power.
std::array<double, 9> inverseBoxTaps() {
  static const double kSeries[5] = {1.0, 1.0 / 6.0, 3.0 / 40.0, 5.0 / 112.0, 35.0 / 1152.0};
  std::array<double, 9> taps{};
  const int M = 64;  // exact for a trigonometric polynomial of degree 4
  for (int n = -4; n <= 4; ++n) {
    double acc = 0.0;
    for (int m = 0; m < M; ++m) {
      const double f = (m + 0.5) / M - 0.5, u2 = std::pow(std::sin(kPi * f), 2);
      double c = 0.0, p = 1.0;
      for (double a : kSeries) c += a * p, p *= u2;
      acc += c * std::cos(2.0 * kPi * f * n);
    }
    taps[n + 4] = acc / M;
  }
  return taps;
}

std::vector<float> withoutTheSecondPixelBox(const DiffractionKernel& K) {
  static const std::array<double, 9> c = inverseBoxTaps();
  const int r = K.radius, side = 2 * r + 1;
  std::vector<double> rows(K.k.size(), 0.0), both(K.k.size(), 0.0);
  for (int j = 0; j < side; ++j)
    for (int i = 0; i < side; ++i) {
      double acc = 0.0;
      for (int t = -4; t <= 4; ++t)
        if (i + t >= 0 && i + t < side) acc += c[t + 4] * K.k[static_cast<size_t>(j) * side + i + t];
      rows[static_cast<size_t>(j) * side + i] = acc;
    }
  double sum = 0.0;
  for (int j = 0; j < side; ++j)
    for (int i = 0; i < side; ++i) {
      double acc = 0.0;
      for (int t = -4; t <= 4; ++t)
        if (j + t >= 0 && j + t < side) acc += c[t + 4] * rows[static_cast<size_t>(j + t) * side + i];
      both[static_cast<size_t>(j) * side + i] = std::max(0.0, acc);
      sum += both[static_cast<size_t>(j) * side + i];
    }
  std::vector<float> out(K.k.size());
  const double scale = sum > 0.0 ? K.energy / sum : 0.0;
  for (size_t p = 0; p < out.size(); ++p) out[p] = static_cast<float>(both[p] * scale);
  return out;
}

}  // namespace

DiffractionReport applyDiffraction(std::vector<float>& E, int W, int H, const WavelengthGrid& grid, double N, double px,
                                   double py, const StopShape& stop, int sensorW, int sensorH) {
  DiffractionReport rep;
  const int bands = grid.bands();
  for (int b = 0; b < bands; ++b) {
    const double lambda = grid.centre_nm(b) * 1e-9;
    const int r = diffractionKernelRadius(lambda, N, std::min(px, py), stop, sensorW, sensorH);
    const DiffractionKernel K = diffractionKernel(lambda, N, px, py, stop, r);
    rep.kernelRadius_px = std::max(rep.kernelRadius_px, r);
    rep.minKernelEnergy = std::min(rep.minKernelEnergy, K.energy);
    const int side = 2 * r + 1;
    const std::vector<float> k = withoutTheSecondPixelBox(K);
    // Offsets of W or more columns (H rows) join no two pixels of the frame: the kernel part
    // that matters reaches rx, ry; padding by that much keeps the circular convolution from
    // wrapping light around the frame.
    const int rx = std::min(r, W - 1), ry = std::min(r, H - 1);
    const int Wp = cv::getOptimalDFTSize(W + rx), Hp = cv::getOptimalDFTSize(H + ry);
    cv::Mat img = cv::Mat::zeros(Hp, Wp, CV_32F), ker = cv::Mat::zeros(Hp, Wp, CV_32F);
    for (int y = 0; y < H; ++y)
      for (int x = 0; x < W; ++x) img.at<float>(y, x) = E[(static_cast<size_t>(y) * W + x) * bands + b];
    // The kernel's centre at (0, 0), wrapped, so the circular convolution is centred.
    for (int j = -ry; j <= ry; ++j)
      for (int i = -rx; i <= rx; ++i)
        ker.at<float>((j + Hp) % Hp, (i + Wp) % Wp) = k[static_cast<size_t>(j + r) * side + (i + r)];
    cv::Mat fi, fk, prod, out;
    cv::dft(img, fi, 0, H);
    cv::dft(ker, fk);
    cv::mulSpectrums(fi, fk, prod, 0);
    cv::idft(prod, out, cv::DFT_SCALE | cv::DFT_REAL_OUTPUT, H);
    // FFT round-off leaves values of order 1e-7 of the peak around zero; irradiance is ≥ 0.
    for (int y = 0; y < H; ++y)
      for (int x = 0; x < W; ++x) E[(static_cast<size_t>(y) * W + x) * bands + b] = std::max(0.0f, out.at<float>(y, x));
  }
  return rep;
}

}  // namespace camsim
