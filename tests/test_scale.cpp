// No self-intersection at any scale: a plane and a sphere lit by a directional light render the
// analytic radiance in every pixel, for scenes of millimetres and of kilometres.
#include <gtest/gtest.h>
#include <fmt/format.h>

#include <cmath>

#include "scene/geometry.h"
#include "test_util.h"

namespace camsim {

class Scale : public ::testing::TestWithParam<double> {};

TEST_P(Scale, LitSurfacesShowNoShadowAcne) {
  const double s = GetParam();
  // Pixel samples at the pixel centre (tiny fill factor), so the AOV normal is the sample's normal.
  const std::string yaml = fmt::format(R"(
render: {{spp: 1, max_bounces: 0}}
camera: {{position_m: [{cx}, {cy}, {cz}], look_at_m: [0, 0, {lz}], focal_length_mm: 4}}
sensor: {{resolution_px: [80, 60], pixel_pitch_um: 20, fill_factor: 1e-6}}
materials: {{m: {{type: lambert, albedo: 0.5}}}}
objects:
  - {{shape: rectangle, size_m: [{p}, {p}], material: m}}
  - {{shape: sphere, radius_m: {r}, material: m, transform: {{translate_m: [0, 0, {r}]}}}}
lights: [{{type: directional, direction: [0.3, 0.4, -0.866], irradiance_W_per_m2: 10}}]
)", fmt::arg("cx", 0.0), fmt::arg("cy", -3 * s), fmt::arg("cz", 1.5 * s), fmt::arg("lz", 0.3 * s),
      fmt::arg("p", 20 * s), fmt::arg("r", 0.5 * s));
  const test::Built b = test::build(yaml);
  RenderStats st;
  const IrradianceImage img = test::render(b, 1, &st);
  const glm::dvec3 toLight = -glm::normalize(glm::dvec3(0.3, 0.4, -0.866));
  const glm::dvec3 centre(0, 0, 0.5 * s);
  int checked = 0, bad = 0;
  for (size_t p = 0; p < img.pixels(); ++p) {
    if (img.objectId[p] == 0) continue;
    const glm::dvec3 n(img.normal[3 * p], img.normal[3 * p + 1], img.normal[3 * p + 2]);
    const double cosL = glm::dot(n, toLight);
    if (cosL < 0.05) continue;  // the terminator, where the pixel footprint straddles light and dark
    if (img.objectId[p] == 1) {
      // Skip the sphere's shadow on the floor: the ray from the floor point toward the light
      // passes within the sphere's radius (plus a margin) of its centre.
      const int x = static_cast<int>(p % img.width), y = static_cast<int>(p / img.width);
      const glm::dvec3 d = b.camera->direction(x, y);
      const double depth = img.depth_m[p];
      const glm::dvec3 q = b.camera->position() + d * (depth / glm::dot(d, b.camera->axis()));
      const glm::dvec3 v = centre - q;
      const double along = glm::dot(v, toLight);
      const double miss = glm::length(v - along * toLight);
      if (along > 0 && miss < 0.5 * s * 1.05) continue;
    }
    const int x = static_cast<int>(p % img.width), y = static_cast<int>(p / img.width);
    // The camera equation E = π·L·cos⁴θ/(4N²) with L = (albedo/π)·E_sun·cos θ_L.
    const double cosT = glm::dot(b.camera->direction(x, y), b.camera->axis()), N = b.camera->fNumber();
    const double expectedE = kPi * std::pow(cosT, 4) / (4.0 * N * N) * 0.5 / kPi * 10.0 * cosL;
    ++checked;
    if (std::abs(img.E[p] / expectedE - 1.0) > 2e-3) {
      if (bad < 5) ADD_FAILURE() << "pixel " << p << " id " << img.objectId[p] << " got " << img.E[p] << " expected " << expectedE;
      ++bad;
    }
  }
  EXPECT_GT(checked, 1000);
  EXPECT_EQ(bad, 0) << "pixels off the analytic value (acne) at scale " << s;
}

INSTANTIATE_TEST_SUITE_P(MillimetresToKilometres, Scale, ::testing::Values(1e-3, 1.0, 1e4));

}  // namespace camsim
