#include "scene/sky.h"

#include <algorithm>
#include <cmath>
#include <glm/geometric.hpp>
#include <stdexcept>
#include <vector>

#include "core/units.h"

namespace camsim::sky {

namespace {

using units::kPi;

// CIE daylight components, 300–830 nm by 10 nm (CIE 15:2004 Table T.2; Wyszecki & Stiles 1982,
// Table 1(3.3.4)).
constexpr double kS[3][54] = {
    {0.04, 6.0, 29.6, 55.3, 57.3, 61.8, 61.5, 68.8, 63.4, 65.8, 94.8, 104.8, 105.9, 96.8,
     113.9, 125.6, 125.5, 121.3, 121.3, 113.5, 113.1, 110.8, 106.5, 108.8, 105.3, 104.4, 100.0, 96.0,
     95.1, 89.1, 90.5, 90.3, 88.4, 84.0, 85.1, 81.9, 82.6, 84.9, 81.3, 71.9, 74.3, 76.4,
     63.3, 71.7, 77.0, 65.2, 47.7, 68.6, 65.0, 66.0, 61.0, 53.3, 58.9, 61.9},
    {0.02, 4.5, 22.4, 42.0, 40.6, 41.6, 38.0, 42.4, 38.5, 35.0, 43.4, 46.3, 43.9, 37.1,
     36.7, 35.9, 32.6, 27.9, 24.3, 20.1, 16.2, 13.2, 8.6, 6.1, 4.2, 1.9, 0.0, -1.6,
     -3.5, -3.5, -5.8, -7.2, -8.6, -9.5, -10.9, -10.7, -12.0, -14.0, -13.6, -12.0, -13.3, -12.9,
     -10.6, -11.6, -12.2, -10.2, -7.8, -11.2, -10.4, -10.6, -9.7, -8.3, -9.3, -9.8},
    {0.0, 2.0, 4.0, 8.5, 7.8, 6.7, 5.3, 6.1, 3.0, 1.2, -1.1, -0.5, -0.7, -1.2,
     -2.6, -2.9, -2.8, -2.6, -2.6, -1.8, -1.5, -1.3, -1.2, -1.0, -0.5, -0.3, 0.0, 0.2,
     0.5, 2.1, 3.2, 4.1, 4.7, 5.1, 6.7, 7.3, 8.6, 9.8, 10.2, 8.3, 9.6, 8.5,
     7.0, 7.6, 8.0, 6.7, 5.2, 7.4, 6.8, 7.0, 6.4, 5.5, 6.1, 6.5}};

// The sun's spectral radiance outside the atmosphere, W·m⁻²·sr⁻¹·nm⁻¹, 380–750 nm by 10 nm, as
// Preetham et al. tabulate it (their implementation's table, after Iqbal 1983).
constexpr double kSolar[38] = {16559.0, 16233.7, 21127.5, 25888.2, 25829.1, 24232.3, 26760.5, 29658.3,
                               30545.4, 30057.5, 30663.7, 28830.4, 28712.1, 27825.0, 27100.6, 27233.6,
                               26361.3, 25503.8, 25060.2, 25311.6, 25355.9, 25134.2, 24631.5, 24173.2,
                               23685.3, 23212.1, 22827.7, 22339.8, 21970.2, 21526.7, 21097.9, 20728.3,
                               20240.4, 19870.8, 19427.2, 19072.4, 18628.9, 18259.2};
// Beyond 750 nm the table is continued by Planck's law at the Sun's effective temperature, 5772 K
// (IAU 2015 Resolution B3), matched to the table at 750 nm.
constexpr double kSunTemperature_K = 5772.0;

// Absorption coefficients (cm⁻¹ for ozone; dimensionless amounts for gases and water vapour are
// folded into the formulas below), after Iqbal 1983 as Preetham et al. list them.
constexpr double kOzoneNm[64] = {300, 305, 310, 315, 320, 325, 330, 335, 340, 345, 350, 355, 445, 450, 455, 460,
                                 465, 470, 475, 480, 485, 490, 495, 500, 505, 510, 515, 520, 525, 530, 535, 540,
                                 545, 550, 555, 560, 565, 570, 575, 580, 585, 590, 595, 600, 605, 610, 620, 630,
                                 640, 650, 660, 670, 680, 690, 700, 710, 720, 730, 740, 750, 760, 770, 780, 790};
constexpr double kOzone[64] = {10.0, 4.8,  2.7,   1.35,  .8,   .380, .160, .075,  .04,  .019, .007, .0,   .003,
                               .003, .004, .006,  .008,  .009, .012, .014, .017,  .021, .025, .03,  .035, .04,
                               .045, .048, .057,  .063,  .07,  .075, .08,  .085,  .095, .103, .110, .12,  .122,
                               .12,  .118, .115,  .12,   .125, .130, .12,  .105,  .09,  .079, .067, .057, .048,
                               .036, .028, .023,  .018,  .014, .011, .010, .009,  .007, .004, .0,   .0};
constexpr double kGasNm[4] = {759, 760, 770, 771};
constexpr double kGas[4] = {0.0, 3.0, 0.210, 0.0};
constexpr double kWaterNm[13] = {689, 690, 700, 710, 720, 730, 740, 750, 760, 770, 780, 790, 800};
constexpr double kWater[13] = {0, 0.160e-1, 0.240e-1, 0.125e-1, 0.100e+1, 0.870, 0.610e-1,
                               0.100e-2, 0.100e-4, 0.100e-4, 0.600e-3, 0.175e-1, 0.360e-1};

// Linear between the samples, zero outside.
double lerpTable(const double* nm, const double* v, int n, double x) {
  if (x < nm[0] || x > nm[n - 1]) return 0.0;
  const int i = std::min(n - 2, static_cast<int>(std::upper_bound(nm, nm + n, x) - nm) - 1);
  const double f = (x - nm[i]) / (nm[i + 1] - nm[i]);
  return v[i] * (1.0 - f) + v[i + 1] * f;
}

double extraterrestrialRadiance(double nm) {
  if (nm <= 750.0) {
    const double x = (nm - 380.0) / 10.0;
    const int i = std::clamp(static_cast<int>(x), 0, 36);
    const double f = x - i;
    return kSolar[i] * (1.0 - f) + kSolar[i + 1] * f;
  }
  return kSolar[37] * planckRadiance(nm, kSunTemperature_K) / planckRadiance(750.0, kSunTemperature_K);
}

// Perez et al. 1993: F(θ, γ) = (1 + A·e^{B/cosθ})·(1 + C·e^{Dγ} + E·cos²γ).
double perez(const double* c, double cosTheta, double gamma, double cosGamma) {
  // B < 0: at the horizon B/cosθ → −∞ and the first factor → 1.
  const double first = 1.0 + c[0] * (cosTheta > 0.0 ? std::exp(c[1] / cosTheta) : 0.0);
  return first * (1.0 + c[2] * std::exp(c[3] * gamma) + c[4] * cosGamma * cosGamma);
}

Spectrum tabulate(int i) {
  Spectrum::Tabulated t;
  for (int k = 0; k < 54; ++k) {
    t.nm.push_back(300.0 + 10.0 * k);
    t.value.push_back(kS[i][k]);
  }
  return Spectrum(t);
}

}  // namespace

const Spectrum& daylightComponent(int i) {
  static const Spectrum s[3] = {tabulate(0), tabulate(1), tabulate(2)};
  if (i < 0 || i > 2) throw std::out_of_range("daylightComponent: S0, S1 or S2");
  return s[i];
}

void daylightWeights(double x, double y, double& m1, double& m2) {
  const double m = 0.0241 + 0.2562 * x - 0.7341 * y;
  m1 = (-1.3515 - 1.7703 * x + 5.9114 * y) / m;
  m2 = (0.0300 - 31.4424 * x + 30.0717 * y) / m;
}

Preetham::Preetham(double T, const glm::dvec3& toSun) : sun_(glm::normalize(toSun)) {
  if (!(T >= kMinTurbidity && T <= kMaxTurbidity)) throw std::invalid_argument("Preetham: turbidity outside 1.7–10");
  if (!(sun_.z >= 0.0)) throw std::invalid_argument("Preetham: the sun is below the horizon");
  // Appendix A.2: the distribution coefficients, linear in turbidity.
  const double c[3][5] = {{0.1787 * T - 1.4630, -0.3554 * T + 0.4275, -0.0227 * T + 5.3251, 0.1206 * T - 2.5771, -0.0670 * T + 0.3703},
                          {-0.0193 * T - 0.2592, -0.0665 * T + 0.0008, -0.0004 * T + 0.2125, -0.0641 * T - 0.8989, -0.0033 * T + 0.0452},
                          {-0.0167 * T - 0.2608, -0.0950 * T + 0.0092, -0.0079 * T + 0.2102, -0.0441 * T - 1.6537, -0.0109 * T + 0.0529}};
  std::copy(&c[0][0], &c[0][0] + 15, &coef_[0][0]);
  const double ts = std::acos(std::clamp(sun_.z, -1.0, 1.0));
  // The zenith: luminance in kcd/m², chromaticity by cubics in θs with quadratics in T.
  const double chi = (4.0 / 9.0 - T / 120.0) * (kPi - 2.0 * ts);
  zenith_[0] = 1000.0 * ((4.0453 * T - 4.9710) * std::tan(chi) - 0.2155 * T + 2.4192);
  const double t3[4] = {ts * ts * ts, ts * ts, ts, 1.0};
  const double mx[3][4] = {{0.00166, -0.00375, 0.00209, 0.0}, {-0.02903, 0.06377, -0.03202, 0.00394}, {0.11693, -0.21196, 0.06052, 0.25886}};
  const double my[3][4] = {{0.00275, -0.00610, 0.00317, 0.0}, {-0.04214, 0.08970, -0.04153, 0.00516}, {0.15346, -0.26756, 0.06670, 0.26688}};
  const double tq[3] = {T * T, T, 1.0};
  zenith_[1] = zenith_[2] = 0.0;
  for (int r = 0; r < 3; ++r)
    for (int k = 0; k < 4; ++k) {
      zenith_[1] += tq[r] * mx[r][k] * t3[k];
      zenith_[2] += tq[r] * my[r][k] * t3[k];
    }
  for (int q = 0; q < 3; ++q) norm_[q] = zenith_[q] / perez(coef_[q], 1.0, ts, std::cos(ts));
}

void Preetham::xyY(const glm::dvec3& d, double& x, double& y, double& Y) const {
  const double cosGamma = std::clamp(glm::dot(d, sun_), -1.0, 1.0);
  const double gamma = std::acos(cosGamma);
  Y = norm_[0] * perez(coef_[0], d.z, gamma, cosGamma);
  x = norm_[1] * perez(coef_[1], d.z, gamma, cosGamma);
  y = norm_[2] * perez(coef_[2], d.z, gamma, cosGamma);
}

double sunTransmittance(double nm, double T, double sunZenith_rad) {
  // Relative optical air mass (Kasten 1966, as in Preetham et al.'s Appendix A.3).
  const double zdeg = sunZenith_rad * 180.0 / kPi;
  const double m = 1.0 / (std::cos(sunZenith_rad) + 0.15 * std::pow(93.885 - zdeg, -1.253));
  const double um = nm * 1e-3;  // the formulas take micrometres
  const double rayleigh = 0.008735 * std::pow(um, -4.08) * m;
  const double beta = 0.04608 * T - 0.04586, alpha = 1.3;  // Ångström's aerosol turbidity
  const double aerosol = beta * std::pow(um, -alpha) * m;
  const double ozone = lerpTable(kOzoneNm, kOzone, 64, nm) * 0.35 * m;  // l = 0.35 cm of ozone
  const double kg = lerpTable(kGasNm, kGas, 4, nm), kwa = lerpTable(kWaterNm, kWater, 13, nm);
  const double gas = 1.41 * kg * m / std::pow(1.0 + 118.93 * kg * m, 0.45);
  const double w = 2.0;  // precipitable water, cm
  const double water = 0.2385 * kwa * w * m / std::pow(1.0 + 20.07 * kwa * w * m, 0.45);
  return std::exp(-(rayleigh + aerosol + ozone + gas + water));
}

Spectrum sunIrradiance(double T, double sunZenith_rad) {
  const double a = 0.5 * kSunAngularDiameter_rad, disc = kPi * std::sin(a) * std::sin(a);
  Spectrum::Tabulated t;
  for (double nm = kMin_nm; nm <= kMax_nm + 1e-9; nm += 5.0) {
    t.nm.push_back(nm);
    t.value.push_back(extraterrestrialRadiance(nm) * disc * sunTransmittance(nm, T, sunZenith_rad));
  }
  return Spectrum(t);
}

}  // namespace camsim::sky
