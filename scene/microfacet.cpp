#include "scene/microfacet.h"

#include <algorithm>
#include <cmath>
#include <glm/geometric.hpp>
#include <limits>

#include "scene/geometry.h"

namespace camsim {

double Ggx::D(const glm::dvec3& m) const {
  if (m.z <= 0.0) return 0.0;
  const double e = (m.x * m.x) / (ax * ax) + (m.y * m.y) / (ay * ay) + m.z * m.z;
  return 1.0 / (kPi * ax * ay * e * e);
}

double Ggx::lambda(const glm::dvec3& w) const {
  const double z2 = w.z * w.z;
  if (!(z2 > 0.0)) return std::numeric_limits<double>::infinity();
  const double a2tan2 = (ax * ax * w.x * w.x + ay * ay * w.y * w.y) / z2;
  // (√(1 + x) − 1)/2 written as x/(2(√(1 + x) + 1)): no cancellation at small slopes.
  return a2tan2 / (2.0 * (std::sqrt(1.0 + a2tan2) + 1.0));
}

glm::dvec3 Ggx::sampleVisible(const glm::dvec3& wo, glm::dvec2 u) const {
  // Heitz 2018: stretch wo to the hemisphere configuration (α = 1), sample the projected area of
  // the half disc it sees, lift to the hemisphere and unstretch the normal.
  const glm::dvec3 vh = glm::normalize(glm::dvec3(ax * wo.x, ay * wo.y, wo.z));
  const double lensq = vh.x * vh.x + vh.y * vh.y;
  const glm::dvec3 t1 = lensq > 0.0 ? glm::dvec3(-vh.y, vh.x, 0.0) / std::sqrt(lensq) : glm::dvec3(1.0, 0.0, 0.0);
  const glm::dvec3 t2 = glm::cross(vh, t1);
  const double r = std::sqrt(u.x), phi = 2.0 * kPi * u.y;
  const double p1 = r * std::cos(phi);
  const double s = 0.5 * (1.0 + vh.z);
  const double p2 = (1.0 - s) * std::sqrt(std::max(0.0, 1.0 - p1 * p1)) + s * r * std::sin(phi);
  const glm::dvec3 nh = p1 * t1 + p2 * t2 + std::sqrt(std::max(0.0, 1.0 - p1 * p1 - p2 * p2)) * vh;
  return glm::normalize(glm::dvec3(ax * nh.x, ay * nh.y, std::max(1e-12, nh.z)));
}

double Ggx::visiblePdf(const glm::dvec3& wo, const glm::dvec3& m) const {
  const double c = glm::dot(wo, m);
  if (c <= 0.0 || wo.z <= 0.0) return 0.0;
  return G1(wo) * c * D(m) / wo.z;
}

FresnelSP fresnelDielectricPolarised(double cosI, double eta) {
  cosI = std::clamp(cosI, 0.0, 1.0);
  const double sin2T = (1.0 - cosI * cosI) / (eta * eta);
  if (sin2T >= 1.0) return {1.0, 1.0};
  const double cosT = std::sqrt(1.0 - sin2T);
  const double rs = (cosI - eta * cosT) / (cosI + eta * cosT);
  const double rp = (eta * cosI - cosT) / (eta * cosI + cosT);
  return {rs * rs, rp * rp};
}

double fresnelDielectric(double cosI, double eta) {
  const FresnelSP f = fresnelDielectricPolarised(cosI, eta);
  return 0.5 * (f.s + f.p);
}

double fresnelConductor(double cosI, double n, double k) {
  // Born & Wolf §13.2 in real arithmetic: with a² + b² = √((n² − k² − sin²θ)² + 4n²k²) and
  // a² = (a² + b² + n² − k² − sin²θ)/2,
  //   Rs = (a² + b² − 2a·cosθ + cos²θ)/(a² + b² + 2a·cosθ + cos²θ),
  //   Rp = Rs·(a² + b²)cos²θ − 2a·cosθ·sin²θ + sin⁴θ)/((a² + b²)cos²θ + 2a·cosθ·sin²θ + sin⁴θ).
  cosI = std::clamp(cosI, 0.0, 1.0);
  const double c2 = cosI * cosI, s2 = 1.0 - c2;
  const double t0 = n * n - k * k - s2;
  const double ab2 = std::sqrt(t0 * t0 + 4.0 * n * n * k * k);
  const double a = std::sqrt(std::max(0.0, 0.5 * (ab2 + t0)));
  const double t1 = ab2 + c2, t2 = 2.0 * a * cosI;
  const double rs = (t1 - t2) / (t1 + t2);
  const double t3 = c2 * ab2 + s2 * s2, t4 = t2 * s2;
  const double rp = rs * (t3 - t4) / (t3 + t4);
  return 0.5 * (rs + rp);
}

double fresnelDiffuseReflectance(double eta) {
  // 2∫₀^{π/2} F(cosθ)·cosθ·sinθ dθ by composite Simpson. From the denser side (η < 1) F has a
  // square-root kink at the critical angle: integrate there over the transmitted angle θt
  // (sinθ = η·sinθt, smooth in θt) and add the totally reflected rest, 1 − η².
  constexpr int kN = 512;
  const double h = 0.5 * kPi / kN;
  const bool inside = eta < 1.0;
  double s = 0.0;
  for (int i = 0; i <= kN; ++i) {
    const double th = i * h, w = (i == 0 || i == kN) ? 1.0 : (i % 2 ? 4.0 : 2.0);
    const double sinT = std::sin(th), cosT = std::cos(th);
    const double cosI = inside ? std::sqrt(std::max(0.0, 1.0 - eta * eta * sinT * sinT)) : cosT;
    s += w * fresnelDielectric(cosI, eta) * cosT * sinT;
  }
  const double integral = 2.0 * s * h / 3.0;
  return inside ? eta * eta * integral + (1.0 - eta * eta) : integral;
}

glm::dvec3 reflect(const glm::dvec3& wo, const glm::dvec3& m) { return 2.0 * glm::dot(wo, m) * m - wo; }

bool refract(const glm::dvec3& wo, const glm::dvec3& m, double eta, glm::dvec3& wt) {
  const double cosI = glm::dot(wo, m);
  const double sin2T = (1.0 - cosI * cosI) / (eta * eta);
  if (sin2T >= 1.0) return false;
  const double cosT = std::sqrt(1.0 - sin2T);
  wt = -wo / eta + (cosI / eta - cosT) * m;
  return true;
}

}  // namespace camsim
