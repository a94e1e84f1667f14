// The sensor interface: focal-plane irradiance per band → photons → electrons → noise → DN,
// following the EMVA 1288 linear camera model.
#pragma once

#include <array>
#include <cstdint>
#include <limits>
#include <memory>
#include <optional>
#include <span>
#include <string>
#include <vector>

#include "core/irradiance_image.h"
#include "core/noise_budget.h"
#include "core/pixel_array.h"
#include "core/spectrum.h"
#include "sensor/qe_curves.h"

namespace camsim {

enum class Cfa { Mono, RGGB, BGGR, GRBG, GBRG };
/// The config and metadata name of a pattern: "mono", "RGGB", ...
const char* cfaName(Cfa c);
/// The pattern as seen from pixel (x0, y0) of a sensor whose pattern, seen from (0, 0), is c:
/// a region of interest at an odd column or row starts on another colour (RGGB at x0 = 1 reads
/// GRBG, at y0 = 1 GBRG, at both BGGR).
Cfa cfaSeenFrom(Cfa c, int x0, int y0);

/// \brief A sensor as its datasheet describes it, in SI units. Defaults: a generic 3.45 µm
/// global-shutter CMOS of the IMX250 class.
struct SensorDesc {
  std::string model = "generic";             ///< the camera model raw files name (DNG Model)
  double exposureTime_s = 3e-3;
  Cfa cfa = Cfa::Mono;
  /// Quantum efficiency per channel: one curve (mono) or R, G, B (colour filter included).
  std::vector<Spectrum> qe = {genericMonoQe()};
  Spectrum irCut = Spectrum::constant(1.0);  ///< IR-cut filter transmittance
  double darkCurrent_e_per_s = 0.0;          ///< at the reference temperature
  double darkReferenceTemperature_C = 25.0;
  double darkDoublingTemperature_C = 6.5;    ///< dark current doubles every this many kelvin
  double temperature_C = 25.0;
  double readNoise_e = 2.0;                  ///< temporal dark noise without dark current, rms
  bool readNoiseTukey = false;               ///< Tukey-lambda instead of Gaussian
  double tukeyLambda = 0.14;
  double rowNoise_e = 0.0, columnNoise_e = 0.0;  ///< temporal, rms
  double dsnu_e = 0.0;                       ///< dark signal non-uniformity, rms
  double prnu = 0.0;                         ///< photo-response non-uniformity, rms fraction
  double fullWell_e = 10000.0;
  /// Read noise added after the analogue gain (output-referred), e⁻ rms at analogue gain 1: the
  /// DN variance is K₁²·(g²·σ_read² + σ_post²), so the input-referred noise falls as g rises.
  double readNoisePostGain_e = 0.0;
  /// Response nonlinearity: the pixel's signal for a charge q is q·(1 − β·q/FW) (the sense
  /// node's capacitance grows as it fills), β the shortfall from linear at the full well (0: off).
  double nonlinearity = 0.0;
  /// Crosstalk: per CFA site (R, Gr, Gb, B; one kernel for mono), the 3×3 fractions of a pixel's
  /// photo-charge that its neighbours at (dx, dy) ∈ {−1, 0, 1}² collect, row-major, each kernel
  /// summing to 1 (charge is conserved). Empty: off.
  std::vector<std::array<double, 9>> crosstalk;
  /// Pixel defects at these rates, the map fixed by the sensor seed (off: 0).
  struct Defects {
    double hotFraction = 0.0, deadFraction = 0.0, stuckFraction = 0.0;
    double hotDarkCurrent_e_per_s = 1e4;  ///< a hot pixel's extra dark current
    double stuckDN = -1.0;                ///< a stuck pixel's code; < 0: the ADC's top code
    bool any() const { return hotFraction > 0.0 || deadFraction > 0.0 || stuckFraction > 0.0; }
  } defects;
  double systemGain_DN_per_e = 0.1;          ///< K at analogue gain 1 (conversion gain × ADC)
  double analogueGain = 1.0;
  int adcBits = 12;
  double blackLevel_DN = 0.0;
  uint64_t seed = 1;                         ///< sensor seed: fixes the FPN of this sensor instance
  std::optional<uint64_t> frameSeed;         ///< temporal-noise seed; render.seed when unset
  struct Switches {
    bool shot = true, dark = true, read = true, rowColumn = true, dsnu = true, prnu = true,
         fullWell = true;
  } noise;
  /// \brief Readout timing: a global shutter exposes every row together; a rolling shutter
  /// starts row y's exposure y·lineTime_s after row 0's. Reading a frame out takes
  /// rows·lineTime_s either way (0: not modelled).
  struct Readout {
    bool rolling = false;
    double lineTime_s = 0.0;
  } readout;

  /// System gain K = conversion gain × analogue gain, DN/e⁻.
  double K() const { return systemGain_DN_per_e * analogueGain; }
  /// Dark current at the sensor temperature: I·2^((T − T_ref)/T_double), e⁻/s.
  double darkCurrentAtTemperature_e_per_s() const;
  int channels() const { return cfa == Cfa::Mono ? 1 : 3; }
};

/// \brief A frame of digital numbers, row-major, top row first.
struct RawFrame {
  int width = 0, height = 0, bits = 12;
  std::vector<uint16_t> dn;
  size_t saturated = 0;  ///< pixels clipped at the full well or at the ADC's top code
};

/// Mean photons on a pixel of area A during t from irradiance E at one wavelength:
/// μp = A·t·E·λ/(hc).
double photonCount(double irradiance_W_per_m2, double wavelength_nm, double area_m2, double time_s);

/// \brief A frame's photo-electron means before the fixed pattern and the noise: per pixel, its
/// band irradiance weighted by its channel's band weights, as Sensor::expose computes them. Made
/// once for several exposures of one irradiance by sensors alike in those weights (a sweep
/// point's two frames; its points that differ only in gain): Sensor::photoMeans.
struct PhotoMeans {
  const float* E = nullptr;  ///< the irradiance they are of
  std::string key;           ///< the Sensor::meansKey of the sensors they serve
  std::vector<double> e;     ///< photo-electrons per pixel, row-major (before PRNU and defects)
};

/// \brief A sensor instance: its per-band responses and fixed pattern are computed once here.
class Sensor {
 public:
  /// The sensor of `desc` over the pixel array's region of interest (or the whole array), for
  /// irradiance on `grid`. The CFA phase, the fixed pattern and the noise keys follow the full
  /// array's pixel coordinates, so a region's frame is the crop of the full frame.
  Sensor(const SensorDesc& desc, const PixelArray& pixels, const WavelengthGrid& grid);

  const SensorDesc& desc() const { return desc_; }
  /// CFA channel (0 = R or mono, 1 = G, 2 = B) at pixel (x, y) of the frame.
  int channelAt(int x, int y) const;
  /// The crosstalk kernel of the pixel at frame (x, y): its CFA site's.
  const std::array<double, 9>& crosstalkKernel(int x, int y) const;
  /// The frame's pattern as seen from its first pixel (the region of interest's origin).
  Cfa frameCfa() const { return cfaSeenFrom(desc_.cfa, x0_, y0_); }
  /// Mean photo-electrons of one pixel (no dark current, no FPN) from its band irradiance.
  double meanPhotoElectrons(const float* E, int channel) const;
  /// Mean dark electrons per pixel during the exposure.
  double meanDarkElectrons() const { return darkElectrons_; }
  /// \brief Exposes one frame: band irradiance E[(y·W + x)·bands + b] in W/m² → DN. Temporal
  /// noise is keyed by (frameSeed, pixel). meanElectrons, when given, receives the expected
  /// electrons per pixel before noise (ground truth). Callers use exposeFrame.
  /// `means`, when given, are photoMeans(E) of this sensor or one with the same meansKey (else
  /// std::invalid_argument): the frame is the one expose computes without them.
  RawFrame expose(const float* E, uint64_t frameSeed, int threads, std::vector<float>* meanElectrons,
                  const PhotoMeans* means = nullptr) const;
  /// Everything a frame's photo-electron means depend on but the irradiance: the frame's size,
  /// its CFA phase, the bands and each channel's band weights (their bytes).
  std::string meansKey() const;
  /// The photo-electron means of irradiance E (as expose takes it), for expose.
  PhotoMeans photoMeans(const float* E, int threads) const;
  /// Whether expose uses means given to it: not with crosstalk, whose collected means it makes.
  bool takesMeans() const { return desc_.crosstalk.empty(); }
  /// The data a render needs to sample to a noise budget of `fraction` against this sensor.
  NoiseBudget noiseBudget(double fraction) const;
  int width() const { return width_; }
  int height() const { return height_; }
  int bands() const { return bands_; }
  /// The terms of the chain that run, in order (metadata).
  std::vector<std::string> stages() const;
  /// Electrons per band per unit irradiance of each channel: A·t·(1/Δλ)∫λ·QE·T_IR dλ/(hc).
  const std::vector<BandValues>& electronsPerIrradiance() const { return weights_; }
  /// PRNU gain and DSNU offset maps (empty when off). Drawn once per seed, geometry and rms:
  /// sensor instances alike in those share them while any of them lives.
  std::span<const float> prnuGain() const { return {prnuGain_, prnuGain_ ? pixelCount() : 0}; }
  std::span<const float> dsnuOffset_e() const { return {dsnu_, dsnu_ ? pixelCount() : 0}; }
  /// The fixed-pattern maps, shared (sensor.cpp).
  struct FixedPattern;
  /// The defect of each frame pixel: 0 none, else one of these (empty when defects are off).
  enum Defect : uint8_t { kNoDefect = 0, kHot = 1, kDead = 2, kStuck = 3 };
  const std::vector<uint8_t>& defectMap() const { return defects_; }

 private:
  SensorDesc desc_;
  uint64_t keyOf(int x, int y) const { return static_cast<uint64_t>(y + y0_) * fullWidth_ + (x + x0_); }
  int width_, height_, bands_;
  int x0_ = 0, y0_ = 0, fullWidth_ = 0;
  std::vector<BandValues> weights_;  // per channel
  double darkElectrons_ = 0.0;
  size_t pixelCount() const { return static_cast<size_t>(width_) * height_; }
  std::shared_ptr<const FixedPattern> fixedPattern(double prnuRms, double dsnuRms) const;
  std::shared_ptr<const FixedPattern> fpn_;
  const float* prnuGain_ = nullptr;  ///< into fpn_; null when off
  const float* dsnu_ = nullptr;
  std::vector<uint8_t> defects_;
  double tukeyInvStd_ = 1.0;
  /// Mean electrons beyond which a pixel fills its well whatever the draw (∞: never certain).
  double clipCertainAbove_ = std::numeric_limits<double>::infinity();
};

/// \brief A raw frame and, when asked for, the expected electrons per pixel before noise.
struct ExposedFrame {
  RawFrame raw;
  std::vector<float> electrons;  ///< photo + dark electrons per pixel (empty unless asked for)
};

/// \brief The sensor stage: exposes an irradiance image (its size and bands must be the
/// sensor's; std::invalid_argument otherwise) with temporal noise keyed by frameSeed.
ExposedFrame exposeFrame(const Sensor& sensor, const IrradianceImage& image, uint64_t frameSeed, int threads,
                         bool electrons = false, const PhotoMeans* means = nullptr);

}  // namespace camsim
