// ISO 12233 slanted-edge spatial frequency response (e-SFR): `camsim sfr` renders a slanted
// edge through the configured camera (or reads a raw frame) and measures its SFR and MTF50.
#pragma once

#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include "sim/config.h"

namespace camsim {

/// \brief An image to analyse: values per pixel (linear, black level removed) and which pixels
/// may be used (all, or one CFA colour's sites).
struct EdgeImage {
  int width = 0, height = 0;
  std::vector<double> value;  ///< row-major
  std::vector<uint8_t> use;   ///< 1 where the pixel takes part (empty: every pixel)
  int border = 0;             ///< rows and columns this far from the frame's edge are left out
};

/// \brief The e-SFR of a near-vertical (or, transposed, near-horizontal) edge.
struct SfrResult {
  std::vector<double> frequency_cy_per_px;  ///< perpendicular to the edge, 0 … 1 cy/px
  std::vector<double> sfr;                  ///< normalised to 1 at 0
  double mtf50_cy_per_px = 0.0;             ///< first crossing of 0.5 (0 when none below 1 cy/px)
  double edgeAngle_deg = 0.0;               ///< from the image's columns (rows when transposed)
  bool transposed = false;                  ///< the edge runs along the rows
  int rowsUsed = 0;
  double lowSide = 0.0, highSide = 0.0;     ///< the ESF's plateaus (signal units)
};

/// \brief ISO 12233:2017 e-SFR: per row, the centroid of the derivative (Hamming-windowed) locates
/// the edge; a line fitted to the centroids gives its angle; every used pixel's horizontal
/// distance to the line bins into a 4× oversampled edge-spread function over ±`halfWidth_px`;
/// its central difference, Hamming-windowed about its centroid, is the line-spread function,
/// whose DFT modulus over its DC value is the SFR. Corrected for the central difference's own
/// response sin(2πfΔ)/(2πfΔ) and for the ¼-px bins' sinc(fΔ), frequencies scaled by 1/cos θ to
/// the edge's normal. Throws ConfigError (with `what` naming the input) when no usable edge
/// is found.
SfrResult slantedEdgeSfr(const EdgeImage& img, double halfWidth_px, const std::string& what);

/// The closed-form MTF of a diffraction-limited circular pupil at spatial frequency ν
/// (cycles/m), wavelength λ and working f-number N: (2/π)(acos s − s√(1 − s²)), s = νλN ≤ 1.
double circularPupilMtf(double nu_per_m, double wavelength_m, double workingFNumber);

struct SfrOptions {
  std::string outDir;
  int threads = 1;
  std::string rawPath;        ///< analyse this raw PNG instead of rendering
  double angle_deg = 5.0;     ///< the rendered edge's tilt
  double contrast = 4.0;      ///< the rendered target's reflectance ratio (ISO 12233:2017: 4:1)
  double wavelength_nm = 0;   ///< light of this line (0: CIE D65)
  double halfWidth_px = 64;   ///< the ESF's extent either side of the edge (less where the frame ends)
  /// The config again with these overrides on top of its own (the target replaces the scene).
  std::function<Config(const std::vector<Override>&)> reload;
};

/// Runs `camsim sfr`: sfr.csv, sfr.png, sfr.json in the output folder. Returns MTF50 (cy/px).
double runSfr(const Config& cfg, const SfrOptions& opts);

}  // namespace camsim
