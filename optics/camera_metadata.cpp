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
  json c = {{"model", camera.samplesAperture() ? "thin_lens" : "pinhole"},
            {"focal_length_m", desc.focalLength_m},
            {"f_number", camera.fNumber()},
            {"pixel_pitch_m", {px.pitchX_m, px.pitchY_m}},
            {"fill_factor", px.fillFactor},
            {"image_distance_m", camera.imageDistance_m()}};
  if (camera.samplesAperture()) {
    // Depth of field for a circle of confusion of two pixel pitches.
    const double coc = 2.0 * std::max(px.pitchX_m, px.pitchY_m);
    c["focus_distance_m"] = std::isinf(camera.focusDistance_m()) ? json("infinity") : json(camera.focusDistance_m());
    c["magnification"] = camera.magnification();
    c["working_f_number"] = camera.workingFNumber();
    c["aperture_diameter_m"] = camera.apertureDiameter_m();
    c["aperture_shape"] =
        desc.aperture == CameraDesc::Aperture::Polygon ? fmt::format("{}-blade polygon", desc.blades) : "circle";
    c["circle_of_confusion_m"] = coc;
    c["hyperfocal_distance_m"] = camera.hyperfocal_m(coc);
    c["irradiance"] =
        "E = integral over the stop of L*T*cos^4(theta)/v^2 dA (Monte Carlo); the stop follows the sine condition, "
        "sin(alpha) = 1/(2N(1+m))";
  } else {
    c["camera_equation"] = "E = pi*L*T*cos^4(theta)/(4*N^2)";
  }
  c["diffraction"] = desc.diffraction
                         ? json("Airy PSF of a circular stop at the working f-number, per band centre, FFT convolution")
                         : json(false);
  return c;
}

}  // namespace camsim
