#include "scene/light.h"

#include <cmath>
#include <glm/geometric.hpp>
#include <glm/mat3x3.hpp>

#include "scene/geometry.h"
#include "scene/sky.h"
#include "scene/texture.h"

#include <algorithm>
#include <fmt/format.h>
#include <stdexcept>
#include <vector>

namespace camsim {

Affine Affine::from(const TransformDesc& t) {
  const double rx = t.rotate_deg.x * kPi / 180.0, ry = t.rotate_deg.y * kPi / 180.0,
               rz = t.rotate_deg.z * kPi / 180.0;
  // glm matrices are column-major: m[c][r].
  const glm::dmat3 Rx(1, 0, 0, 0, std::cos(rx), std::sin(rx), 0, -std::sin(rx), std::cos(rx));
  const glm::dmat3 Ry(std::cos(ry), 0, -std::sin(ry), 0, 1, 0, std::sin(ry), 0, std::cos(ry));
  const glm::dmat3 Rz(std::cos(rz), std::sin(rz), 0, -std::sin(rz), std::cos(rz), 0, 0, 0, 1);
  const glm::dmat3 S(t.scale.x, 0, 0, 0, t.scale.y, 0, 0, 0, t.scale.z);
  const glm::dmat3 M = Rz * Ry * Rx * S;
  return {M[0], M[1], M[2], t.translate_m};
}

glm::dvec3 Affine::normal(const glm::dvec3& n) const {
  const glm::dmat3 M(col0, col1, col2);
  return glm::normalize(glm::transpose(glm::inverse(M)) * n);
}

/// \brief An environment map as the light samples it: each texel's band radiance from its RGB
/// (camsim's partition-of-unity RGB basis times an equal-energy spectrum over the reference
/// range, scaled to the configured mean), and the 2D distribution of radiance × sinθ over
/// texels (a marginal over rows, a conditional over each row's columns).
struct Light::EnvMap {
  int w = 0, h = 0;
  std::vector<float> rgb;
  BandValues basisR, basisG, basisB;  // band radiance per unit of each channel
  std::vector<double> rowCdf;         // h + 1
  std::vector<double> colCdf;         // h rows of w + 1
  double rotate = 0.0;

  BandValues texel(int x, int y) const {
    const float* c = &rgb[(static_cast<size_t>(y) * w + x) * 3];
    BandValues out(basisR.n);
    for (int k = 0; k < out.n; ++k) out[k] = c[0] * basisR[k] + c[1] * basisG[k] + c[2] * basisB[k];
    return out;
  }
  // The texel a direction falls in.
  void texelOf(const glm::dvec3& d, int& x, int& y) const {
    const double theta = std::acos(std::clamp(d.z, -1.0, 1.0));
    double phi = std::atan2(d.y, d.x) - rotate;
    phi -= 2.0 * kPi * std::floor(phi / (2.0 * kPi));
    x = std::min(w - 1, static_cast<int>(phi / (2.0 * kPi) * w));
    y = std::min(h - 1, static_cast<int>(theta / kPi * h));
  }
  // The 2D distribution of total(x, y) × sinθ at each texel's centre; returns the weights'
  // mean over the sphere (each texel by its solid angle).
  template <class Total>
  double build(Total&& total) {
    rowCdf.assign(h + 1, 0.0);
    colCdf.assign(static_cast<size_t>(h) * (w + 1), 0.0);
    double mean = 0.0;
    for (int y = 0; y < h; ++y) {
      const double sinT = std::sin((y + 0.5) / h * kPi);
      const double solid = 2.0 * kPi / w * (std::cos(y * kPi / h) - std::cos((y + 1) * kPi / h));
      double* row = &colCdf[static_cast<size_t>(y) * (w + 1)];
      for (int x = 0; x < w; ++x) {
        const double t = total(x, y);
        row[x + 1] = row[x] + t * sinT;
        mean += t * solid;
      }
      rowCdf[y + 1] = rowCdf[y] + row[w];
      if (row[w] > 0.0)
        for (int x = 1; x <= w; ++x) row[x] /= row[w];
    }
    if (!(rowCdf[h] > 0.0) || !(mean > 0.0)) throw std::runtime_error("the environment map is black");
    for (double& c : rowCdf) c /= rowCdf[h];
    return mean / (4.0 * kPi);
  }
  double pdf(const glm::dvec3& d) const {
    int x, y;
    texelOf(d, x, y);
    const double sinT = std::sqrt(std::max(0.0, 1.0 - d.z * d.z));
    if (!(sinT > 0.0)) return 0.0;
    const double p = (rowCdf[y + 1] - rowCdf[y]) * (colCdf[y * (w + 1) + x + 1] - colCdf[y * (w + 1) + x]);
    // (u, v) ∈ [0, 1)² maps to the sphere with |∂ω/∂(u, v)| = 2π²·sinθ.
    return p * w * h / (2.0 * kPi * kPi * sinT);
  }
};

/// \brief The analytic sky as the light evaluates it: along each direction the Preetham
/// luminance and chromaticity, turned into the CIE daylight spectrum S0 + M1·S1 + M2·S2 of that
/// chromaticity and scaled to the luminance; below the horizon a uniform Lambertian ground.
struct Light::Sky {
  sky::Preetham model;
  BandValues basis[3];  // ∫_band S_i dλ over the model's range, per band
  double lum[3] = {};   // 683·∫ S_i·ȳ dλ (lm·W⁻¹ × the components' units)
  BandValues ground;

  Sky(double turbidity, const glm::dvec3& toSun) : model(turbidity, toSun) {}
  // The radiance at (x, y, Y) is s·(S0 + M1·S1 + M2·S2).
  void weights(const glm::dvec3& d, double& s, double& m1, double& m2) const {
    double x, y, Y;
    model.xyY(d, x, y, Y);
    sky::daylightWeights(x, y, m1, m2);
    s = Y / (lum[0] + m1 * lum[1] + m2 * lum[2]);
  }
  BandValues radiance(const glm::dvec3& d) const {
    if (!(d.z > 0.0)) return ground;
    double s, m1, m2;
    weights(d, s, m1, m2);
    BandValues out(ground.n);
    // Near a sun lower than about 15° Preetham's chromaticity leaves the daylight locus toward
    // yellow-green, where S0 + M1·S1 + M2·S2 turns negative below about 420 nm: those bands are
    // dark (ȳ there is under 0.4 % of its peak, so the luminance keeps the model's).
    for (int k = 0; k < out.n; ++k)
      out[k] = std::max(0.0f, static_cast<float>(s * (basis[0][k] + m1 * basis[1][k] + m2 * basis[2][k])));
    return out;
  }
};

void Light::buildSky(const SkyDesc& d, const WavelengthGrid& grid) {
  // The model covers 380–800 nm: an automatic grid's last band may reach past it, where the sky is dark.
  if (grid.min_nm() < sky::kMin_nm - 1e-9 || grid.referenceMax_nm() > sky::kMax_nm + 1e-9)
    throw std::runtime_error(fmt::format("the sky model covers {}–{} nm; the wavelength grid is {}–{} nm", sky::kMin_nm,
                                         sky::kMax_nm, grid.min_nm(), grid.max_nm()));
  auto k = std::make_shared<Sky>(d.turbidity, d.toSun);
  for (int i = 0; i < 3; ++i) {
    const Spectrum& S = sky::daylightComponent(i);
    k->basis[i] = BandValues(grid.bands());
    for (int b = 0; b < grid.bands(); ++b)
      k->basis[i][b] = static_cast<float>(S.integral(grid.lower_nm(b), std::min(grid.upper_nm(b), sky::kMax_nm)));
    k->lum[i] = 683.0 * S.weightedIntegral(380.0, 780.0, cieY);
  }
  const double sum[3] = {k->basis[0].sum(), k->basis[1].sum(), k->basis[2].sum()};
  // The importance grid: 0.35° texels, the horizon on a row edge.
  auto m = std::make_shared<EnvMap>();
  m->w = 1024;
  m->h = 512;
  std::vector<double> coef(static_cast<size_t>(m->w) * (m->h / 2) * 3);
  // The ground: albedo/π × the irradiance on a horizontal plane, from the sky by the midpoint rule
  // on the grid (its cosθ-weighted sum of the radiance as radiance() gives it) and from the sun's
  // disc at its elevation.
  std::vector<double> E(grid.bands(), 0.0);
  k->ground = BandValues(grid.bands());
  for (int y = 0; y < m->h / 2; ++y) {
    const double th = (y + 0.5) / m->h * kPi;
    const double solid = 2.0 * kPi / m->w * (std::cos(y * kPi / m->h) - std::cos((y + 1) * kPi / m->h));
    for (int x = 0; x < m->w; ++x) {
      const double ph = (x + 0.5) / m->w * 2.0 * kPi;
      const glm::dvec3 dir{std::sin(th) * std::cos(ph), std::sin(th) * std::sin(ph), std::cos(th)};
      double* c = &coef[(static_cast<size_t>(y) * m->w + x) * 3];
      k->weights(dir, c[0], c[1], c[2]);
      const BandValues L = k->radiance(dir);
      for (int b = 0; b < grid.bands(); ++b) E[b] += L[b] * std::cos(th) * solid;
    }
  }
  if (d.groundSeesSun) {
    const double zenith = std::acos(std::clamp(d.toSun.z, -1.0, 1.0));
    const Spectrum sun = sky::sunIrradiance(d.turbidity, zenith);
    for (int b = 0; b < grid.bands(); ++b)
      E[b] += sun.integral(grid.lower_nm(b), grid.upper_nm(b)) * d.toSun.z;
  }
  for (int b = 0; b < grid.bands(); ++b) k->ground[b] = static_cast<float>(d.groundAlbedo / kPi * E[b]);
  const double groundTotal = k->ground.sum();
  m->build([&](int x, int y) {
    if (y >= m->h / 2) return groundTotal;
    // ∝ the texel's total radiance; S0's share keeps it positive where a low sun's violet is cut.
    const double* c = &coef[(static_cast<size_t>(y) * m->w + x) * 3];
    return std::max(1e-3 * c[0] * sum[0], c[0] * (sum[0] + c[1] * sum[1] + c[2] * sum[2]));
  });
  env_ = std::move(m);
  sky_ = std::move(k);
  envImportance_ = d.importance;
}

namespace {
// The index i with cdf[i] ≤ u < cdf[i + 1] among n cells, and u's place in it.
int sampleCdf(const double* cdf, int n, double u, double& within) {
  const double* it = std::upper_bound(cdf, cdf + n + 1, u);
  // upper_bound gives cdf[i] ≤ u < cdf[i + 1]: a zero-width cell is never chosen.
  const int i = std::clamp(static_cast<int>(it - cdf) - 1, 0, n - 1);
  const double width = cdf[i + 1] - cdf[i];
  within = width > 0.0 ? std::clamp((u - cdf[i]) / width, 0.0, 1.0 - 1e-12) : 0.5;
  return i;
}
}  // namespace

double Light::powerScale(double t) const {
  if (!flickers()) return 1.0;
  return std::max(0.0, 1.0 + flickerDepth_ * std::cos(flickerOmega_ * t + flickerPhase_));
}

Light::Light(const LightDesc& desc, const WavelengthGrid& grid) : type_(desc.type) {
  flickerOmega_ = 2.0 * kPi * desc.flickerFrequency_Hz;
  flickerDepth_ = desc.flickerDepth;
  flickerPhase_ = desc.flickerPhase_rad;
  motion_ = desc.motion;
  solidAngleSampling_ = desc.solidAngleSampling;
  cosineSampling_ = desc.cosineSampling;
  value_ = desc.spectrum.bandFractions(grid) * static_cast<float>(radiometricStrength(desc));
  switch (type_) {
    case LightDesc::Type::Point:
      centre_ = desc.position_m;
      break;
    case LightDesc::Type::Spot:
      centre_ = desc.position_m;
      direction_ = glm::normalize(desc.direction);
      cosInner_ = std::cos(desc.innerAngle_rad);
      cosOuter_ = std::cos(desc.outerAngle_rad);
      break;
    case LightDesc::Type::Directional:
      direction_ = glm::normalize(desc.direction);
      if (desc.angularDiameter_rad > 0.0) {
        // A uniform disc of half angle α: E = L·π·sin²α at normal incidence.
        const double a = 0.5 * desc.angularDiameter_rad, s = std::sin(a);
        cosDisc_ = std::cos(a);
        oneMinusCosDisc_ = 2.0 * std::sin(0.5 * a) * std::sin(0.5 * a);
        value_ *= static_cast<float>(1.0 / (kPi * s * s));
      }
      break;
    case LightDesc::Type::SphereArea:
      centre_ = motion_.empty() ? desc.position_m : glm::dvec3(0.0);  // a moving one: its frame's origin
      radius_ = desc.radius_m;
      break;
    case LightDesc::Type::RectArea: {
      const Affine m = Affine::from(areaLightFrame(desc));
      const glm::dvec3 a = m.point({-0.5 * desc.size_m.x, -0.5 * desc.size_m.y, 0.0});
      e0_ = m.vector({desc.size_m.x, 0.0, 0.0});
      e1_ = m.vector({0.0, desc.size_m.y, 0.0});
      corner_ = a;
      const glm::dvec3 c = glm::cross(e0_, e1_);
      area_m2_ = glm::length(c);
      normal_ = c / area_m2_;
      centre_ = a + 0.5 * (e0_ + e1_);
      break;
    }
    case LightDesc::Type::Environment:
      if (desc.map) {
        auto m = std::make_shared<EnvMap>();
        const EnvironmentMapDesc& md = *desc.map;
        m->w = md.width;
        m->h = md.height;
        m->rgb = md.rgb;
        m->rotate = md.rotate_rad;
        BandValues r, g, b;
        rgbBasis(grid, r, g, b);
        const BandValues E = Spectrum(Spectrum::Constant{1.0, grid.referenceMin_nm(), grid.referenceMax_nm()}).bandFractions(grid);
        m->basisR = r * E;
        m->basisG = g * E;
        m->basisB = b * E;
        // Importance: each texel's total radiance (its RGB's band sum) × sinθ at its centre.
        const double wr = m->basisR.sum(), wg = m->basisG.sum(), wb = m->basisB.sum();
        const double mean = m->build([&](int x, int y) {
          const float* c = &m->rgb[(static_cast<size_t>(y) * m->w + x) * 3];
          return c[0] * wr + c[1] * wg + c[2] * wb;
        });
        // Scaled so that the mean radiance over the sphere is the configured one.
        const float scale = static_cast<float>(desc.radiance_W_per_sr_m2 / mean);
        m->basisR *= scale;
        m->basisG *= scale;
        m->basisB *= scale;
        env_ = std::move(m);
        envImportance_ = md.importance;
      } else if (desc.sky) {
        buildSky(*desc.sky, grid);
      }
      break;
  }
}

TransformDesc areaLightFrame(const LightDesc& desc) {
  if (desc.motion.empty()) return desc.transform;
  TransformDesc own;
  own.scale = desc.transform.scale;
  return own;
}

namespace {

// Directions uniform in the solid angle a rectangle subtends from o: Ureña, Fajardo & King, "An
// Area-Preserving Parametrization for Spherical Rectangles" (EGSR 2013). The rectangle is the
// corner plus [0, 1]² of two orthogonal edges.
struct SphericalRect {
  glm::dvec3 o, x, y, z;
  double x0 = 0, x1 = 0, y0 = 0, y1 = 0, z0 = 0;
  double b0 = 0, b1 = 0;
  double cosK = 1, sinK = 0;  // k = 2π − γ2 − γ3, the parametrization's offset
  double S = 0.0;             // the solid angle, sr

  // False when o lies in the rectangle's plane (it subtends nothing).
  bool init(const glm::dvec3& p, const glm::dvec3& corner, const glm::dvec3& e0, const glm::dvec3& e1) {
    o = p;
    const double l0 = glm::length(e0), l1 = glm::length(e1);
    x = e0 / l0;
    y = e1 / l1;
    z = glm::cross(x, y);
    const glm::dvec3 d = corner - p;
    x0 = glm::dot(d, x);
    y0 = glm::dot(d, y);
    z0 = glm::dot(d, z);
    if (z0 > 0.0) {
      z = -z;
      z0 = -z0;
    }
    if (!(z0 < 0.0)) return false;
    x1 = x0 + l0;
    y1 = y0 + l1;
    // The planes through o and each edge, by their unit normals: v00 × v10 ∝ (0, z0, −y0),
    // v10 × v11 ∝ (−z0, 0, x1), v11 × v01 ∝ (0, −z0, y1), v01 × v00 ∝ (z0, 0, −x0) (v_ij the
    // corners in the local frame).
    const glm::dvec3 n[4] = {glm::dvec3(0.0, z0, -y0) / std::sqrt(z0 * z0 + y0 * y0),
                             glm::dvec3(-z0, 0.0, x1) / std::sqrt(z0 * z0 + x1 * x1),
                             glm::dvec3(0.0, -z0, y1) / std::sqrt(z0 * z0 + y1 * y1),
                             glm::dvec3(z0, 0.0, -x0) / std::sqrt(z0 * z0 + x0 * x0)};
    // The interior angles γi between neighbouring planes as unit complex numbers (cos γ, sin γ):
    // their product is e^{iΣγ}, and S = Σγ − 2π ∈ (0, 2π) its argument, with one atan2 instead
    // of four acos (γ ∈ (0, π), so sin γ = √((1 − cos γ)(1 + cos γ)) ≥ 0, each factor exact
    // where it matters by Sterbenz's lemma).
    double c[4], sn[4];
    for (int i = 0; i < 4; ++i) {
      c[i] = std::clamp(-glm::dot(n[i], n[(i + 1) % 4]), -1.0, 1.0);
      sn[i] = std::sqrt((1.0 - c[i]) * (1.0 + c[i]));
    }
    const auto mul = [](double& re, double& im, double c2, double s2) {
      const double r = re * c2 - im * s2;
      im = re * s2 + im * c2;
      re = r;
    };
    double re = c[0], im = sn[0];
    for (int i = 1; i < 4; ++i) mul(re, im, c[i], sn[i]);
    S = std::atan2(im, re);
    if (S <= 0.0) S += 2.0 * kPi;
    // k = 2π − γ2 − γ3: cos k = cos(γ2 + γ3), sin k = −sin(γ2 + γ3).
    double kr = c[2], ki = sn[2];
    mul(kr, ki, c[3], sn[3]);
    cosK = kr;
    sinK = -ki;
    b0 = n[0].z;
    b1 = n[2].z;
    return S > 0.0 && std::isfinite(S);
  }
  // The point on the rectangle of the direction at (u, v) ∈ [0, 1]².
  glm::dvec3 sample(double u, double v) const {
    // au = u·S + k.
    const double cs = std::cos(u * S), ss = std::sin(u * S);
    const double cosAu = cs * cosK - ss * sinK, sinAu = ss * cosK + cs * sinK;
    const double fu = (cosAu * b0 - b1) / sinAu;
    double cu = std::isfinite(fu) ? (fu > 0.0 ? 1.0 : -1.0) / std::sqrt(fu * fu + b0 * b0) : 0.0;
    cu = std::clamp(cu, -1.0, 1.0);
    const double xu = std::clamp(-(cu * z0) / std::sqrt(std::max(1e-300, 1.0 - cu * cu)), x0, x1);
    const double dd = std::sqrt(xu * xu + z0 * z0);
    const double h0 = y0 / std::sqrt(dd * dd + y0 * y0), h1 = y1 / std::sqrt(dd * dd + y1 * y1);
    const double hv = h0 + v * (h1 - h0), hv2 = hv * hv;
    const double yv = hv2 < 1.0 - 1e-12 ? std::clamp(hv * dd / std::sqrt(1.0 - hv2), y0, y1) : y1;
    return o + xu * x + yv * y + z0 * z;
  }
};

// Below this solid angle a rectangle is sampled by area: its cosines and distances hardly vary
// over it, so area sampling is as good, and the spherical excess loses digits to cancellation.
constexpr double kMinSphericalRect_sr = 1e-4;

// Whether sampling by solid angle pays at p: area sampling's density in solid angle goes as r²/cos,
// so it is poor where the farthest corner is much farther than the nearest point of the rectangle
// (r²max > 4·r²min, a ratio of 2 in distance); elsewhere it is as good and cheaper (measured on
// the default scene: solid angle everywhere lost 6 % in efficiency there).
bool solidAnglePays(const glm::dvec3& p, const glm::dvec3& corner, const glm::dvec3& e0, const glm::dvec3& e1) {
  const glm::dvec3 d = p - corner;
  const double l0 = glm::dot(e0, e0), l1 = glm::dot(e1, e1);
  const double s = std::clamp(glm::dot(d, e0) / l0, 0.0, 1.0), t = std::clamp(glm::dot(d, e1) / l1, 0.0, 1.0);
  const glm::dvec3 nearest = d - s * e0 - t * e1;
  const double r2min = glm::dot(nearest, nearest);
  double r2max = 0.0;
  for (const glm::dvec3& c : {d, d - e0, d - e1, d - e0 - e1}) r2max = std::max(r2max, glm::dot(c, c));
  return r2max > 4.0 * r2min;
}

// An area light's geometry where `placed` puts its frame (as given for a still light).
struct Placed {
  glm::dvec3 centre, corner, e0, e1, normal;
  double errorScale;  // magnitude scale of the placement, for the shadow ray's end
  Placed(const glm::dvec3& c, const glm::dvec3& a, const glm::dvec3& u, const glm::dvec3& v, const glm::dvec3& n,
         const Pose* placed)
      : centre(c), corner(a), e0(u), e1(v), normal(n), errorScale(0.0) {
    if (!placed) return;
    centre = placed->point(c);
    corner = placed->point(a);
    e0 = placed->q.rotate(u);
    e1 = placed->q.rotate(v);
    normal = placed->q.rotate(n);
    // As a moving hit's: the frame's magnitudes through a rotation, plus the translation.
    errorScale = maxAbsComponent(placed->t);
  }
};
}  // namespace

double Light::power_W() const {
  const double total = value_.sum();
  switch (type_) {
    case LightDesc::Type::Point: return 4.0 * kPi * total;
    case LightDesc::Type::Spot: return 2.0 * kPi * (1.0 - 0.5 * (cosInner_ + cosOuter_)) * total;
    case LightDesc::Type::SphereArea: return kPi * 4.0 * kPi * radius_ * radius_ * total;
    case LightDesc::Type::RectArea: return kPi * area_m2_ * total;
    default: return 0.0;  // directional and environment lights have no finite power
  }
}

namespace {
// The greatest cosine with unit n over the cone of directions within the half angle α (sin α,
// cos α given) of unit u; with `twoSided` of the absolute cosine. A margin of 10⁻⁹ keeps it
// above 0 wherever rounding could hide a direction just above the horizon.
double coneCosineBound(const glm::dvec3& n, const glm::dvec3& u, double sinA, double cosA, bool twoSided) {
  double c = glm::dot(n, u);
  if (twoSided) c = std::abs(c);
  if (c >= cosA) return 1.0;
  const double s = std::sqrt(std::max(0.0, 1.0 - c * c));
  return std::max(0.0, c * cosA + s * sinA + 1e-9);
}
}  // namespace

double Light::selectionWeight(const glm::dvec3& p, const Receiver* receiver, double t_s) const {
  // Below 1 pm² of squared distance the weight stops growing: a receiver practically on a point
  // light would otherwise overflow it (∞, then NaN in the pick probability).
  constexpr double kMinDistance2_m2 = 1e-24;
  const glm::dvec3 toward = centre_ - p;
  const double d2 = glm::dot(toward, toward);
  const double d = std::sqrt(d2);
  const glm::dvec3 u = d > 0.0 ? toward / d : glm::dvec3(0.0, 0.0, 1.0);
  double intensity = value_.sum() * powerScale(t_s);  // W/sr: the band sum of I, or of L times an area
  double r = 0.0;
  switch (type_) {
    case LightDesc::Type::Point: break;
    case LightDesc::Type::Spot:
      if (glm::dot(-u, direction_) < cosOuter_) return 0.0;  // outside the cone: I = 0
      break;
    case LightDesc::Type::SphereArea:
      r = radius_;
      intensity *= kPi * r * r;  // L times the projected area
      break;
    case LightDesc::Type::RectArea:
      if (!(glm::dot(p - corner_, normal_) > 0.0)) return 0.0;  // behind a one-sided emitter
      r = 0.5 * glm::length(e0_ + e1_);
      intensity *= area_m2_;
      break;
    default: return 0.0;
  }
  // The cone of half-angle α the light's bounding sphere fills as seen from p.
  const double sinA = d > r ? r / d : 1.0, cosA = std::sqrt(std::max(0.0, 1.0 - sinA * sinA));
  if (type_ == LightDesc::Type::RectArea) intensity *= coneCosineBound(normal_, -u, sinA, cosA, false);
  double w = intensity / std::max({d2, r * r, kMinDistance2_m2});
  if (receiver) w *= coneCosineBound(receiver->n, u, sinA, cosA, receiver->twoSided);
  // Any positive finite weight keeps the pick unbiased; capping keeps the sum of many finite.
  constexpr double kMaxWeight = 1e300;
  return std::isnan(w) ? 0.0 : std::min(w, kMaxWeight);
}

bool Light::sample(const glm::dvec3& p, glm::dvec2 u, LightSample& out, double t_s, const Pose* placed,
                   const Receiver* receiver) const {
  constexpr double kInf = std::numeric_limits<double>::infinity();
  // A moving delta light where it is at t: its position and its direction turned.
  glm::dvec3 centre = centre_, direction = direction_;
  if (!motion_.empty() && !isArea()) {
    const Pose at = motion_.at(t_s);
    centre = at.t;
    direction = at.q.rotate(direction_);
  }
  switch (type_) {
    case LightDesc::Type::Point:
    case LightDesc::Type::Spot: {
      const glm::dvec3 d = centre - p;
      const double r2 = glm::dot(d, d);
      if (!(r2 > 0.0)) return false;
      const double r = std::sqrt(r2);
      out.wi = d / r;
      out.distance = r;
      out.point = centre;
      out.pointErrorScale = maxAbsComponent(centre);
      out.delta = true;
      out.pdf = 1.0;
      double falloff = 1.0;
      if (type_ == LightDesc::Type::Spot) {
        // Intensity falls linearly in cosθ from the inner to the outer cone, so that the flux
        // is exactly 2π·I·(1 − (cosθi + cosθo)/2).
        const double c = glm::dot(-out.wi, direction);
        if (c <= cosOuter_) return false;
        if (c < cosInner_) falloff = (c - cosOuter_) / (cosInner_ - cosOuter_);
      }
      out.Li = value_ * static_cast<float>(falloff / r2);  // inverse-square law: E = I/r²
      return true;
    }
    case LightDesc::Type::Directional:
      out.distance = kInf;
      out.Li = value_;
      if (isDisc()) {
        // Uniform over the disc's cone (1 − cosθ kept exact for a tiny sun).
        const double oneMinusCos = u.x * oneMinusCosDisc_, cosT = 1.0 - oneMinusCos;
        const double sinT = std::sqrt(std::max(0.0, oneMinusCos * (2.0 - oneMinusCos))), phi = 2.0 * kPi * u.y;
        const Frame f(-direction);
        out.wi = glm::normalize(f.toWorld({sinT * std::cos(phi), sinT * std::sin(phi), cosT}));
        out.delta = false;
        out.pdf = 1.0 / (2.0 * kPi * oneMinusCosDisc_);
        return true;
      }
      out.wi = -direction;
      out.delta = true;
      out.pdf = 1.0;
      return true;
    case LightDesc::Type::Environment:
      out.distance = kInf;
      out.delta = false;
      if (env_ && !envImportance_) {
        out.wi = sampleUniformSphere(u);
        out.pdf = 1.0 / (4.0 * kPi);
        out.Li = environmentRadiance(out.wi);
        return true;
      }
      if (env_) {
        const EnvMap& m = *env_;
        double fy, fx;
        const int y = sampleCdf(m.rowCdf.data(), m.h, u.y, fy);
        const int x = sampleCdf(&m.colCdf[static_cast<size_t>(y) * (m.w + 1)], m.w, u.x, fx);
        const double theta = (y + fy) / m.h * kPi, phi = (x + fx) / m.w * 2.0 * kPi + m.rotate;
        const double sinT = std::sin(theta);
        out.wi = {sinT * std::cos(phi), sinT * std::sin(phi), std::cos(theta)};
        out.pdf = m.pdf(out.wi);
        if (!(out.pdf > 0.0)) return false;
        out.Li = sky_ ? sky_->radiance(out.wi) : m.texel(x, y);
        return true;
      }
      out.Li = value_;
      if (receiver && cosineSampling_) {
        // Cosine-weighted about the normal, as the integrand L·f·cosθ of a constant L is for a
        // Lambertian surface; a transmitting one draws either side with probability ½.
        glm::dvec2 v = u;
        double side = 1.0;
        if (receiver->twoSided) {
          side = v.x < 0.5 ? 1.0 : -1.0;
          v.x = v.x < 0.5 ? 2.0 * v.x : 2.0 * v.x - 1.0;
        }
        const glm::dvec3 local = sampleCosineHemisphere(v);
        out.wi = Frame(receiver->n * side).toWorld(local);
        out.pdf = local.z / (receiver->twoSided ? 2.0 * kPi : kPi);
        return out.pdf > 0.0;
      }
      out.wi = sampleUniformSphere(u);
      out.pdf = 1.0 / (4.0 * kPi);
      return true;
    case LightDesc::Type::SphereArea: {
      const Placed at(centre_, corner_, e0_, e1_, normal_, placed);
      const glm::dvec3 d = at.centre - p;
      const double dist2 = glm::dot(d, d);
      const double r2 = radius_ * radius_;
      if (dist2 <= r2) return false;  // inside the emitter: reached by BSDF rays only
      const double dist = std::sqrt(dist2);
      // Uniform over the cone the sphere subtends. 1 − cosθmax = sin²θmax/(1 + cosθmax) keeps
      // precision for a far, tiny sphere (a sun disc) where cosθmax rounds to 1.
      const double sin2Max = r2 / dist2;
      const double cosMax = std::sqrt(std::max(0.0, 1.0 - sin2Max));
      const double oneMinusCosMax = sin2Max / (1.0 + cosMax);
      const double oneMinusCos = u.x * oneMinusCosMax;
      const double cosT = 1.0 - oneMinusCos;
      const double sin2T = oneMinusCos * (2.0 - oneMinusCos);
      const double sinT = std::sqrt(std::max(0.0, sin2T));
      const double phi = 2.0 * kPi * u.y;
      const Frame f(d / dist);
      out.wi = glm::normalize(f.toWorld({sinT * std::cos(phi), sinT * std::sin(phi), cosT}));
      // Distance to the near intersection: dist·cosθ − √(r² − dist²·sin²θ).
      const double disc = std::max(0.0, r2 - dist2 * sin2T);
      out.distance = dist * cosT - std::sqrt(disc);
      out.point = p + out.wi * out.distance;
      out.normal = glm::normalize(out.point - at.centre);
      out.pointErrorScale = placed ? (maxAbsComponent(centre_) + radius_) * std::sqrt(3.0) + at.errorScale
                                   : maxAbsComponent(centre_) + radius_;
      out.pdf = 1.0 / (2.0 * kPi * oneMinusCosMax);
      out.delta = false;
      out.Li = value_;
      return true;
    }
    case LightDesc::Type::RectArea: {
      const Placed at(centre_, corner_, e0_, e1_, normal_, placed);
      if (!(glm::dot(p - at.corner, at.normal) > 0.0)) return false;  // behind a one-sided emitter
      SphericalRect sr;
      const bool bySolidAngle = solidAngleSampling_ && solidAnglePays(p, at.corner, at.e0, at.e1) &&
                                sr.init(p, at.corner, at.e0, at.e1) && sr.S >= kMinSphericalRect_sr;
      const glm::dvec3 q = bySolidAngle ? sr.sample(u.x, u.y) : at.corner + at.e0 * u.x + at.e1 * u.y;
      const glm::dvec3 d = q - p;
      const double dist2 = glm::dot(d, d);
      if (!(dist2 > 0.0)) return false;
      const double dist = std::sqrt(dist2);
      out.wi = d / dist;
      const double cosL = -glm::dot(out.wi, at.normal);
      if (cosL <= 0.0) return false;  // the back of a one-sided emitter
      out.distance = dist;
      out.point = q;
      const double own = maxAbsComponent(placed ? q - placed->t : q) + maxAbsComponent(e0_) + maxAbsComponent(e1_);
      out.pointErrorScale = placed ? own * std::sqrt(3.0) + at.errorScale : own;
      out.pdf = bySolidAngle ? 1.0 / sr.S : dist2 / (area_m2_ * cosL);  // area density → solid angle
      out.delta = false;
      out.Li = value_;
      return true;
    }
  }
  return false;
}

double Light::pdf(const glm::dvec3& p, const glm::dvec3& wi, const glm::dvec3& q, const Pose* placed,
                  const Receiver* receiver) const {
  switch (type_) {
    case LightDesc::Type::Environment: {
      if (env_) return envImportance_ ? env_->pdf(wi) : 1.0 / (4.0 * kPi);
      if (!receiver || !cosineSampling_) return 1.0 / (4.0 * kPi);
      const double c = glm::dot(receiver->n, wi);
      return receiver->twoSided ? std::abs(c) / (2.0 * kPi) : std::max(0.0, c) / kPi;
    }
    case LightDesc::Type::SphereArea: {
      const glm::dvec3 d = (placed ? placed->point(centre_) : centre_) - p;
      const double dist2 = glm::dot(d, d);
      const double r2 = radius_ * radius_;
      if (dist2 <= r2) return 0.0;
      const double sin2Max = r2 / dist2;
      const double cosMax = std::sqrt(std::max(0.0, 1.0 - sin2Max));
      return 1.0 / (2.0 * kPi * (sin2Max / (1.0 + cosMax)));
    }
    case LightDesc::Type::RectArea: {
      const Placed at(centre_, corner_, e0_, e1_, normal_, placed);
      const double cosL = -glm::dot(wi, at.normal);
      if (cosL <= 0.0) return 0.0;
      SphericalRect sr;
      if (solidAngleSampling_ && solidAnglePays(p, at.corner, at.e0, at.e1) && sr.init(p, at.corner, at.e0, at.e1) &&
          sr.S >= kMinSphericalRect_sr)
        return 1.0 / sr.S;
      const glm::dvec3 d = q - p;
      return glm::dot(d, d) / (area_m2_ * cosL);
    }
    default:
      return 0.0;
  }
}

BandValues Light::discRadiance(const glm::dvec3& toward, double t_s) const {
  if (!isDisc() || glm::dot(toward, -directionAt(t_s)) < cosDisc_) return BandValues(value_.n);
  return value_;
}

double Light::discPdf(const glm::dvec3& toward, double t_s) const {
  if (!isDisc() || glm::dot(toward, -directionAt(t_s)) < cosDisc_) return 0.0;
  return 1.0 / (2.0 * kPi * oneMinusCosDisc_);
}

BandValues Light::environmentRadiance(const glm::dvec3& d) const {
  if (sky_) return sky_->radiance(d);
  if (!env_) return value_;
  int x, y;
  env_->texelOf(d, x, y);
  return env_->texel(x, y);
}

BandValues Light::radiance(const glm::dvec3& wi, const Pose* placed) const {
  if (type_ == LightDesc::Type::RectArea && glm::dot(wi, placed ? placed->q.rotate(normal_) : normal_) >= 0.0)
    return BandValues(value_.n);
  return value_;
}

}  // namespace camsim
