// Reflectance textures: uniform spectra, a procedural checkerboard and images (via OpenCV), the
// checkerboard and images filtered over each sample's footprint.
#pragma once

#include <glm/vec2.hpp>
#include <glm/vec3.hpp>
#include <memory>
#include <vector>

#include "core/spectrum.h"
#include "scene/mipmap.h"
#include "scene/scene_desc.h"

namespace camsim {

/// \brief Where a texture is looked up: uv in [0,1]² and the same point in metres on the surface,
/// with the region of each that the sample stands for (empty: a point).
struct TexCoord {
  glm::dvec2 uv01{0.0};
  glm::dvec2 uv_m{0.0};
  Footprint fp01, fpM;
};

/// \brief A band-sampled reflectance that can vary over a surface.
class Texture {
 public:
  /// Builds from the description; loads images (throws on unreadable files).
  Texture(const TextureDesc& desc, const WavelengthGrid& grid);

  /// The reflectance at tc: a checkerboard averaged over the footprint exactly (box filter), an
  /// image by its mip-map (bilinear for a point); the test charts point-sampled.
  BandValues eval(const TexCoord& tc) const;
  /// True when the value depends on the footprint (a checkerboard or an image).
  bool filtered() const { return kind_ == TextureDesc::Kind::Checker || kind_ == TextureDesc::Kind::Image; }
  /// Largest reflectance in any band anywhere: for energy checks.
  float maxValue() const { return max_; }
  bool isUniform() const { return kind_ == TextureDesc::Kind::Uniform; }

 private:
  TextureDesc::Kind kind_;
  BandValues a_, b_;
  double squareSize_m_ = 1.0;
  glm::dvec2 edgeNormal_{1.0, 0.0};
  std::vector<BandValues> patches_;  // colour chart, row-major from the top left
  int spokes_ = 36;
  MipMap image_;
  glm::vec3 factor_{1.0f};
  BandValues basisR_, basisG_, basisB_;
  float max_ = 0.0f;
};

/// \brief The largest reflectance a described texture takes over [min, max] nm, before it is
/// built: of its spectra, the colour chart's white patch (0.891 at its peak, Ohta's data) or
/// its surround, and 1 for an image (texels are at most 1).
double maxReflectance(const TextureDesc& t, double minNm, double maxNm);

/// \brief Band averages of a smooth three-function partition of unity over wavelength (blue below
/// ~490 nm, green to ~585 nm, red above): how camsim lifts an RGB texel to a reflectance spectrum.
/// White (1,1,1) maps to a flat 1; a grey texel to a flat spectrum.
void rgbBasis(const WavelengthGrid& grid, BandValues& r, BandValues& g, BandValues& b);
/// The same partition as a spectrum: r·R(λ) + g·G(λ) + b·B(λ), tabulated every 5 nm over the
/// visible 380–730 nm that RGB describes (zero beyond: an RGB colour says nothing of the infrared).
Spectrum rgbSpectrum(const glm::dvec3& rgb);

}  // namespace camsim
