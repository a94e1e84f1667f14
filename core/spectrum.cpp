#include "core/spectrum.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include "core/cie_tables.h"
#include "core/units.h"

namespace camsim {

float BandValues::maxValue() const {
  float m = v[0];
  for (int i = 1; i < n; ++i) m = std::max(m, v[i]);
  return m;
}
float BandValues::sum() const {
  float s = 0.0f;
  for (int i = 0; i < n; ++i) s += v[i];
  return s;
}
bool BandValues::isZero() const {
  for (int i = 0; i < n; ++i)
    if (v[i] != 0.0f) return false;
  return true;
}

WavelengthGrid::WavelengthGrid(double min_nm, double max_nm, int bands, double reference_max_nm)
    : referenceMax_nm_(reference_max_nm) {
  if (bands < 1 || bands > kMaxBands || !(max_nm > min_nm) || !(reference_max_nm > min_nm) || reference_max_nm > max_nm)
    throw std::invalid_argument("WavelengthGrid: bad range or band count");
  edges_nm_.resize(bands + 1);
  for (int i = 0; i <= bands; ++i) edges_nm_[i] = min_nm + (max_nm - min_nm) * i / bands;
}

namespace {

double tableLookup(const double* table, double nm) {
  const double x = (nm - cie::kTableStart_nm) / cie::kTableStep_nm;
  if (x < 0.0 || x > cie::kTableSize - 1) return 0.0;
  const int i = std::min(static_cast<int>(x), cie::kTableSize - 2);
  const double f = x - i;
  return table[i] * (1.0 - f) + table[i + 1] * f;
}

// Step for numerical integration over wavelength. The CIE tables and tabulated spectra are
// piecewise linear on at least 1 nm; 0.25 nm trapezoids are exact to ~1e-6 relative for them.
constexpr double kQuadStep_nm = 0.25;

template <class F>
double integrate(double a, double b, F&& f) {
  if (!(b > a)) return 0.0;
  const int steps = std::max(4, static_cast<int>(std::ceil((b - a) / kQuadStep_nm)));
  const double h = (b - a) / steps;
  double s = 0.5 * (f(a) + f(b));
  for (int i = 1; i < steps; ++i) s += f(a + i * h);
  return s * h;
}

struct Evaluator {
  double nm;
  double operator()(const Spectrum::Constant& c) const { return nm >= c.from_nm && nm <= c.to_nm ? c.value : 0.0; }
  double operator()(const Spectrum::Tabulated& t) const {
    if (nm < t.nm.front() || nm > t.nm.back()) return 0.0;
    if (nm == t.nm.back()) return t.value.back();
    const auto it = std::upper_bound(t.nm.begin(), t.nm.end(), nm);
    const size_t i = static_cast<size_t>(it - t.nm.begin()) - 1;
    const double f = (nm - t.nm[i]) / (t.nm[i + 1] - t.nm[i]);
    return t.value[i] * (1.0 - f) + t.value[i + 1] * f;
  }
  double operator()(const Spectrum::Blackbody& b) const {
    return planckRadiance(nm, b.temperature_K);
  }
  double operator()(const Spectrum::CieD65&) const { return cieD65(nm); }
  double operator()(const Spectrum::CieA&) const { return cieA(nm); }
  double operator()(const Spectrum::Monochromatic&) const { return 0.0; }
};

}  // namespace

double cieX(double nm) { return tableLookup(cie::kX, nm); }
double cieY(double nm) { return tableLookup(cie::kY, nm); }
double cieZ(double nm) { return tableLookup(cie::kZ, nm); }
double cieD65(double nm) { return tableLookup(cie::kD65, nm); }

double cieA(double nm) {
  // CIE 015:2004 eq. 3.1, with the c2 = 1.435e7 nm·K of the definition (not today's CODATA).
  const double c = 1.435e7 / 2848.0;
  return 100.0 * std::pow(560.0 / nm, 5.0) * std::expm1(c / 560.0) / std::expm1(c / nm);
}

double planckRadiance(double nm, double temperature_K) {
  const double lambda_m = nm * 1e-9;
  const double c1 = 2.0 * units::kPlanck_Js * units::kSpeedOfLight_mps * units::kSpeedOfLight_mps;
  const double c2 = units::kPlanck_Js * units::kSpeedOfLight_mps / units::kBoltzmann_JpK;
  const double perMetre = c1 / std::pow(lambda_m, 5.0) / std::expm1(c2 / (lambda_m * temperature_K));
  return perMetre * 1e-9;  // per nm
}

bool Spectrum::isFlatOver(double a_nm, double b_nm) const {
  if (const auto* c = std::get_if<Constant>(&kind_)) return c->from_nm <= a_nm && c->to_nm >= b_nm;
  if (const auto* t = std::get_if<Tabulated>(&kind_)) {
    // Piecewise linear: flat over [a, b] when its ends and every sample between are one value.
    if (t->nm.front() > a_nm || t->nm.back() < b_nm) return false;
    // (Interpolation rounds: equal to 1e-12 relative is equal.)
    const double v = eval(a_nm);
    const auto same = [v](double x) { return std::abs(x - v) <= 1e-12 * std::max(1.0, std::abs(v)); };
    if (!same(eval(b_nm))) return false;
    for (size_t i = 0; i < t->nm.size(); ++i)
      if (t->nm[i] > a_nm && t->nm[i] < b_nm && !same(t->value[i])) return false;
    return true;
  }
  return false;
}

std::pair<double, double> Spectrum::support() const {
  if (const auto* c = std::get_if<Constant>(&kind_)) return {c->from_nm, c->to_nm};
  if (const auto* t = std::get_if<Tabulated>(&kind_)) return {t->nm.front(), t->nm.back()};
  if (const auto* m = std::get_if<Monochromatic>(&kind_)) return {m->wavelength_nm, m->wavelength_nm};
  if (std::holds_alternative<CieD65>(kind_))
    return {cie::kTableStart_nm, cie::kTableStart_nm + cie::kTableStep_nm * (cie::kTableSize - 1)};
  return {0.0, 1e300};
}

double Spectrum::eval(double nm) const { return std::visit(Evaluator{nm}, kind_); }

namespace {

// The integrals of the analytic spectra (Planck's, D65, A) this thread computed last, by their
// inputs: every config parse of a scene asks for the same ones (its lights' luminous efficacy),
// each a quadrature of some thousand evaluations. The result is the one computed, so the same.
struct AnalyticIntegrals {
  struct Entry {
    size_t kind;
    double temperature, a, b;
    double (*weight)(double);
    double value;
  };
  static constexpr size_t kEntries = 32;
  Entry entries[kEntries];
  size_t count = 0, next = 0;
  template <class F>
  double get(const Spectrum::Kind& k, double a, double b, double (*weight)(double), F&& compute) {
    const auto* bb = std::get_if<Spectrum::Blackbody>(&k);
    if (!bb && !std::holds_alternative<Spectrum::CieD65>(k) && !std::holds_alternative<Spectrum::CieA>(k)) return compute();
    const double t = bb ? bb->temperature_K : 0.0;
    for (size_t i = 0; i < count; ++i) {
      const Entry& e = entries[i];
      if (e.kind == k.index() && e.temperature == t && e.a == a && e.b == b && e.weight == weight) return e.value;
    }
    const double v = compute();
    entries[next] = {k.index(), t, a, b, weight, v};
    next = (next + 1) % kEntries;
    count = std::min(count + 1, kEntries);
    return v;
  }
};
thread_local AnalyticIntegrals analyticIntegrals;

}  // namespace

double Spectrum::integral(double a_nm, double b_nm) const {
  if (const auto* m = std::get_if<Monochromatic>(&kind_))
    return (m->wavelength_nm >= a_nm && m->wavelength_nm < b_nm) ? 1.0 : 0.0;
  if (const auto* c = std::get_if<Constant>(&kind_))
    return c->value * std::max(0.0, std::min(b_nm, c->to_nm) - std::max(a_nm, c->from_nm));
  return analyticIntegrals.get(kind_, a_nm, b_nm, nullptr, [&] {
    // Integrate only where the spectrum is, so the ends of a table fall on quadrature nodes.
    const auto [lo, hi] = support();
    return integrate(std::max(a_nm, lo), std::min(b_nm, hi), [&](double nm) { return eval(nm); });
  });
}

double Spectrum::weightedIntegral(double a_nm, double b_nm, double (*weight)(double)) const {
  if (const auto* m = std::get_if<Monochromatic>(&kind_))
    return (m->wavelength_nm >= a_nm && m->wavelength_nm < b_nm) ? weight(m->wavelength_nm) : 0.0;
  return analyticIntegrals.get(kind_, a_nm, b_nm, weight, [&] {
    const auto [lo, hi] = support();
    return integrate(std::max(a_nm, lo), std::min(b_nm, hi), [&](double nm) { return eval(nm) * weight(nm); });
  });
}

BandValues Spectrum::bandAverages(const WavelengthGrid& grid) const {
  BandValues out(grid.bands());
  for (int b = 0; b < grid.bands(); ++b) {
    const double a = grid.lower_nm(b), c = grid.upper_nm(b);
    out[b] = static_cast<float>(integral(a, c) / (c - a));
  }
  return out;
}

BandValues Spectrum::bandFractions(const WavelengthGrid& grid) const {
  BandValues out(grid.bands());
  const double total = isMonochromatic() ? integral(grid.min_nm(), grid.max_nm())
                                         : integral(grid.referenceMin_nm(), grid.referenceMax_nm());
  if (!(total > 0.0)) return out;
  for (int b = 0; b < grid.bands(); ++b)
    out[b] = static_cast<float>(integral(grid.lower_nm(b), grid.upper_nm(b)) / total);
  return out;
}

double Spectrum::maxOver(double a_nm, double b_nm) const {
  double m = eval(a_nm);
  for (double nm = a_nm; nm <= b_nm; nm += kQuadStep_nm) m = std::max(m, eval(nm));
  if (const auto* t = std::get_if<Tabulated>(&kind_))
    for (size_t i = 0; i < t->nm.size(); ++i)
      if (t->nm[i] >= a_nm && t->nm[i] <= b_nm) m = std::max(m, t->value[i]);
  return m;
}

}  // namespace camsim
