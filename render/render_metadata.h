// The render stage's part of metadata.json: the wavelength grid, how the frame was sampled,
// the rays it traced, its own error estimate and what the irradiance image holds.
#pragma once

#include <nlohmann/json_fwd.hpp>
#include <string>

#include "core/spectrum.h"
#include "render/frame_job.h"

namespace camsim {

/// "wavelength_grid": the bands' edges and why there are this many.
nlohmann::json wavelengthGridMetadata(const WavelengthGrid& grid, const std::string& reason);
/// \brief "sampling": spp, seed, threads, bounces, MIS, and with adaptive sampling the
/// criterion, the caps, why it stopped, the spp reached and the time it saved.
/// `requested` is the thread count asked for (0: the default), `threads` the one used.
nlohmann::json samplingMetadata(const FrameJob& job, const RenderedFrame& frame, int threads, int requested);
/// "rays": traced by kind, in total and per second.
nlohmann::json raysMetadata(const RenderStats& stats);
/// "error": the render's estimate of its own relative standard error, per pixel and of the frame.
nlohmann::json errorMetadata(const FrameJob& job, const RenderStats& stats);
/// "irradiance": mean and largest focal-plane irradiance and the mean illuminance.
nlohmann::json irradianceMetadata(const IrradianceImage& img, const BandValues& photopic);

class Scene;
/// \brief The table from the EXR's id.object and id.material values to names: id i + 1 is the
/// scene's object or material i (0: nothing hit). Objects are the config's shapes in file order,
/// then the geometry of area lights; materials are in the config's file order.
nlohmann::json idsMetadata(const Scene& scene);

}  // namespace camsim
