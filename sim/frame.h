// From a config to a frame: the render job a config describes, and the seeds and grid its
// sensor stage uses. Every caller that renders a config goes through makeFrameJob and
// renderFrame (render/frame_job.h), and exposes through exposeFrame (sensor/sensor.h).
#pragma once

#include <cstdint>
#include <memory>

#include "render/frame_job.h"
#include "sensor/sensor.h"
#include "sim/config.h"
#include "sim/stage_clock.h"

namespace camsim {

/// The wavelength grid a config renders on: render.bands, or one band when every spectrum is
/// flat, else 16, over the render's wavelength range.
WavelengthGrid wavelengthGridOf(const Config& cfg);

/// \brief Builds the render job of `cfg`: the scene (stage "scene_build"; unreadable meshes and
/// textures are ConfigErrors), the camera over the pixel array, the sampling settings and the
/// focal-plane optics. With render.noise_budget it also builds the sensor that will expose the
/// frame (stage "sensor_setup"), whose noise sets the budget; `budgetSensor` receives it then.
/// With `scene` (a rig's other cameras), the job shares that scene (and its BVH) instead of
/// building one; its wavelength grid must be the config's.
FrameJob makeFrameJob(const Config& cfg, StageClock* clock = nullptr,
                      std::shared_ptr<const Sensor>* budgetSensor = nullptr,
                      std::shared_ptr<const Scene> scene = nullptr);

/// The temporal-noise seed of the config's frame: sensor.frame_seed, else render.seed.
inline uint64_t frameSeedOf(const Config& cfg) { return cfg.sensor.frameSeed.value_or(cfg.render.seed); }

}  // namespace camsim
