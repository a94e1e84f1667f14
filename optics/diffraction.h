// Diffraction by the stop: its point-spread function at focal-plane sampling — the Airy
// pattern of a circle, or the squared Fourier transform of a regular polygon (aperture blades),
// with its star of spikes — applied to the irradiance image band by band as an FFT convolution
// (OpenCV's dft). The kernel is not renormalised: the energy it does not hold is reported.
#pragma once

#include <cstdint>
#include <vector>

#include "core/spectrum.h"

namespace camsim {

/// \brief The Airy pattern of a circular aperture: PSF(r) = π/(4(λN)²)·[2J₁(x)/x]², x = πr/(λN),
/// per m² (it integrates to 1 over the plane).
double airyPsf(double r_m, double wavelength_m, double fNumber);

/// \brief The stop whose diffraction pattern is computed: a circle (blades = 0) or a regular
/// polygon of `blades` sides whose first vertex lies at `rotation_rad` from the x axis, of the
/// same area as the circle of working f-number N.
struct StopShape {
  int blades = 0;
  double rotation_rad = 0.0;
};

/// \brief The PSF of a stop shape at focal-plane point (x, y) (m), per m²: |P̂(k)|²/(π·4λ²N²)
/// with P̂ the Fourier transform of the stop scaled to unit equal-area radius and k = π(x, y)/(λN)
/// (for a circle, the Airy pattern). Integrates to 1 over the plane (Parseval).
double stopPsf(double x_m, double y_m, double wavelength_m, double fNumber, const StopShape& stop);

/// Radius (in pixels of pitch) that holds 99% of the Airy energy: the encircled energy
/// 1 − J₀²(x) − J₁²(x) reaches 0.99 at x ≈ 63.7. Inside it the PSF is evaluated exactly.
int airyRadius99(double wavelength_m, double fNumber, double pitch_m);

/// \brief The kernel's radius in pixels: the exact core (airyRadius99) and a tail beyond it to
/// 10× that for a circle (the Airy tail, from the asymptotic series of J₁: 0.1 % of the energy
/// lies further out) or 4× for a polygon (its exact transform), but never beyond the sensor's
/// diagonal, past which no diffracted light can land on it (the core too is cut there).
int diffractionKernelRadius(double wavelength_m, double fNumber, double pitch_m, const StopShape& stop,
                            int sensorWidth, int sensorHeight);

/// \brief A pixel-integrated PSF on a square of side 2·radius + 1 centred on the middle element,
/// row-major. `energy` is its sum, the fraction of the PSF's energy on the kernel (not
/// renormalised: the rest falls beyond the kernel). `exactEvaluations` counts the Bessel or
/// polygon-transform evaluations it took.
struct DiffractionKernel {
  std::vector<float> k;
  int radius = 0;
  double energy = 0.0;
  uint64_t exactEvaluations = 0;
};
DiffractionKernel diffractionKernel(double wavelength_m, double fNumber, double pitchX_m, double pitchY_m,
                                    const StopShape& stop, int radius);

/// What a diffraction pass did, for metadata.
struct DiffractionReport {
  int kernelRadius_px = 0;        ///< at the longest band
  double minKernelEnergy = 1.0;   ///< the smallest fraction of PSF energy a band's kernel held
};

/// \brief Convolves each band plane of E[(y·W + x)·bands + b] with the stop's PSF at the band's
/// centre wavelength, zero-padded (light diffracted off the image is lost). sensorWidth and
/// sensorHeight bound the kernel (diffractionKernelRadius).
DiffractionReport applyDiffraction(std::vector<float>& E, int width, int height, const WavelengthGrid& grid,
                                   double fNumber, double pitchX_m, double pitchY_m, const StopShape& stop,
                                   int sensorWidth, int sensorHeight);

}  // namespace camsim
