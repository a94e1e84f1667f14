// Spectra, the wavelength grid the scene renders on, and band-sampled values.
#pragma once

#include <array>
#include <string>
#include <variant>
#include <vector>

namespace camsim {

/// Largest number of spectral bands a render may carry.
inline constexpr int kMaxBands = 64;

/// \brief One value per spectral band (radiance in W·sr⁻¹·m⁻² per band, a reflectance, ...).
/// Only the first `n` entries are meaningful; arithmetic touches only those.
struct BandValues {
  int n = 1;
  std::array<float, kMaxBands> v{};

  BandValues() = default;
  explicit BandValues(int bands, float value = 0.0f) : n(bands) {
    for (int i = 0; i < n; ++i) v[i] = value;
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
};

/// \brief The bands a render carries: n contiguous intervals [edge_i, edge_{i+1}] in nm.
class WavelengthGrid {
 public:
  WavelengthGrid() : WavelengthGrid(380.0, 730.0, 1) {}
  WavelengthGrid(double min_nm, double max_nm, int bands);

  int bands() const { return static_cast<int>(edges_nm_.size()) - 1; }
  double lower_nm(int b) const { return edges_nm_[b]; }
  double upper_nm(int b) const { return edges_nm_[b + 1]; }
  double centre_nm(int b) const { return 0.5 * (edges_nm_[b] + edges_nm_[b + 1]); }
  double min_nm() const { return edges_nm_.front(); }
  double max_nm() const { return edges_nm_.back(); }

 private:
  std::vector<double> edges_nm_;
};

/// \brief A continuous spectral shape S(λ), as the config describes it.
/// Reflectances and transmittances are dimensionless; for emitters S is a relative shape whose
/// absolute scale comes from the light's radiometric or photometric quantity.
class Spectrum {
 public:
  struct Constant { double value = 1.0; };
  struct Tabulated { std::vector<double> nm, value; };   ///< linear interpolation, held flat outside
  struct Blackbody { double temperature_K = 6500.0; };   ///< Planck's law, relative
  struct CieD65 {};
  struct CieA {};
  struct Monochromatic { double wavelength_nm = 555.0; };  ///< a line: emitters only

  using Kind = std::variant<Constant, Tabulated, Blackbody, CieD65, CieA, Monochromatic>;

  Spectrum() = default;
  Spectrum(Kind kind) : kind_(std::move(kind)) {}  // NOLINT: implicit by design
  static Spectrum constant(double v) { return Spectrum(Constant{v}); }

  /// True when S(λ) does not vary with wavelength; a scene of flat spectra renders one band.
  bool isFlat() const;
  bool isMonochromatic() const { return std::holds_alternative<Monochromatic>(kind_); }
  /// S at one wavelength (0 for a line away from its wavelength).
  double eval(double nm) const;
  /// ∫ S(λ) dλ over [a, b] in nm (a line contributes 1 when inside).
  double integral(double a_nm, double b_nm) const;
  /// ∫ S(λ)·w(λ) dλ over [a, b] for a weight tabulated on the CIE 5 nm grid (e.g. V(λ)).
  double weightedIntegral(double a_nm, double b_nm, double (*weight)(double)) const;

  /// Band averages (1/Δλ)∫_band S dλ: for reflectances and transmittances.
  BandValues bandAverages(const WavelengthGrid& grid) const;
  /// The fraction of ∫_grid S dλ that falls in each band (sums to 1): to spread an emitter's
  /// total radiometric quantity over the bands.
  BandValues bandFractions(const WavelengthGrid& grid) const;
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
