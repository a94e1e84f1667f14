// Image maps with mip-maps: bilinear lookups, and lookups filtered over a footprint (trilinear,
// with probes along a stretched footprint's long axis).
//   L. Williams 1983, "Pyramidal Parametrics" (SIGGRAPH); the probe scheme as in GPUs'
//   anisotropic filtering (e.g. the footprint assembly of Schilling, Knittel & Straßer 1996,
//   "Texram: a smart memory for texturing", IEEE CG&A 16(3)).
#pragma once

#include <glm/vec2.hpp>
#include <glm/vec3.hpp>
#include <string>
#include <vector>

namespace camsim {

/// \brief The region of texture space one sample stands for: the parallelogram spanned by two
/// axis vectors (full widths) about the lookup point. Zero axes: a point.
struct Footprint {
  glm::dvec2 a{0.0}, b{0.0};
  bool empty() const { return a == glm::dvec2(0.0) && b == glm::dvec2(0.0); }
};

/// \brief A footprint split into probes along its long axis, so that each probe is about as
/// wide as it is long: where to look up and how wide each look is.
struct FootprintProbes {
  static constexpr int kMaxProbes = 16;
  int count = 1;
  glm::dvec2 step{0.0};  ///< from one probe's centre to the next (the first is at −(count−1)/2 steps)
  glm::dvec2 minor{0.0};    ///< the footprint's short axis (each probe spans step × minor)
  glm::dvec2 halfBox{0.0};  ///< each probe's axis-aligned half-widths: the probe's bounding box
  /// `scale` maps the footprint to the space its anisotropy is judged in (texels for an image).
  FootprintProbes(const Footprint& f, glm::dvec2 scale);
};

/// \brief An RGB image and its mip-map pyramid, addressed by uv ∈ [0,1]² with v = 0 at the image's
/// bottom row (OBJ's and OpenGL's convention), repeating outside.
class MipMap {
 public:
  MipMap() = default;
  /// Level 0 from linear RGB, row-major, top row first, 3 floats a texel; each coarser level
  /// halves the size (rounding up) and averages the texels it covers, weighted by area, so that
  /// every level keeps the image's mean.
  MipMap(int width, int height, std::vector<float> rgb);
  /// Reads an image with OpenCV (8/16-bit scaled to [0,1], float as it is), clamped to [0,1] and
  /// decoded from sRGB when `srgb`. `what` names it in errors (std::runtime_error).
  static MipMap load(const std::string& path, bool srgb, const std::string& what);
  /// Decodes an image file's bytes (PNG, JPEG, … as OpenCV reads them) the same way.
  static MipMap decode(const std::string& bytes, bool srgb, const std::string& what);

  int width() const { return levels_.empty() ? 0 : levels_[0].w; }
  int height() const { return levels_.empty() ? 0 : levels_[0].h; }
  int levels() const { return static_cast<int>(levels_.size()); }
  float maxValue() const { return max_; }
  /// Texel (x, y) of a level, y from the top row.
  glm::vec3 texel(int level, int x, int y) const;
  /// Bilinear interpolation of level 0 (the footprint empty), else the average of trilinear
  /// lookups over the footprint's probes, each at the level whose texels are as wide as the probe.
  glm::vec3 lookup(glm::dvec2 uv, const Footprint& f) const;
  /// Bilinear interpolation of one level (fractional texel centres at (i + ½)/size).
  glm::vec3 bilinear(int level, glm::dvec2 uv) const;

 private:
  struct Level {
    int w = 0, h = 0;
    std::vector<float> rgb;
  };
  glm::vec3 trilinear(glm::dvec2 uv, double widthTexels) const;
  std::vector<Level> levels_;
  float max_ = 0.0f;
};

}  // namespace camsim
