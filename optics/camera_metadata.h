// The camera's part of metadata.json: its intrinsics (OpenCV convention) and its optics.
#pragma once

#include <nlohmann/json_fwd.hpp>

namespace camsim {

class Camera;

/// \brief "intrinsics": image size, fx, fy, cx, cy and the camera matrix in OpenCV's
/// convention, the region of interest on the full array, the distortion model and coefficients.
nlohmann::json intrinsicsMetadata(const Camera& camera);
/// \brief "camera": the model, focal length, f-number, pixel pitch and fill factor, image
/// distance; for a thin lens also focus, magnification, working f-number, the stop and the
/// depth of field (circle of confusion two pixel pitches); whether diffraction is on.
nlohmann::json cameraMetadata(const Camera& camera);
/// \brief The camera's pose in OpenCV's convention (x right, y down, z forward): the world-to-camera
/// rotation R and translation t (X_cam = R·X_world + t), both 4×4 matrices and the position.
nlohmann::json poseMetadata(const Camera& camera);

}  // namespace camsim
