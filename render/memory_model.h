// The memory a frame needs: what render.memory_limit_MiB is checked against before anything
// is allocated.
#pragma once

#include <cstddef>

namespace camsim {

/// \brief Estimated peak memory of rendering and exposing an image of `pixels` pixels and
/// `bands` bands, in bytes: the irradiance image (bands + variance, depth, normal ×3, two ids,
/// spp: 4 bytes each), the replicates' variance terms and their window sums (24), the EXR
/// writer's illuminance plane (4), the raw frame (2), the expected electrons (4) and the
/// preview's float and 8-bit images (15). Adaptive sampling (`adaptive`) also holds two
/// frame-wide accumulators (its own and the pilot's: 8 bytes per band, Welford's statistics of
/// the total and of the electrons, 49), its own replicates' odd sums (8) and the quotas (4); a fixed-spp render
/// accumulates per tile. The program itself (code, libraries, the scene and its BVH) comes on
/// top: kProgramMemoryBytes.
double estimatedFrameMemoryBytes(size_t pixels, int bands, bool adaptive = false);

/// The program's own footprint: 72 MiB peak RSS for the default scene at 64×48 px (measured,
/// bench/RESULTS.md), rounded up.
constexpr double kProgramMemoryBytes = 96.0 * 1048576.0;

/// \brief Peak memory of the diffraction stage on a W×H image with a kernel of radius r px: the
/// kernel (side² floats) and six padded DFT planes ((W + min(r, W)) × (H + min(r, H)) floats each).
double estimatedDiffractionBytes(int width, int height, int radius);
/// \brief Exact PSF evaluations (Bessel function or polygon transform) a kernel of radius
/// `radius` px takes, per band, as optics/diffraction.cpp samples it: 256 per pixel within
/// `nearCore` px of the centre (twice the central disc), 16 out to the core radius `core`, and
/// for a polygon tailSub² in the tail beyond (a circle's tail is the cheap asymptotic series).
double diffractionKernelEvaluations(int nearCore, int core, int radius, bool polygon, int tailSub, int bands);

}  // namespace camsim
