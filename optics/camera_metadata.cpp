#include "optics/camera_metadata.h"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <nlohmann/json.hpp>

#include "optics/camera.h"

namespace camsim {

using nlohmann::json;

json intrinsicsMetadata(const Camera& camera) {
  const Intrinsics& K = camera.intrinsics();
  const PixelArray& px = camera.pixels();
  const DistortionDesc& d = camera.distortion().desc();
  const char* model = d.model == DistortionDesc::Model::BrownConrady    ? "brown_conrady (cv::projectPoints)"
                      : d.model == DistortionDesc::Model::KannalaBrandt ? "kannala_brandt (cv::fisheye::projectPoints)"
                                                                        : "none";
  return {{"convention", "OpenCV: pixel centres at integer coordinates, x right, y down, z forward"},
          {"width", K.width},
          {"height", K.height},
          {"fx", K.fx},
          {"fy", K.fy},
          {"cx", K.cx},
          {"cy", K.cy},
          {"roi_px", px.hasRoi() ? json{px.roiX0, px.roiY0, px.roiWidth, px.roiHeight} : json{0, 0, px.width, px.height}},
          {"camera_matrix", {{K.fx, 0.0, K.cx}, {0.0, K.fy, K.cy}, {0.0, 0.0, 1.0}}},
          {"distortion_model", model},
          {"distortion", d.model == DistortionDesc::Model::KannalaBrandt ? json{d.k1, d.k2, d.k3, d.k4}
                                                                          : json{d.k1, d.k2, d.p1, d.p2, d.k3}}};
}

json cameraMetadata(const Camera& camera) {
  const PixelArray& px = camera.pixels();
  const CameraDesc& desc = camera.desc();
  const bool thin = camera.samplesAperture();
  auto distance = [](double d) { return std::isinf(d) ? json("infinity") : json(d); };
  json c = {{"model", thin ? "thin_lens" : "pinhole"},
            {"focal_length_m", desc.focalLength_m},
            {"f_number", camera.fNumber()},
            {"f_number_convention",
             thin && desc.apertureDiameter_m
                 ? "entrance pupil: camera.aperture_diameter_mm sets D, and f_number = f/D is paraxial (as pbrt, Blender "
                   "and ISETCam take it)"
                 : "radiometric: camera.f_number sets the image-side cone by the sine condition, sin(alpha) = 1/(2N(1+m))"},
            {"entrance_pupil_diameter_m", camera.entrancePupilDiameter_m()},
            {"image_side_numerical_aperture", camera.imageSideNA()},
            {"working_f_number", camera.workingFNumber()},
            {"working_f_number_means", "1/(2*NA) of the rendered cone: on-axis E = pi*L*T*NA^2 = pi*L*T/(4*N_w^2)"},
            {"working_f_number_paraxial", camera.paraxialWorkingFNumber()},
            {"pixel_pitch_m", {px.pitchX_m, px.pitchY_m}},
            {"fill_factor", px.fillFactor},
            {"image_distance_m", camera.imageDistance_m()}};
  if (thin) {
    // Depth of field of the rendered aperture, for a circle of confusion of two pixel pitches.
    const double coc = 2.0 * std::max(px.pitchX_m, px.pitchY_m);
    c["focus_distance_m"] = distance(camera.focusDistance_m());
    c["magnification"] = camera.magnification();
    c["aperture_shape"] =
        desc.aperture == CameraDesc::Aperture::Polygon ? fmt::format("{}-blade polygon", desc.blades) : "circle";
    c["depth_of_field"] = {{"circle_of_confusion_m", coc},
                           {"near_m", camera.nearLimit_m(coc)},
                           {"far_m", distance(camera.farLimit_m(coc))},
                           {"hyperfocal_m", camera.hyperfocal_m(coc)},
                           {"from", "the rendered entrance pupil D: blur D*|v_d - v|/v_d = circle of confusion"}};
    c["irradiance"] = "E = integral over the stop of L*T*cos^4(theta)/v^2 dA (Monte Carlo)";
  } else {
    c["camera_equation"] = "E = pi*L*T*cos^4(theta)/(4*N^2)";
  }
  const bool polygonStop = thin && desc.aperture == CameraDesc::Aperture::Polygon;
  c["diffraction"] =
      desc.diffraction
          ? json(fmt::format("{} of the stop at the working f-number 1/(2NA), per band centre, FFT convolution; the "
                             "kernel is not renormalised (render metadata 'diffraction' gives the energy it holds)",
                             polygonStop ? fmt::format("the squared Fourier transform of the {}-blade polygon", desc.blades)
                                         : std::string("the Airy pattern")))
          : json(false);
  return c;
}

json poseMetadata(const Camera& camera) {
  // Rows of R are the camera's axes in world coordinates; t = −R·C.
  const glm::dvec3 ax[3] = {camera.right(), camera.down(), camera.axis()};
  const glm::dvec3 C = camera.position();
  json R = json::array(), t = json::array(), w2c = json::array(), c2w = json::array();
  for (int i = 0; i < 3; ++i) {
    R.push_back({ax[i].x, ax[i].y, ax[i].z});
    const double ti = -(ax[i].x * C.x + ax[i].y * C.y + ax[i].z * C.z);
    t.push_back(ti);
    w2c.push_back({ax[i].x, ax[i].y, ax[i].z, ti});
  }
  w2c.push_back({0.0, 0.0, 0.0, 1.0});
  // The inverse: columns of Rᵀ are the axes, the translation the position.
  for (int i = 0; i < 3; ++i) c2w.push_back({ax[0][i], ax[1][i], ax[2][i], C[i]});
  c2w.push_back({0.0, 0.0, 0.0, 1.0});
  return {{"convention", "OpenCV: X_cam = R * X_world + t, camera x right, y down, z forward along the optical axis; "
                         "metres; with intrinsics.camera_matrix and intrinsics.distortion, cv::projectPoints(X_world, "
                         "Rodrigues(R), t, K, distortion) gives the pixel"},
          {"R_world_to_camera", R},
          {"t_world_to_camera_m", t},
          {"world_to_camera", w2c},
          {"camera_to_world", c2w},
          {"position_m", {C.x, C.y, C.z}}};
}

}  // namespace camsim
