// Spectra, the wavelength grid the scene renders on, and band-sampled values.
#pragma once

#include <array>
#include <string>
#include <utility>
#include <variant>
#include <vector>

namespace camsim {

/// Largest number of spectral bands a render may carry.
inline constexpr int kMaxBands = 64;

/// \brief One value per spectral band (radiance in W·sr⁻¹·m⁻² per band, a reflectance, ...).
/// Only the first `n` entries are meaningful; arithmetic touches only those, and so do copies
/// (a copy's entries past n are unspecified): a path carries many of these, and copying all 64
/// slots whatever the band count cost a 16-band render 12 % of its time (bench/RESULTS.md).
/// A constructed value is zero past n.
struct BandValues {
  int n = 1;
  std::array<float, kMaxBands> v;

  BandValues() { v.fill(0.0f); }
  explicit BandValues(int bands, float value = 0.0f) : n(bands) {
    for (int i = 0; i < n; ++i) v[i] = value;
    for (int i = n; i < kMaxBands; ++i) v[i] = 0.0f;
  }
  BandValues(const BandValues& o) : n(o.n) { copyBands(o); }
  BandValues& operator=(const BandValues& o) {
    n = o.n;
    copyBands(o);
    return *this;
  }
  float& operator[](int i) { return v[i]; }
  float operator[](int i) const { return v[i]; }

  BandValues& operator+=(const BandValues& o) {
    for (int i = 0; i < n; ++i) v[i] += o.v[i];
    return *this;
  }
  BandValues& operator*=(const BandValues& o) {
    for (int i = 0; i < n; ++i) v[i] *= o.v[i];
    return *this;
  }
  BandValues& operator*=(float s) {
    for (int i = 0; i < n; ++i) v[i] *= s;
    return *this;
  }
  friend BandValues operator*(BandValues a, const BandValues& b) { return a *= b; }
  friend BandValues operator*(BandValues a, float s) { return a *= s; }
  friend BandValues operator+(BandValues a, const BandValues& b) { return a += b; }

  float maxValue() const;
  float sum() const;
  bool isZero() const;

 private:
  void copyBands(const BandValues& o) {
    for (int i = 0; i < n; ++i) v[i] = o.v[i];
  }
};

/// \brief The bands a render carries: n contiguous intervals [edge_i, edge_{i+1}] in nm, and
/// the reference range over which emitters' radiometric quantities are totals: the grid itself,
/// or its lower part [min, reference_max] when the grid reaches beyond where the config's
/// quantities are defined (an automatic grid following a sensor's near-infrared response).
class WavelengthGrid {
 public:
  WavelengthGrid() : WavelengthGrid(380.0, 730.0, 1) {}
  WavelengthGrid(double min_nm, double max_nm, int bands) : WavelengthGrid(min_nm, max_nm, bands, max_nm) {}
  WavelengthGrid(double min_nm, double max_nm, int bands, double reference_max_nm);

  int bands() const { return static_cast<int>(edges_nm_.size()) - 1; }
  double lower_nm(int b) const { return edges_nm_[b]; }
  double upper_nm(int b) const { return edges_nm_[b + 1]; }
  double centre_nm(int b) const { return 0.5 * (edges_nm_[b] + edges_nm_[b + 1]); }
  double min_nm() const { return edges_nm_.front(); }
  double max_nm() const { return edges_nm_.back(); }
  double referenceMin_nm() const { return edges_nm_.front(); }
  double referenceMax_nm() const { return referenceMax_nm_; }

 private:
  std::vector<double> edges_nm_;
  double referenceMax_nm_ = 730.0;
};

/// \brief A continuous spectral shape S(λ), as the config describes it.
/// Reflectances and transmittances are dimensionless; for emitters S is a relative shape whose
/// absolute scale comes from the light's radiometric or photometric quantity.
class Spectrum {
 public:
  /// A constant value over [from_nm, to_nm] (everywhere by default), zero outside: an emitter's
  /// constant spectrum is equal energy over the radiometric reference range only.
  struct Constant { double value = 1.0; double from_nm = 0.0, to_nm = 1e300; };
  /// Linear interpolation between the samples, zero outside them: a table says nothing of the
  /// wavelengths it does not cover, and is never held flat beyond its ends.
  struct Tabulated { std::vector<double> nm, value; };
  struct Blackbody { double temperature_K = 6500.0; };   ///< Planck's law, relative
  struct CieD65 {};
  struct CieA {};
  struct Monochromatic { double wavelength_nm = 555.0; };  ///< a line: emitters only

  using Kind = std::variant<Constant, Tabulated, Blackbody, CieD65, CieA, Monochromatic>;

  Spectrum() = default;
  Spectrum(Kind kind) : kind_(std::move(kind)) {}  // NOLINT: implicit by design
  static Spectrum constant(double v) { return Spectrum(Constant{v}); }

  /// True when S(λ) does not vary with wavelength over [a, b]; a scene of flat spectra renders one band.
  bool isFlatOver(double a_nm, double b_nm) const;
  bool isMonochromatic() const { return std::holds_alternative<Monochromatic>(kind_); }
  /// S at one wavelength (0 for a line away from its wavelength).
  double eval(double nm) const;
  /// ∫ S(λ) dλ over [a, b] in nm (a line contributes 1 when inside).
  double integral(double a_nm, double b_nm) const;
  /// ∫ S(λ)·w(λ) dλ over [a, b] for a weight tabulated on the CIE 5 nm grid (e.g. V(λ)).
  double weightedIntegral(double a_nm, double b_nm, double (*weight)(double)) const;

  /// Band averages (1/Δλ)∫_band S dλ: for reflectances and transmittances.
  BandValues bandAverages(const WavelengthGrid& grid) const;
  /// ∫_band S dλ / ∫_reference S dλ in each band: to spread an emitter's radiometric
  /// quantity, a total over the reference range, over the bands (the bands inside the reference
  /// range sum to 1; a grid reaching beyond it carries the emitter's power there too). A line
  /// puts 1 in the band holding it.
  BandValues bandFractions(const WavelengthGrid& grid) const;
  /// The table's or the bounded constant's support [lo, hi], or [0, ∞) when unbounded.
  std::pair<double, double> support() const;
  /// Largest value over [a, b]: to check reflectances ≤ 1.
  double maxOver(double a_nm, double b_nm) const;

  const Kind& kind() const { return kind_; }

 private:
  Kind kind_ = Constant{1.0};
};

/// CIE 1931 2° colour-matching functions x̄, ȳ, z̄ (ȳ = photopic V(λ)), linear between the
/// 5 nm samples of the CIE table over 380–780 nm, zero outside.
double cieX(double nm);
double cieY(double nm);
double cieZ(double nm);
/// CIE standard illuminant D65 relative spectral power (100 at 560 nm), 5 nm table, 380–780 nm.
double cieD65(double nm);
/// CIE standard illuminant A (CIE 15:2004 eq. 3.1, 100 at 560 nm).
double cieA(double nm);
/// Planck spectral radiance in W·sr⁻¹·m⁻²·nm⁻¹ at temperature T.
double planckRadiance(double nm, double temperature_K);

}  // namespace camsim
