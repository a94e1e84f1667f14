// The config's camera: pose, pinhole or thin lens, stop, focus, transmittance, distortion, diffraction.
#include "sim/config/sections.h"

#include <cmath>
#include <glm/geometric.hpp>

#include "core/units.h"
#include "sim/config/values.h"

namespace camsim::config {

void parseCameraSection(const CNode& n, json& out, CameraDesc& c, ParseState& st) {
  MapReader r(n, out);
  const bool thin = r.choice("model", "pinhole", {"pinhole", "thin_lens"}) == "thin_lens";
  c.model = thin ? CameraDesc::Model::ThinLens : CameraDesc::Model::Pinhole;
  const auto& imported = st.importedCamera;
  if (imported) {
    // The pose and the field of view come from a glTF asset's camera (an object's `camera`).
    for (const char* k : {"position_m", "look_at_m", "up", "focal_length_mm", "motion"})
      if (const CNode x = r.child(k); x.present())
        x.fail(fmt::format("the camera comes from {}: it takes no {}", imported->source, k));
    c.position_m = imported->position_m;
    c.lookAt_m = imported->position_m + imported->forward;
    c.up = imported->up;
    out["position_m"] = {c.position_m.x, c.position_m.y, c.position_m.z};
    out["look_at_m"] = {c.lookAt_m.x, c.lookAt_m.y, c.lookAt_m.z};
    out["up"] = {c.up.x, c.up.y, c.up.z};
    out["from_gltf"] = imported->source;
  }
  c.position_m = v3(r.vector<3>("position_m", a3(c.position_m), kCoordinate_m));
  const CNode look = r.child("look_at_m");
  c.lookAt_m = v3(r.vector<3>("look_at_m", a3(c.lookAt_m), kCoordinate_m));
  if (glm::length(c.lookAt_m - c.position_m) <= 0.0) look.fail("look_at_m equals position_m");
  const CNode up = r.child("up");
  c.up = v3(r.vector<3>("up", a3(c.up), kDirection));
  const glm::dvec3 view = glm::normalize(c.lookAt_m - c.position_m);
  const double upLen = glm::length(c.up);
  if (!(upLen > 0.0) || glm::length(glm::cross(view, c.up / upLen)) < 1e-9)
    up.fail("up must not be zero or parallel to the viewing direction");
  if (const CNode m = r.child("motion"); m.present()) {
    st.cameraMotion = parseCameraMotion(m, out["motion"], c);
    st.cameraMotionNode = m;
  }
  const CNode fl = imported ? imported->node : r.child("focal_length_mm");
  if (imported) {
    // glTF's perspective projection: the image's height spans yfov, f = (h/2)/tan(yfov/2).
    c.focalLength_m = 0.5 * st.imageHeight_m / std::tan(0.5 * imported->yfov_rad);
    if (!(c.focalLength_m >= 1e-6 && c.focalLength_m <= 1e2))
      fl.fail(fmt::format("its field of view {:g}° on the {:g} mm image gives a focal length of {:g} mm, outside (0.001, 10⁵] mm",
                          imported->yfov_rad * 180.0 / units::kPi, st.imageHeight_m * 1e3, c.focalLength_m * 1e3));
    out["focal_length_mm"] = c.focalLength_m * 1e3;
  } else {
    c.focalLength_m = units::mmToM(r.number("focal_length_mm", c.focalLength_m * 1e3, Range{1e-3, 1e5, true, false}));
  }
  const CNode fn = r.child("f_number"), ad = r.child("aperture_diameter_mm");
  if (fn.present() && ad.present()) ad.fail("give f_number or aperture_diameter_mm, not both");
  if (ad.present()) {
    if (!thin) ad.fail("a pinhole has no aperture diameter; its f_number is radiometric only");
    c.apertureDiameter_m = units::mmToM(r.number("aperture_diameter_mm", Range{0.0, 1e6, true, false}));
    c.fNumber = c.focalLength_m / *c.apertureDiameter_m;
  } else {
    c.fNumber = r.number("f_number", c.fNumber, Range{0.05, 1e4, false, false, "a thin lens needs only N(1+m) > 0.5"});
    if (!thin && c.fNumber < 0.5)
      fn.fail(fmt::format("f/{:g} is faster than f/0.5: a pinhole's radiometric N must be at least 0.5 (sin α ≤ 1)", c.fNumber));
  }
  // Focus: a distance from the lens, or infinity.
  const CNode fd = r.child("focus_distance_m");
  if (fd.present() && !thin) fd.fail("a pinhole has no focus; use model: thin_lens");
  double magnification = 0.0;
  if (fd.present() && fd.y.IsScalar() && (fd.y.Scalar() == "infinity" || fd.y.Scalar() == "inf")) {
    out["focus_distance_m"] = "infinity";
  } else if (fd.present()) {
    c.focusDistance_m = checkedNumber(fd, Range{0.0, 1e6, true, false, "beyond 10⁶ m, give infinity"});
    out["focus_distance_m"] = c.focusDistance_m;
    if (!(c.focusDistance_m > c.focalLength_m))
      fd.fail(fmt::format("must exceed the focal length ({} m): nothing nearer than f comes to a focus", c.focalLength_m));
    magnification = c.focalLength_m / (c.focusDistance_m - c.focalLength_m);
  } else if (thin) {
    out["focus_distance_m"] = "infinity";
  }
  if (thin && !c.apertureDiameter_m && !(c.fNumber * (1.0 + magnification) > 0.5))
    (fn.present() ? fn : fl).fail(fmt::format("the working f-number N(1+m) = {:.3g} must exceed 0.5 (sin α < 1)",
                                              c.fNumber * (1.0 + magnification)));
  // The working f-number of the rendered cone, 1/(2·NA) (Camera::workingFNumber): N(1+m) by the
  // sine condition; for a given stop D at image distance v, √(v² + (D/2)²)/D.
  if (thin && c.apertureDiameter_m) {
    const double v = c.focalLength_m * (1.0 + magnification), D = *c.apertureDiameter_m;
    st.workingFNumber = std::sqrt(v * v + 0.25 * D * D) / D;
  } else {
    st.workingFNumber = c.fNumber * (1.0 + magnification);
  }
  if (thin) {
    c.aperture = r.choice("aperture_shape", "circle", {"circle", "polygon"}) == "polygon" ? CameraDesc::Aperture::Polygon
                                                                                      : CameraDesc::Aperture::Circle;
    c.blades = static_cast<int>(r.integer("aperture_blades", c.blades, 3, 64));
    c.bladeRotation_rad = units::degToRad(r.number("aperture_rotation_deg", 0.0, Range{-360.0, 360.0}));
  } else {
    for (const char* k : {"aperture_shape", "aperture_blades", "aperture_rotation_deg"}) {
      const CNode x = r.child(k);
      if (x.present()) x.fail("a pinhole samples no aperture; use model: thin_lens");
    }
  }
  spectrumKey(r.child("transmittance"), out["transmittance"], SpectrumUse::Reflectance, c.transmittance);
  {
    // OpenCV's distortion models with its coefficient names and order.
    const CNode dn = r.child("distortion");
    MapReader dr(dn, out["distortion"]);
    const std::string model = dr.choice("model", "none", {"none", "brown_conrady", "kannala_brandt"});
    DistortionDesc& d = c.distortion;
    const Range any{-1e3, 1e3};
    if (model == "brown_conrady") {
      d.model = DistortionDesc::Model::BrownConrady;
      d.k1 = dr.number("k1", 0.0, any);
      d.k2 = dr.number("k2", 0.0, any);
      d.p1 = dr.number("p1", 0.0, any);
      d.p2 = dr.number("p2", 0.0, any);
      d.k3 = dr.number("k3", 0.0, any);
    } else if (model == "kannala_brandt") {
      d.model = DistortionDesc::Model::KannalaBrandt;
      d.k1 = dr.number("k1", 0.0, any);
      d.k2 = dr.number("k2", 0.0, any);
      d.k3 = dr.number("k3", 0.0, any);
      d.k4 = dr.number("k4", 0.0, any);
      if (thin) dr.child("model").fail("the fisheye (Kannala–Brandt) model needs model: pinhole");
    }
    dr.finish();
    if (d.model != DistortionDesc::Model::None) st.distortion = dn;
  }
  if (r.child("diffraction").present()) st.diffraction = r.child("diffraction");
  c.diffraction = r.boolean("diffraction", c.diffraction);
  const CNode pp = r.child("principal_point_px");
  if (pp.present()) {
    c.principalPoint_px = v2(r.vector<2>("principal_point_px", {0, 0}, Range{-65536.5, 65536.5, false, false, "on the sensor (checked against its size)"}));
    st.principalPoint = pp;
  } else {
    out["principal_point_px"] = "centre";
  }
  r.finish();
}

}  // namespace camsim::config
