// What every camera model shares: the pose (x right, y down, z forward, OpenCV's camera
// frame), the intrinsics of the image, the pixel array and the lens distortion.
#pragma once

#include <glm/vec3.hpp>

#include "core/pixel_array.h"
#include "optics/distortion.h"

namespace camsim {

/// \brief Pinhole intrinsics in the OpenCV convention: pixel centres at integer coordinates,
/// x right, y down, the optical axis +z.
struct Intrinsics {
  double fx = 0, fy = 0, cx = 0, cy = 0;
  int width = 0, height = 0;
};

/// \brief The camera's frame in the world and its image.
struct CameraFrame {
  glm::dvec3 position{0.0}, right{1.0, 0.0, 0.0}, down{0.0, 0.0, -1.0}, axis{0.0, 1.0, 0.0};
  Intrinsics K;
  double invFx = 0.0, invFy = 0.0;  ///< 1/fx, 1/fy
  PixelArray pixels;                ///< the full array; the image is its region of interest
  Distortion distortion;
};

}  // namespace camsim
