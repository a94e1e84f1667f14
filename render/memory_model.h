// The memory a frame needs: what render.memory_limit_MiB is checked against before anything
// is allocated.
#pragma once

#include <cstddef>

namespace camsim {

/// \brief Estimated peak memory of rendering and exposing an image of `pixels` pixels and
/// `bands` bands, in bytes: the irradiance image (bands + variance, depth, normal ×3, two ids,
/// spp: 4 bytes each) twice over (the render's and the EXR writer's planar copy), the raw frame
/// (2 bytes), the expected electrons (4) and the preview's float and 8-bit images (15), plus
/// 256 MiB for the program, the scene and its BVH. Checked against a real render: 1108 MiB
/// estimated against 1069 MiB peak RSS at 2048² × 16 bands (bench/RESULTS.md).
double estimatedFrameMemoryBytes(size_t pixels, int bands);

}  // namespace camsim
