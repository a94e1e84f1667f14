#include "scene/texture.h"

#include "core/colour_chart.h"
#include "core/input_file.h"

#include <algorithm>
#include <cmath>
#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>
#include <stdexcept>

namespace camsim {

namespace {

float srgbToLinear(float c) {
  return c <= 0.04045f ? c / 12.92f : std::pow((c + 0.055f) / 1.055f, 2.4f);
}

// Logistic step of width ~10 nm centred on `edge`.
double step(double nm, double edge) { return 1.0 / (1.0 + std::exp(-(nm - edge) / 10.0)); }

}  // namespace

void rgbBasis(const WavelengthGrid& grid, BandValues& r, BandValues& g, BandValues& b) {
  r = g = b = BandValues(grid.bands());
  for (int k = 0; k < grid.bands(); ++k) {
    double sr = 0, sg = 0, sb = 0;
    const int sub = 64;
    for (int i = 0; i < sub; ++i) {
      const double nm = grid.lower_nm(k) + (i + 0.5) * (grid.upper_nm(k) - grid.lower_nm(k)) / sub;
      const double toGreen = step(nm, 490.0), toRed = step(nm, 585.0);
      sb += 1.0 - toGreen;
      sg += toGreen * (1.0 - toRed);
      sr += toGreen * toRed;
    }
    r[k] = static_cast<float>(sr / sub);
    g[k] = static_cast<float>(sg / sub);
    b[k] = static_cast<float>(sb / sub);
  }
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
      checkInputFile(desc.imagePath, kMaxImageFileBytes, "image texture");
      cv::Mat img = cv::imread(desc.imagePath, cv::IMREAD_COLOR | cv::IMREAD_ANYDEPTH);
      if (img.empty()) throw std::runtime_error("cannot read image texture '" + desc.imagePath + "'");
      const double scale = img.depth() == CV_16U ? 1.0 / 65535.0 : img.depth() == CV_8U ? 1.0 / 255.0 : 1.0;
      cv::Mat f;
      img.convertTo(f, CV_32FC3, scale);
      cv::Point bad;
      if (!cv::checkRange(f, true, &bad))
        throw std::runtime_error("image texture '" + desc.imagePath + "' has a NaN or infinite texel (first at x " +
                                 std::to_string(bad.x) + ", y " + std::to_string(bad.y) + ")");
      width_ = f.cols;
      height_ = f.rows;
      rgb_.resize(static_cast<size_t>(width_) * height_ * 3);
      for (int y = 0; y < height_; ++y)
        for (int x = 0; x < width_; ++x) {
          const cv::Vec3f bgr = f.at<cv::Vec3f>(y, x);
          float* o = &rgb_[(static_cast<size_t>(y) * width_ + x) * 3];
          for (int c = 0; c < 3; ++c) {
            float v = std::clamp(bgr[2 - c], 0.0f, 1.0f);
            o[c] = desc.imageSrgb ? srgbToLinear(v) : v;
            max_ = std::max(max_, o[c]);
          }
        }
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
      const long i = static_cast<long>(std::floor(tc.uv_m.x / squareSize_m_));
      const long j = static_cast<long>(std::floor(tc.uv_m.y / squareSize_m_));
      return ((i + j) & 1) == 0 ? a_ : b_;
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
      // Nearest texel, v = 0 at the bottom of the image as in OBJ texture coordinates.
      const double u = tc.uv01.x - std::floor(tc.uv01.x);
      const double v = tc.uv01.y - std::floor(tc.uv01.y);
      const int x = std::min(width_ - 1, static_cast<int>(u * width_));
      const int y = std::min(height_ - 1, static_cast<int>((1.0 - v) * height_));
      const float* c = &rgb_[(static_cast<size_t>(y) * width_ + x) * 3];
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
