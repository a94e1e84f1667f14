#include "scene/texture.h"

#include "core/colour_chart.h"

#include <algorithm>
#include <cmath>
#include <glm/geometric.hpp>

namespace camsim {

namespace {

// The mean over [x − h, x + h] of the square wave that is +1 on [0, 1) and −1 on [1, 2)
// (period 2), from its integral, the triangle wave F (F(0) = 0, F(1) = 1, F(2) = 0).
double boxSquareWave(double x, double h) {
  if (!(h > 1e-12)) return x - 2.0 * std::floor(0.5 * x) < 1.0 ? 1.0 : -1.0;
  auto F = [](double t) {
    const double r = t - 2.0 * std::floor(0.5 * t);
    return r < 1.0 ? r : 2.0 - r;
  };
  return (F(x + h) - F(x - h)) / (2.0 * h);
}

// Logistic step of width ~10 nm centred on `edge`.
double step(double nm, double edge) { return 1.0 / (1.0 + std::exp(-(nm - edge) / 10.0)); }

// The red, green and blue weights of the partition at one wavelength (they sum to 1).
glm::dvec3 partition(double nm) {
  const double toGreen = step(nm, 490.0), toRed = step(nm, 585.0);
  return {toGreen * toRed, toGreen * (1.0 - toRed), 1.0 - toGreen};
}

}  // namespace

void rgbBasis(const WavelengthGrid& grid, BandValues& r, BandValues& g, BandValues& b) {
  r = g = b = BandValues(grid.bands());
  for (int k = 0; k < grid.bands(); ++k) {
    double sr = 0, sg = 0, sb = 0;
    const int sub = 64;
    for (int i = 0; i < sub; ++i) {
      const double nm = grid.lower_nm(k) + (i + 0.5) * (grid.upper_nm(k) - grid.lower_nm(k)) / sub;
      const glm::dvec3 w = partition(nm);
      sr += w.x;
      sg += w.y;
      sb += w.z;
    }
    r[k] = static_cast<float>(sr / sub);
    g[k] = static_cast<float>(sg / sub);
    b[k] = static_cast<float>(sb / sub);
  }
}

Spectrum rgbSpectrum(const glm::dvec3& rgb) {
  Spectrum::Tabulated t;
  for (double nm = 380.0; nm <= 730.0; nm += 5.0) {
    t.nm.push_back(nm);
    t.value.push_back(glm::dot(rgb, partition(nm)));
  }
  return Spectrum(t);
}

Texture::Texture(const TextureDesc& desc, const WavelengthGrid& grid) : kind_(desc.kind) {
  switch (kind_) {
    case TextureDesc::Kind::Uniform:
      a_ = desc.value.bandAverages(grid);
      max_ = a_.maxValue();
      break;
    case TextureDesc::Kind::Checker:
    case TextureDesc::Kind::SlantedEdge:
    case TextureDesc::Kind::SiemensStar:
      a_ = desc.a.bandAverages(grid);
      b_ = desc.b.bandAverages(grid);
      squareSize_m_ = desc.squareSize_m;
      edgeNormal_ = {std::cos(desc.edgeAngle_rad), std::sin(desc.edgeAngle_rad)};
      spokes_ = desc.spokes;
      max_ = std::max(a_.maxValue(), b_.maxValue());
      break;
    case TextureDesc::Kind::ColourChart: {
      a_ = desc.a.bandAverages(grid);  // the chart's black surround
      max_ = a_.maxValue();
      for (const chart::Patch& p : chart::kColorCheckerOhta) {
        Spectrum::Tabulated t;
        for (int i = 0; i < chart::kSamples; ++i) {
          t.nm.push_back(chart::kStart_nm + i * chart::kStep_nm);
          t.value.push_back(p.reflectance[i]);
        }
        patches_.push_back(Spectrum(t).bandAverages(grid));
        max_ = std::max(max_, patches_.back().maxValue());
      }
      break;
    }
    case TextureDesc::Kind::Image: {
      if (desc.imageData) image_ = MipMap::decode(desc.imageData->bytes, desc.imageSrgb, "image texture " + desc.imageData->name);
      else if (!desc.imagePath.empty()) image_ = MipMap::load(desc.imagePath, desc.imageSrgb, "image texture");
      else image_ = MipMap(1, 1, {1.0f, 1.0f, 1.0f});
      factor_ = glm::vec3(desc.imageFactor);
      max_ = image_.maxValue() * std::max({factor_.x, factor_.y, factor_.z});
      rgbBasis(grid, basisR_, basisG_, basisB_);
      break;
    }
  }
}

BandValues Texture::eval(const TexCoord& tc) const {
  switch (kind_) {
    case TextureDesc::Kind::Uniform:
      return a_;
    case TextureDesc::Kind::Checker: {
      if (tc.fpM.empty()) {
        const long i = static_cast<long>(std::floor(tc.uv_m.x / squareSize_m_));
        const long j = static_cast<long>(std::floor(tc.uv_m.y / squareSize_m_));
        return ((i + j) & 1) == 0 ? a_ : b_;
      }
      // The board is (a + b)/2 + (a − b)/2·s(x)·s(y) with s the square wave of period two squares:
      // over each probe's box the mean of the product is the product of the means.
      const double inv = 1.0 / squareSize_m_;
      const FootprintProbes p(tc.fpM, glm::dvec2(inv));
      double m = 0.0;
      for (int i = 0; i < p.count; ++i) {
        const glm::dvec2 c = (tc.uv_m + p.step * (i - 0.5 * (p.count - 1))) * inv;
        m += boxSquareWave(c.x, p.halfBox.x * inv) * boxSquareWave(c.y, p.halfBox.y * inv);
      }
      m /= p.count;
      BandValues out(a_.n);
      for (int k = 0; k < out.n; ++k) out[k] = static_cast<float>(0.5 * (a_[k] + b_[k]) + 0.5 * (a_[k] - b_[k]) * m);
      return out;
    }
    case TextureDesc::Kind::SlantedEdge: {
      // A straight edge through the centre of the [0,1]² domain, tilted from the v axis; `a`
      // on its −u side.
      const double du = tc.uv01.x - 0.5, dv = tc.uv01.y - 0.5;
      return du * edgeNormal_.x - dv * edgeNormal_.y < 0.0 ? a_ : b_;
    }
    case TextureDesc::Kind::SiemensStar: {
      // 2·spokes alternating sectors inside the inscribed circle, `b` around it.
      const double du = tc.uv01.x - 0.5, dv = tc.uv01.y - 0.5;
      if (du * du + dv * dv > 0.25) return b_;
      const double angle = std::atan2(dv, du) + 3.14159265358979323846;
      const long sector = static_cast<long>(std::floor(angle * spokes_ / 3.14159265358979323846));
      return (sector & 1) == 0 ? a_ : b_;
    }
    case TextureDesc::Kind::ColourChart: {
      // 6 × 4 patches over [0,1]², the top row (v near 1) first, each patch the central 80% of
      // its cell on the black surround.
      const double u = tc.uv01.x * 6.0, v = (1.0 - tc.uv01.y) * 4.0;
      const int col = static_cast<int>(std::floor(u)), row = static_cast<int>(std::floor(v));
      if (col < 0 || col > 5 || row < 0 || row > 3) return a_;
      const double fu = u - col, fv = v - row;
      if (fu < 0.1 || fu > 0.9 || fv < 0.1 || fv > 0.9) return a_;
      return patches_[row * 6 + col];
    }
    case TextureDesc::Kind::Image: {
      // v = 0 at the bottom of the image as in OBJ texture coordinates; repeating outside [0,1]².
      const glm::vec3 c = image_.lookup(tc.uv01, tc.fp01) * factor_;
      BandValues out(basisR_.n);
      for (int k = 0; k < out.n; ++k) out[k] = c[0] * basisR_[k] + c[1] * basisG_[k] + c[2] * basisB_[k];
      return out;
    }
  }
  return a_;
}

double maxReflectance(const TextureDesc& t, double minNm, double maxNm) {
  switch (t.kind) {
    case TextureDesc::Kind::Uniform: return t.value.maxOver(minNm, maxNm);
    case TextureDesc::Kind::Checker:
    case TextureDesc::Kind::SlantedEdge:
    case TextureDesc::Kind::SiemensStar:
      return std::max(t.a.maxOver(minNm, maxNm), t.b.maxOver(minNm, maxNm));
    case TextureDesc::Kind::ColourChart: return std::max(0.891, t.a.maxOver(minNm, maxNm));
    case TextureDesc::Kind::Image: return 1.0;
  }
  return 1.0;
}

}  // namespace camsim
