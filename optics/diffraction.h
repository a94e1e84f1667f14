// Diffraction by the circular stop: the Airy PSF at focal-plane sampling, applied to the
// irradiance image band by band as an FFT convolution (OpenCV's dft).
#pragma once

#include <vector>

#include "core/spectrum.h"

namespace camsim {

/// \brief The Airy pattern of a circular aperture: PSF(r) = π/(4(λN)²)·[2J₁(x)/x]², x = πr/(λN),
/// per m² (it integrates to 1 over the plane).
double airyPsf(double r_m, double wavelength_m, double fNumber);

/// \brief The Airy PSF integrated over pixels of the given pitch (supersampled), on a square
/// kernel of side 2·radius + 1 centred on the middle element, row-major. `rawSum` is the energy
/// inside the kernel before it is normalised to sum 1 (the rest lies beyond the radius).
std::vector<float> airyKernel(double wavelength_m, double fNumber, double pitchX_m, double pitchY_m, int& radius,
                              double& rawSum);

/// Radius (in pixels of pitch) that holds 99% of the Airy energy: the encircled energy
/// 1 − J₀²(x) − J₁²(x) reaches 0.99 at x ≈ 63.7.
int airyRadius99(double wavelength_m, double fNumber, double pitch_m);

/// \brief Convolves each band plane of E[(y·W + x)·bands + b] with the Airy PSF at the band's
/// centre wavelength, zero-padded (light diffracted off the sensor is lost).
void applyDiffraction(std::vector<float>& E, int width, int height, const WavelengthGrid& grid, double fNumber,
                      double pitchX_m, double pitchY_m);

}  // namespace camsim
