// The sensor stage against EMVA 1288 (Release 4.0 Linear): photon count, the linear mean and
// variance model, photon-transfer recovery of K, σd and η, fixed-pattern noise, clipping,
// extremes, and the Poisson sampler behind it all.
#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <tuple>
#include <cmath>
#include <numeric>
#include <vector>

#include "core/sampler.h"
#include "core/random_variates.h"
#include "sensor/sensor.h"
#include "test_util.h"

namespace camsim {
namespace {

// One narrow band at 550 nm: the irradiance is effectively monochromatic.
const WavelengthGrid kLine(549.5, 550.5, 1);
constexpr double kPitch = 5e-6, kArea = kPitch * kPitch;

SensorDesc testSensor() {
  SensorDesc d;
  d.qe = {Spectrum::constant(0.5)};
  d.exposureTime_s = 1e-3;
  d.readNoise_e = 4.0;
  d.darkCurrent_e_per_s = 20000.0;  // 20 e⁻ in 1 ms
  d.fullWell_e = 6000.0;
  d.systemGain_DN_per_e = 0.5;
  d.adcBits = 12;
  d.blackLevel_DN = 100.0;
  return d;
}

struct Stats {
  double mean, var;
};
Stats stats(const std::vector<uint16_t>& a) {
  double m = 0.0;
  for (uint16_t v : a) m += v;
  m /= a.size();
  double s = 0.0;
  for (uint16_t v : a) s += (v - m) * (v - m);
  return {m, s / (a.size() - 1)};
}
// EMVA 1288: the temporal variance from a pair of frames, var(y_A − y_B)/2, cancels FPN.
Stats pairStats(const RawFrame& a, const RawFrame& b) {
  double m = 0.0;
  for (size_t i = 0; i < a.dn.size(); ++i) m += 0.5 * (a.dn[i] + b.dn[i]);
  m /= a.dn.size();
  double dm = 0.0;
  for (size_t i = 0; i < a.dn.size(); ++i) dm += static_cast<double>(a.dn[i]) - b.dn[i];
  dm /= a.dn.size();
  double s = 0.0;
  for (size_t i = 0; i < a.dn.size(); ++i) {
    const double d = static_cast<double>(a.dn[i]) - b.dn[i] - dm;
    s += d * d;
  }
  return {m, 0.5 * s / (a.dn.size() - 1)};
}

// Irradiance (W/m²) that gives `photons` per pixel in the test exposure.
double irradianceFor(double photons, double t = 1e-3) { return photons / photonCount(1.0, 550.0, kArea, t); }

}  // namespace

TEST(Poisson, MeanAndVarianceAcrossTwelveDecades) {
  for (double mu : {1e-3, 0.5, 5.0, 50.0, 5e3, 5e5, 1e9}) {
    const int n = 200000;
    double s = 0.0, s2 = 0.0;
    for (int i = 0; i < n; ++i) {
      Sampler smp(42, static_cast<uint64_t>(i), 9);
      const double k = poissonVariate(mu, smp);
      ASSERT_TRUE(std::isfinite(k) && k >= 0.0 && k == std::floor(k)) << mu;
      s += k;
      s2 += k * k;
    }
    const double mean = s / n, var = (s2 - n * mean * mean) / (n - 1);
    // sd(mean) = √(μ/n); sd(s²) ≈ √((μ + 2μ²)/n) (the Poisson fourth central moment is μ + 3μ²).
    EXPECT_NEAR(mean, mu, 4.0 * std::sqrt(mu / n)) << "mu " << mu;
    EXPECT_NEAR(var, mu, 4.0 * std::sqrt((mu + 2.0 * mu * mu) / n)) << "mu " << mu;
  }
  Sampler smp(1, 2, 3);
  EXPECT_EQ(poissonVariate(0.0, smp), 0.0);
  EXPECT_TRUE(std::isfinite(poissonVariate(1e12, smp)));
}

TEST(Poisson, ProbabilitiesMatchThePmfInTheRejectionRegime) {
  // μ = 50 runs through PTRS: P(k = 50) = e⁻⁵⁰·50⁵⁰/50! = 0.05632 and P(k ≤ 40) = 0.08607.
  const int n = 400000;
  int at50 = 0, upTo40 = 0;
  for (int i = 0; i < n; ++i) {
    Sampler smp(5, static_cast<uint64_t>(i), 1);
    const double k = poissonVariate(50.0, smp);
    at50 += k == 50.0;
    upTo40 += k <= 40.0;
  }
  auto tol = [&](double p) { return 4.0 * std::sqrt(p * (1 - p) / n); };
  EXPECT_NEAR(static_cast<double>(at50) / n, 0.056325, tol(0.056325));
  EXPECT_NEAR(static_cast<double>(upTo40) / n, 0.086069, tol(0.086069));
}

TEST(Sensor, PhotonCountMatchesTheEmvaClosedForm) {
  // EMVA 1288 eq. (3): μp = 50.34·A[µm²]·t[ms]·λ[µm]·E[µW/cm²].
  const double A_um2 = 25.0, t_ms = 2.0, lambda_um = 0.55, E_uW_cm2 = 3.0;
  const double emva = 50.34 * A_um2 * t_ms * lambda_um * E_uW_cm2;
  EXPECT_NEAR(photonCount(E_uW_cm2 * 1e-2, 550.0, A_um2 * 1e-12, t_ms * 1e-3) / emva, 1.0, 1e-3);
  // And through the sensor's band weights, with QE = 1.
  SensorDesc d;
  d.qe = {Spectrum::constant(1.0)};
  d.exposureTime_s = t_ms * 1e-3;
  const Sensor s(d, test::pixelArray(1, 1, A_um2 * 1e-12), kLine);
  const float E[1] = {static_cast<float>(E_uW_cm2 * 1e-2)};
  EXPECT_NEAR(s.meanPhotoElectrons(E, 0) / emva, 1.0, 1e-3);
}

TEST(Sensor, MeanAndVarianceFollowTheLinearModelFromDarkToSaturation) {
  // μy = K(η·μp + μd) + black; σy² = K²σd² + σq² + K(μy − μy.dark), σd² = σread² + μd, σq² = 1/12.
  // 320×320 px: the variance of a frame pair is known to √(2/N) = 0.44 %, so the 4σ tolerance
  // is 1.8 %, inside EMVA 1288's 2 %.
  const SensorDesc d = testSensor();
  const int W = 320, H = 320;
  const Sensor s(d, test::pixelArray(W, H, kArea), kLine);
  const double K = d.K(), mud = 20.0, sd2 = d.readNoise_e * d.readNoise_e + mud;
  const double darkMean = K * mud + d.blackLevel_DN;
  int levels = 0;
  for (double mue : {0.0, 10.0, 30.0, 100.0, 300.0, 1000.0, 2000.0, 3000.0, 4000.0, 5000.0, 5600.0}) {
    const std::vector<float> E(W * H, static_cast<float>(irradianceFor(mue / 0.5)));
    const RawFrame a = s.expose(E.data(), 11, 2, nullptr), b = s.expose(E.data(), 12, 2, nullptr);
    const Stats st = pairStats(a, b);
    const double mu = K * (mue + mud) + d.blackLevel_DN;
    const double var = K * K * sd2 + 1.0 / 12.0 + K * (mu - darkMean);
    const double n = W * H;
    EXPECT_NEAR(st.mean, mu, 4.0 * std::sqrt(var / (2 * n)) + 0.05) << "μe " << mue;
    EXPECT_NEAR(st.var / var, 1.0, 4.0 * std::sqrt(2.0 / n)) << "μe " << mue;
    ++levels;
  }
  EXPECT_GE(levels, 10);
}

TEST(Sensor, PhotonTransferRecoversGainDarkNoiseAndQuantumEfficiency) {
  // The EMVA photon-transfer method on simulated flat-field pairs, with FPN on (differencing
  // the pairs cancels it): slope of σ²y − σ²y.dark against μy − μy.dark is K; σd from the dark
  // variance; η from the slope of μy − μy.dark against μp, divided by K.
  SensorDesc d = testSensor();
  d.prnu = 0.01;
  d.dsnu_e = 3.0;
  d.darkCurrent_e_per_s = 0.0;
  const int W = 128, H = 128;
  const Sensor s(d, test::pixelArray(W, H, kArea), kLine);
  const std::vector<float> dark(W * H, 0.0f);
  const Stats st0 = pairStats(s.expose(dark.data(), 1, 2, nullptr), s.expose(dark.data(), 2, 2, nullptr));
  double sxx = 0, sxy = 0, spp = 0, spy = 0;
  for (double mup : {400.0, 1000.0, 2000.0, 4000.0, 6000.0, 8000.0, 10000.0}) {
    const std::vector<float> E(W * H, static_cast<float>(irradianceFor(mup)));
    const Stats st = pairStats(s.expose(E.data(), 3 + static_cast<uint64_t>(mup), 2, nullptr),
                               s.expose(E.data(), 4 + static_cast<uint64_t>(mup), 2, nullptr));
    const double x = st.mean - st0.mean, y = st.var - st0.var;
    sxx += x * x;
    sxy += x * y;
    spp += mup * mup;
    spy += mup * x;
  }
  const double Kfit = sxy / sxx;                      // regression through the origin
  const double sigmaD = std::sqrt(std::max(0.0, st0.var - 1.0 / 12.0)) / Kfit;
  const double eta = spy / spp / Kfit;
  EXPECT_NEAR(Kfit / d.K(), 1.0, 0.02);
  EXPECT_NEAR(sigmaD / d.readNoise_e, 1.0, 0.02);
  EXPECT_NEAR(eta / 0.5, 1.0, 0.02);
}

TEST(Sensor, FixedPatternIsFixedBySensorSeedAndHasItsRms) {
  SensorDesc d = testSensor();
  d.prnu = 0.02;
  d.dsnu_e = 5.0;
  const int W = 100, H = 100;
  const Sensor a(d, test::pixelArray(W, H, kArea), kLine), b(d, test::pixelArray(W, H, kArea), kLine);
  // Instances alike share one pattern while either lives.
  EXPECT_EQ(a.prnuGain().data(), b.prnuGain().data());
  EXPECT_EQ(a.dsnuOffset_e().data(), b.dsnuOffset_e().data());
  d.seed = 2;
  const Sensor c(d, test::pixelArray(W, H, kArea), kLine);
  EXPECT_FALSE(std::ranges::equal(a.prnuGain(), c.prnuGain()));
  {
    // Kept for the next instance after the last one is gone (a sweep's points); drawn again,
    // the same, once another pattern has replaced it.
    d.seed = 3;
    std::vector<float> first;
    const float* firstData = nullptr;
    {
      const Sensor e(d, test::pixelArray(W, H, kArea), kLine);
      first.assign(e.dsnuOffset_e().begin(), e.dsnuOffset_e().end());
      firstData = e.dsnuOffset_e().data();
    }
    {
      const Sensor again(d, test::pixelArray(W, H, kArea), kLine);
      EXPECT_EQ(again.dsnuOffset_e().data(), firstData) << "the last pattern is reused, not drawn";
    }
    d.seed = 4;
    { const Sensor other(d, test::pixelArray(W, H, kArea), kLine); }
    d.seed = 3;
    const Sensor e2(d, test::pixelArray(W, H, kArea), kLine);
    EXPECT_TRUE(std::ranges::equal(first, e2.dsnuOffset_e()));
    // Another rms is another pattern's scale, never the cached one.
    d.dsnu_e = 2.5;
    const Sensor e3(d, test::pixelArray(W, H, kArea), kLine);
    ASSERT_EQ(e3.dsnuOffset_e().size(), first.size());
    for (size_t i = 0; i < 10; ++i) EXPECT_FLOAT_EQ(e3.dsnuOffset_e()[i], 0.5f * first[i]);
    d.dsnu_e = 5.0;
  }
  auto rms = [](std::span<const float> v, double centre) {
    double s = 0;
    for (float x : v) s += (x - centre) * (x - centre);
    return std::sqrt(s / v.size());
  };
  // 10⁴ pixels: the rms is known to √(1/2n) ≈ 0.7%.
  EXPECT_NEAR(rms(a.prnuGain(), 1.0) / 0.02, 1.0, 0.03);
  EXPECT_NEAR(rms(a.dsnuOffset_e(), 0.0) / 5.0, 1.0, 0.03);
  // In frames: the spatial pattern survives averaging over frames, temporal noise does not.
  const std::vector<float> E(W * H, static_cast<float>(irradianceFor(4000.0)));
  const RawFrame f1 = a.expose(E.data(), 1, 2, nullptr), f2 = a.expose(E.data(), 2, 2, nullptr);
  const RawFrame g1 = b.expose(E.data(), 1, 2, nullptr);
  EXPECT_TRUE(f1.dn == g1.dn) << "same sensor seed and frame seed: the same frame";
  EXPECT_FALSE(f1.dn == f2.dn) << "temporal noise differs between frames";
}

TEST(Sensor, FullWellAndAdcClipCleanlyAndTheMeanIsMonotone) {
  SensorDesc d = testSensor();
  const int W = 32, H = 32;
  double previous = -1.0;
  for (double t : {1e-5, 1e-4, 1e-3, 3e-3, 1e-2, 3e-2, 1e-1}) {
    d.exposureTime_s = t;
    const Sensor s(d, test::pixelArray(W, H, kArea), kLine);
    const std::vector<float> E(W * H, static_cast<float>(irradianceFor(2e5, 1.0)));
    const Stats st = stats(s.expose(E.data(), 7, 2, nullptr).dn);
    EXPECT_GE(st.mean, previous) << "t " << t;
    previous = st.mean;
  }
  // Saturated at the full well: K·FW + black = 3100 DN, no noise left but read noise.
  EXPECT_NEAR(previous, 0.5 * 6000.0 + 100.0, 1.0);
  // With a larger well the ADC clips at 2¹² − 1.
  d.fullWell_e = 20000.0;
  const Sensor s(d, test::pixelArray(W, H, kArea), kLine);
  const std::vector<float> E(W * H, static_cast<float>(irradianceFor(1e6, 0.1)));
  for (uint16_t v : s.expose(E.data(), 7, 2, nullptr).dn) ASSERT_EQ(v, 4095);
}

TEST(Sensor, DirectSunSaturatesAndStarlightMatchesTheDark) {
  // Direct sun: ~1000 W/m² at the scene, ~40 W/m² on the focal plane at f/2.8, for 1 s.
  SensorDesc d = testSensor();
  d.exposureTime_s = 1.0;
  const int W = 16, H = 16;
  const Sensor sun(d, test::pixelArray(W, H, kArea), kLine);
  const std::vector<float> Esun(W * H, 40.0f);
  // The well holds 6000 e⁻ (K·FW + black = 3100 DN); read noise is added after it, in readout.
  const RawFrame f = sun.expose(Esun.data(), 3, 1, nullptr);
  for (uint16_t v : f.dn) ASSERT_LE(std::abs(static_cast<int>(v) - 3100), 10);
  EXPECT_EQ(f.saturated, static_cast<size_t>(W * H)) << "every pixel is clipped at the full well";
  EXPECT_NEAR(stats(f.dn).mean, 3100.0, 4.0 * 2.0 / W);
  // Starlight: 10⁻⁴ lx ≈ 1.5·10⁻⁷ W/m² at the scene, far less on the focal plane; 1 µs.
  d.exposureTime_s = 1e-6;
  const int n = 128;
  const Sensor star(d, test::pixelArray(n, n, kArea), kLine);
  const std::vector<float> Estar(n * n, 1e-9f);
  std::vector<float> mean;
  const RawFrame starFrame = star.expose(Estar.data(), 4, 2, &mean);
  EXPECT_EQ(starFrame.saturated, 0u);
  const Stats st = stats(starFrame.dn);
  for (float m : mean) ASSERT_TRUE(std::isfinite(m) && m >= 0.0f);
  const double darkMu = d.K() * 0.02 + 100.0;  // 20000 e⁻/s × 1 µs
  const double darkVar = d.K() * d.K() * (16.0 + 0.02) + 1.0 / 12.0;
  EXPECT_NEAR(st.mean, darkMu, 4.0 * std::sqrt(darkVar / (n * n)));
  EXPECT_NEAR(st.var / darkVar, 1.0, 4.0 * std::sqrt(2.0 / (n * n)));
}

TEST(Sensor, SameSeedsSameFrameForAnyThreadCount) {
  SensorDesc d = testSensor();
  d.prnu = 0.01;
  d.dsnu_e = 1.0;
  d.rowNoise_e = 0.5;
  d.columnNoise_e = 0.5;
  const int W = 200, H = 150;
  const Sensor s(d, test::pixelArray(W, H, kArea), kLine);
  std::vector<float> E(W * H);
  for (size_t i = 0; i < E.size(); ++i) E[i] = static_cast<float>(irradianceFor(10.0 * (i % 1000)));
  EXPECT_TRUE(s.expose(E.data(), 5, 1, nullptr).dn == s.expose(E.data(), 5, 2, nullptr).dn);
}

TEST(Sensor, MeansMadeOnceServeEverySensorAlikeInTheirBandWeightsAndNoOther) {
  // A sweep exposes one render many times: the means of a sensor at gain 1 serve one at gain 4
  // (the frame is the one it makes alone), and are refused by one at another exposure time, by
  // another pattern phase and for another irradiance.
  SensorDesc d = testSensor();
  d.qe = {Spectrum::constant(0.3), Spectrum::constant(0.5), Spectrum::constant(0.4)};
  d.cfa = Cfa::RGGB;
  d.prnu = 0.01;
  const WavelengthGrid g(400.0, 700.0, 5);
  const int W = 37, H = 9;  // a row's last group partial (37 = 2·16 + 5)
  std::vector<float> E(static_cast<size_t>(W) * H * g.bands());
  for (size_t i = 0; i < E.size(); ++i) E[i] = static_cast<float>(irradianceFor(100.0 + 37.0 * (i % 101)));
  const Sensor s(d, test::pixelArray(W, H, kArea), g);
  const PhotoMeans m = s.photoMeans(E.data(), 2);
  d.analogueGain = 4.0;
  const Sensor s4(d, test::pixelArray(W, H, kArea), g);
  EXPECT_TRUE(s4.expose(E.data(), 7, 1, nullptr, &m).dn == s4.expose(E.data(), 7, 1, nullptr).dn);
  std::vector<float> withMeans, alone;
  s4.expose(E.data(), 7, 1, &withMeans, &m);
  s4.expose(E.data(), 7, 1, &alone);
  EXPECT_TRUE(withMeans == alone);
  d.exposureTime_s *= 2.0;
  const Sensor longer(d, test::pixelArray(W, H, kArea), g);
  EXPECT_THROW(longer.expose(E.data(), 7, 1, nullptr, &m), std::invalid_argument);
  d.exposureTime_s /= 2.0;
  d.cfa = Cfa::GRBG;
  const Sensor phase(d, test::pixelArray(W, H, kArea), g);
  EXPECT_THROW(phase.expose(E.data(), 7, 1, nullptr, &m), std::invalid_argument);
  const std::vector<float> other = E;
  EXPECT_THROW(s.expose(other.data(), 7, 1, nullptr, &m), std::invalid_argument);
}

TEST(Sensor, AllNoiseOffIsExactAndDrawsNothing) {
  SensorDesc d = testSensor();
  d.noise = {false, false, false, false, false, false, true};
  const Sensor s(d, test::pixelArray(4, 4, kArea), kLine);
  const std::vector<float> E(16, static_cast<float>(irradianceFor(2000.0)));
  const RawFrame f = s.expose(E.data(), 1, 1, nullptr), g = s.expose(E.data(), 2, 1, nullptr);
  EXPECT_TRUE(f.dn == g.dn) << "no randomness";
  EXPECT_EQ(f.dn[0], 600);  // K·η·μp + black = 0.5·0.5·2000 + 100
  const std::vector<std::string> st = s.stages();
  EXPECT_EQ(std::count(st.begin(), st.end(), "shot_noise"), 0);
  EXPECT_EQ(std::count(st.begin(), st.end(), "read_noise"), 0);
}

TEST(Sensor, APixelsCodeIsTheSameInWhateverGroupItIsDrawn) {
  // Pixels are drawn 16 at a time, and PTRS's pixels that its first squeeze, then its first two
  // trials, leave open are gathered from many groups and drawn together later. A pixel's code
  // must not depend on which pixels share its groups: a region of interest shifts every
  // grouping, and must read the crop of the full frame bit for bit. Means from 0.1 to 3·10⁴ e⁻
  // (the inversion, PTRS, beyond the full well), every term on, Gaussian and Tukey read noise.
  for (const bool tukey : {false, true}) {
    SensorDesc d;
    d.qe = {Spectrum::constant(0.6)};
    d.darkCurrent_e_per_s = 200.0;
    d.readNoise_e = 3.0;
    d.readNoiseTukey = tukey;
    d.readNoisePostGain_e = 1.0;
    d.rowNoise_e = d.columnNoise_e = 0.7;
    d.dsnu_e = 1.5;
    d.prnu = 0.02;
    d.nonlinearity = 0.03;
    d.defects.hotFraction = d.defects.deadFraction = d.defects.stuckFraction = 0.01;
    d.fullWell_e = 10000.0;
    d.systemGain_DN_per_e = 0.3;
    d.blackLevel_DN = 50.0;
    d.adcBits = 14;
    const int W = 403, H = 20;
    const Sensor full(d, test::pixelArray(W, H, kArea), kLine);
    const float unit = 1.0f;
    const double ePerE = full.meanPhotoElectrons(&unit, 0);
    std::vector<float> E(static_cast<size_t>(W) * H);
    uint64_t h = 12345;
    for (float& e : E) {
      h = h * 6364136223846793005ull + 1442695040888963407ull;
      e = static_cast<float>(std::pow(10.0, -1.0 + 5.5 * static_cast<double>(h >> 11) * 0x1p-53) / ePerE);
    }
    const RawFrame whole = full.expose(E.data(), 77, 2, nullptr);
    for (const int x0 : {1, 7, 16}) {
      PixelArray roi = test::pixelArray(W, H, kArea);
      roi.roiX0 = x0, roi.roiY0 = 1, roi.roiWidth = W - x0 - 3, roi.roiHeight = H - 3;
      const Sensor part(d, roi, kLine);
      std::vector<float> Ecrop;
      for (int y = 0; y < roi.roiHeight; ++y)
        for (int x = 0; x < roi.roiWidth; ++x) Ecrop.push_back(E[static_cast<size_t>(y + 1) * W + x + x0]);
      const RawFrame f = part.expose(Ecrop.data(), 77, 1, nullptr);
      int differ = 0;
      for (int y = 0; y < roi.roiHeight; ++y)
        for (int x = 0; x < roi.roiWidth; ++x)
          differ += f.dn[static_cast<size_t>(y) * roi.roiWidth + x] != whole.dn[static_cast<size_t>(y + 1) * W + x + x0];
      EXPECT_EQ(differ, 0) << "tukey " << tukey << ", region from x = " << x0;
    }
  }
}

TEST(Sensor, DarkCurrentDoublesWithTemperature) {
  SensorDesc d;
  d.darkCurrent_e_per_s = 10.0;
  d.darkReferenceTemperature_C = 25.0;
  d.darkDoublingTemperature_C = 6.5;
  d.temperature_C = 25.0 + 2 * 6.5;
  EXPECT_NEAR(d.darkCurrentAtTemperature_e_per_s(), 40.0, 1e-9);
  d.temperature_C = 80.0;
  EXPECT_NEAR(d.darkCurrentAtTemperature_e_per_s(), 10.0 * std::exp2(55.0 / 6.5), 1e-6);
}

TEST(Sensor, BayerChannelsFollowThePattern) {
  SensorDesc d;
  d.qe = {Spectrum::constant(0.3), Spectrum::constant(0.5), Spectrum::constant(0.4)};
  d.cfa = Cfa::RGGB;
  const Sensor rggb(d, test::pixelArray(4, 4, kArea), kLine);
  EXPECT_EQ(rggb.channelAt(0, 0), 0);
  EXPECT_EQ(rggb.channelAt(1, 0), 1);
  EXPECT_EQ(rggb.channelAt(0, 1), 1);
  EXPECT_EQ(rggb.channelAt(1, 1), 2);
  d.cfa = Cfa::GBRG;
  const Sensor gbrg(d, test::pixelArray(4, 4, kArea), kLine);
  EXPECT_EQ(gbrg.channelAt(0, 0), 1);
  EXPECT_EQ(gbrg.channelAt(1, 0), 2);
  EXPECT_EQ(gbrg.channelAt(0, 1), 0);
}

}  // namespace camsim

namespace camsim {

TEST(QeCurves, GenericColourCurvesPeakWhereBayerFiltersPassAndStayPhysical) {
  // The generic R, G, B curves (sensor/qe_curves.h): each peaks in its filter's passband (red
  // 590–650 nm, green 500–560 nm, blue 430–490 nm, the bands of typical Bayer CMOS datasheets),
  // every value is a probability, and each channel dominates at its own peak.
  const std::vector<Spectrum> qe = genericColourQe();
  ASSERT_EQ(qe.size(), 3u);
  const double lo[3] = {590, 500, 430}, hi[3] = {650, 560, 490};
  double peakNm[3];
  for (int c = 0; c < 3; ++c) {
    double best = -1;
    for (double nm = 380; nm <= 730; nm += 1) {
      const double v = qe[c].eval(nm);
      EXPECT_GE(v, 0.0);
      EXPECT_LE(v, 1.0);
      if (v > best) best = v, peakNm[c] = nm;
    }
    EXPECT_GE(peakNm[c], lo[c]) << "channel " << c;
    EXPECT_LE(peakNm[c], hi[c]) << "channel " << c;
  }
  for (int c = 0; c < 3; ++c)
    for (int o = 0; o < 3; ++o) {
      if (o == c) continue;
      EXPECT_GT(qe[c].eval(peakNm[c]), qe[o].eval(peakNm[c])) << c << " at its peak over " << o;
    }
  // Mono: 0.6 over the visible, then silicon's tail, falling to nothing at the band gap; zero
  // outside its table (no held-flat ends).
  const Spectrum mono = genericMonoQe();
  EXPECT_TRUE(mono.isFlatOver(380.0, 730.0));
  EXPECT_EQ(mono.eval(550.0), 0.6);
  for (double nm = 735; nm <= 1150; nm += 5) EXPECT_LT(mono.eval(nm), mono.eval(nm - 5)) << nm;
  EXPECT_EQ(mono.eval(1150.0), 0.0);
  EXPECT_EQ(mono.eval(1300.0), 0.0);
  EXPECT_EQ(mono.eval(370.0), 0.0);
  // Above 850 nm the colour dyes pass light: the three channels meet.
  for (double nm : {850.0, 900.0, 1000.0}) {
    EXPECT_EQ(qe[0].eval(nm), qe[1].eval(nm));
    EXPECT_EQ(qe[1].eval(nm), qe[2].eval(nm));
  }
}

}  // namespace camsim

namespace camsim {

TEST(Sensor, PostGainReadNoiseMakesInputReferredNoiseFallAsGainRises) {
  // Dark frames (no light, no dark current): the DN variance of a frame pair is
  // K₁²·(g²·σ_pre² + σ_post²) + 1/12 (the ADC's rounding), K₁ the system gain at g = 1 (ISETCam's
  // and real CMOS's split). Input-referred, √(σ_pre² + σ_post²/g²) falls toward σ_pre as g
  // rises. 256×256 px: the variance's sampling error is √(2/N) = 0.55 %; tolerance 4×.
  SensorDesc d = testSensor();
  d.darkCurrent_e_per_s = 0.0;
  d.readNoise_e = 1.5;
  d.readNoisePostGain_e = 6.0;
  d.systemGain_DN_per_e = 0.25;
  d.blackLevel_DN = 400.0;
  const int W = 256, H = 256;
  const std::vector<float> dark(static_cast<size_t>(W) * H, 0.0f);
  double previous = 1e30;
  for (double g : {1.0, 2.0, 4.0, 8.0}) {
    d.analogueGain = g;
    const Sensor s(d, test::pixelArray(W, H, kArea), kLine);
    const Stats st = pairStats(s.expose(dark.data(), 21, 2, nullptr), s.expose(dark.data(), 22, 2, nullptr));
    const double K1 = d.systemGain_DN_per_e;
    const double expected = K1 * K1 * (g * g * 1.5 * 1.5 + 6.0 * 6.0) + 1.0 / 12.0;
    EXPECT_NEAR(st.var / expected, 1.0, 4.0 * std::sqrt(2.0 / (W * H))) << "gain " << g;
    const double inputReferred = std::sqrt(st.var - 1.0 / 12.0) / (K1 * g);
    EXPECT_NEAR(inputReferred / std::sqrt(1.5 * 1.5 + 36.0 / (g * g)), 1.0, 4.0 * std::sqrt(2.0 / (W * H))) << "gain " << g;
    EXPECT_LT(inputReferred, previous);
    previous = inputReferred;
    // The noise budget counts it input-referred.
    EXPECT_NEAR(s.noiseBudget(0.1).readVariance_e2, 1.5 * 1.5 + 36.0 / (g * g), 1e-12);
  }
}

TEST(Sensor, DefectsFollowTheirRatesAndTheSensorSeedAndReadAsTheirKindSays) {
  // 1 % hot (extra 10⁵ e⁻/s, 100 e⁻ in 1 ms), 0.5 % dead (no photo-response), 0.2 % stuck at
  // 3000 DN, on 256×256 px under a flat field of 2000 e⁻. Counts are binomial (4σ); the map is
  // the sensor seed's, the same in every frame; the kinds read their closed forms.
  SensorDesc d = testSensor();
  d.defects.hotFraction = 0.01;
  d.defects.deadFraction = 0.005;
  d.defects.stuckFraction = 0.002;
  d.defects.hotDarkCurrent_e_per_s = 1e5;
  d.defects.stuckDN = 3000;
  const int W = 256, H = 256;
  const size_t n = static_cast<size_t>(W) * H;
  const Sensor s(d, test::pixelArray(W, H, kArea), kLine);
  const std::vector<uint8_t>& map = s.defectMap();
  ASSERT_EQ(map.size(), n);
  size_t count[4] = {0, 0, 0, 0};
  for (uint8_t m : map) ++count[m];
  for (const auto& [kind, rate] : {std::pair{Sensor::kHot, 0.01}, std::pair{Sensor::kDead, 0.005}, std::pair{Sensor::kStuck, 0.002}})
    EXPECT_NEAR(static_cast<double>(count[kind]), rate * n, 4.0 * std::sqrt(rate * (1 - rate) * n)) << int(kind);
  // Another sensor seed, another map; the same seed, the same map.
  SensorDesc other = d;
  other.seed = 7;
  EXPECT_NE(Sensor(other, test::pixelArray(W, H, kArea), kLine).defectMap(), map);
  EXPECT_EQ(Sensor(d, test::pixelArray(W, H, kArea), kLine).defectMap(), map);
  // Under light: stuck pixels read 3000 exactly; dead ones the dark level (20 e⁻ of dark current,
  // K = 0.5: black + 10 DN); hot ones K·(2000 + 20 + 100) + black; the rest K·2020 + black.
  const std::vector<float> E(n, static_cast<float>(irradianceFor(2000.0 / 0.5)));
  const RawFrame f = s.expose(E.data(), 5, 2, nullptr);
  double sum[4] = {0, 0, 0, 0};
  for (size_t p = 0; p < n; ++p) {
    sum[map[p]] += f.dn[p];
    if (map[p] == Sensor::kStuck) {
      EXPECT_EQ(f.dn[p], 3000) << p;
    }
  }
  const double K = d.K(), black = d.blackLevel_DN;
  // Each mean's error: √((K²(μ + σr²) + 1/12)/count); 5σ.
  auto tol = [&](double mu, size_t c) { return 5.0 * std::sqrt((K * K * (mu + 16.0) + 1.0 / 12.0) / c); };
  EXPECT_NEAR(sum[Sensor::kNoDefect] / count[Sensor::kNoDefect], K * 2020 + black, tol(2020, count[Sensor::kNoDefect]));
  EXPECT_NEAR(sum[Sensor::kHot] / count[Sensor::kHot], K * 2120 + black, tol(2120, count[Sensor::kHot]));
  EXPECT_NEAR(sum[Sensor::kDead] / count[Sensor::kDead], K * 20 + black, tol(20, count[Sensor::kDead]));
  // A region of interest sees the same defects where it lies.
  PixelArray roi = test::pixelArray(W, H, kArea);
  roi.roiX0 = 64;
  roi.roiY0 = 32;
  roi.roiWidth = 100;
  roi.roiHeight = 50;
  const Sensor sr(d, roi, kLine);
  for (int y = 0; y < 50; ++y)
    for (int x = 0; x < 100; ++x) ASSERT_EQ(sr.defectMap()[y * 100 + x], map[(y + 32) * W + (x + 64)]);
}

}  // namespace camsim

namespace camsim {

TEST(Sensor, CrosstalkMovesChargeToTheNeighboursAndConservesIt) {
  // An asymmetric kernel (more charge to the right and down, centre 0.8): one lit pixel's
  // neighbours collect exactly their fractions of its charge, and the frame keeps all of it.
  SensorDesc d = testSensor();
  d.darkCurrent_e_per_s = 0.0;
  d.noise.shot = false;
  d.noise.read = false;
  d.fullWell_e = 1e9;
  const std::array<double, 9> k = {0.005, 0.01, 0.015, 0.02, 0.8, 0.06, 0.01, 0.05, 0.03};
  d.crosstalk = {k};
  const int W = 32, H = 24;
  const Sensor s(d, test::pixelArray(W, H, kArea), kLine);
  std::vector<float> E(static_cast<size_t>(W) * H, 0.0f);
  E[10 * W + 12] = static_cast<float>(irradianceFor(1000.0 / 0.5));  // 1000 e⁻ generated
  std::vector<float> e;
  s.expose(E.data(), 1, 2, &e);
  double total = 0.0;
  for (float v : e) total += v;
  EXPECT_NEAR(total, 1000.0, 1e-3);
  for (int dy = -1; dy <= 1; ++dy)
    for (int dx = -1; dx <= 1; ++dx)
      EXPECT_NEAR(e[(10 + dy) * W + 12 + dx], 1000.0 * k[(dy + 1) * 3 + dx + 1], 1e-3) << dx << "," << dy;
  EXPECT_EQ(e[10 * W + 14], 0.0f);
}

TEST(Sensor, CrosstalkKernelsFollowTheBayerSites) {
  // RGGB with a different kernel per site: a lit R pixel spreads by R's kernel, a lit B pixel by
  // B's, a Gr and a Gb pixel by theirs.
  SensorDesc d = testSensor();
  d.cfa = Cfa::RGGB;
  d.qe = {Spectrum::constant(0.5), Spectrum::constant(0.5), Spectrum::constant(0.5)};
  d.darkCurrent_e_per_s = 0.0;
  d.noise.shot = false;
  d.noise.read = false;
  d.fullWell_e = 1e9;
  auto centreAndRight = [](double right) {
    std::array<double, 9> k{};
    k[4] = 1.0 - right;
    k[5] = right;
    return k;
  };
  d.crosstalk = {centreAndRight(0.1), centreAndRight(0.2), centreAndRight(0.3), centreAndRight(0.4)};  // R, Gr, Gb, B
  const int W = 16, H = 16;
  const Sensor s(d, test::pixelArray(W, H, kArea), kLine);
  // (4, 4) is R, (5, 4) Gr, (4, 5) Gb, (5, 5) B in RGGB.
  for (const auto& [x, y, right] : {std::tuple{4, 4, 0.1}, std::tuple{5, 4, 0.2}, std::tuple{4, 5, 0.3}, std::tuple{5, 5, 0.4}}) {
    std::vector<float> E(static_cast<size_t>(W) * H, 0.0f);
    E[y * W + x] = static_cast<float>(irradianceFor(1000.0 / 0.5));
    std::vector<float> e;
    s.expose(E.data(), 1, 2, &e);
    EXPECT_NEAR(e[y * W + x + 1], 1000.0 * right, 1e-3) << x << "," << y;
    EXPECT_NEAR(e[y * W + x], 1000.0 * (1 - right), 1e-3) << x << "," << y;
  }
}

TEST(Sensor, CrosstalkKeepsShotNoisePoissonAndTheBorderLosesItsOutsideInflow) {
  // A flat field with crosstalk: inside, each pixel collects as much as it gives, and the
  // collected charge is still Poisson (thinning), so the EMVA pair variance K²(μ + σr²) + 1/12
  // holds (4σ of √(2/N)); at the left edge no charge arrives from beyond the frame:
  // μ·(1 − Σ of the kernel's right column).
  SensorDesc d = testSensor();
  d.darkCurrent_e_per_s = 0.0;
  const std::array<double, 9> k = {0.01, 0.02, 0.01, 0.03, 0.84, 0.03, 0.01, 0.04, 0.01};
  d.crosstalk = {k};
  const int W = 256, H = 256;
  const Sensor s(d, test::pixelArray(W, H, kArea), kLine);
  const std::vector<float> E(static_cast<size_t>(W) * H, static_cast<float>(irradianceFor(2000.0 / 0.5)));
  const RawFrame a = s.expose(E.data(), 3, 2, nullptr), b = s.expose(E.data(), 4, 2, nullptr);
  // The interior (one pixel in from every edge).
  RawFrame ia, ib;
  for (const RawFrame* f : {&a, &b}) {
    RawFrame& o = f == &a ? ia : ib;
    for (int y = 1; y < H - 1; ++y)
      for (int x = 1; x < W - 1; ++x) o.dn.push_back(f->dn[y * W + x]);
  }
  const Stats st = pairStats(ia, ib);
  const double K = d.K();
  const double n = ia.dn.size();
  EXPECT_NEAR(st.mean, K * 2000.0 + d.blackLevel_DN, 4.0 * std::sqrt((K * K * 2016.0 + 1.0 / 12.0) / (2.0 * n)));
  EXPECT_NEAR(st.var / (K * K * (2000.0 + 16.0) + 1.0 / 12.0), 1.0, 4.0 * std::sqrt(2.0 / n));
  std::vector<float> e;
  s.expose(E.data(), 5, 2, &e);
  EXPECT_NEAR(e[100 * W + 0], 2000.0 * (1.0 - (k[2] + k[5] + k[8])), 1e-2);
  EXPECT_NEAR(e[100 * W + 100], 2000.0, 1e-2);
}

}  // namespace camsim

namespace camsim {

TEST(Sensor, ResponseNonlinearityCompressesTheMeanByPoissonsSecondMoment) {
  // q → q·(1 − β·q/FW) on a Poisson count q of mean μ has the mean μ − β·(μ + μ²)/FW (E[q²] =
  // μ + μ²): 10 % compression at a 10 000 e⁻ full well, no dark current, a 16-bit ADC at
  // K = 0.25 DN/e⁻, and 3 e⁻ of read noise after it, which dithers the ADC's rounding (without it
  // integer charges on a 4 e⁻ code lattice round with a bias of ~0.1 DN). 256×256 px; each frame
  // mean's error is √((K²(g'²μ + σr²) + 1/12)/N), g' = 1 − 2βμ/FW; tolerance 5σ. The linear
  // response would be 200 DN above at 9000 e⁻.
  SensorDesc d = testSensor();
  d.darkCurrent_e_per_s = 0.0;
  d.readNoise_e = 3.0;
  d.fullWell_e = 10000.0;
  d.systemGain_DN_per_e = 0.25;
  d.adcBits = 16;
  d.nonlinearity = 0.10;
  const int W = 256, H = 256;
  const size_t n = static_cast<size_t>(W) * H;
  const Sensor s(d, test::pixelArray(W, H, kArea), kLine);
  const std::vector<std::string> stages = s.stages();
  EXPECT_NE(std::find(stages.begin(), stages.end(), "response_nonlinearity"), stages.end());
  for (double mu : {100.0, 2000.0, 5000.0, 9000.0}) {
    const std::vector<float> E(n, static_cast<float>(irradianceFor(mu / 0.5)));
    const Stats st = stats(s.expose(E.data(), 3, 2, nullptr).dn);
    const double expected = 0.25 * (mu - 0.10 * (mu + mu * mu) / 1e4) + d.blackLevel_DN;
    const double slope = 1.0 - 2.0 * 0.10 * mu / 1e4;
    const double var = 0.0625 * (slope * slope * mu + 9.0) + 1.0 / 12.0;
    const double sigma = std::sqrt(var / n);
    EXPECT_NEAR(st.mean, expected, 5.0 * sigma) << mu;
    // And the variance follows the response's slope: K²·(g'²·μ + σr²) + 1/12 (the next terms,
    // g'·g''·μ₃ and g''²·μ²/2 with μ₃ = μ for Poisson, are below 3·10⁻⁵ relative here);
    // √(2/N) = 0.55 % sampling error, tolerance 4×.
    EXPECT_NEAR(st.var / var, 1.0, 4.0 * std::sqrt(2.0 / n)) << mu;
  }
  d.nonlinearity = 0.0;
  const std::vector<std::string> linear = Sensor(d, test::pixelArray(4, 4, kArea), kLine).stages();
  EXPECT_EQ(std::find(linear.begin(), linear.end(), "response_nonlinearity"), linear.end());
}

}  // namespace camsim
