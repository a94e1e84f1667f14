#include "sim/frame.h"

#include <algorithm>
#include <fmt/format.h>

#include <stdexcept>

namespace camsim {

WavelengthGrid wavelengthGridOf(const Config& cfg) {
  return WavelengthGrid(cfg.render.wavelengthMin_nm, cfg.render.wavelengthMax_nm, bandsOf(cfg), cfg.render.referenceMax_nm);
}

namespace {

FrameJob buildJob(const Config& cfg, std::shared_ptr<const Scene> scene) {
  FrameJob job;
  const WavelengthGrid grid = wavelengthGridOf(cfg);
  // Scene build errors (unreadable meshes, textures) are user errors: nothing is written yet.
  if (scene) {
    job.scene = std::move(scene);
  } else {
    try {
      job.scene = std::make_shared<const Scene>(cfg.scene, grid);
    } catch (const std::runtime_error& e) {
      throw ConfigError(fmt::format("{}: {}", cfg.source, e.what()));
    }
  }
  job.camera = std::make_shared<const Camera>(cfg.camera, cfg.pixels, grid);
  SamplingSettings& s = job.sampling;
  s.spp = cfg.render.spp;
  s.seed = cfg.render.seed;
  s.tileSize = cfg.render.tileSize_px;
  s.integrator.maxBounces = resolveMaxBounces(cfg);
  s.integrator.rouletteDepth = cfg.render.rouletteDepth;
  {
    using LS = RenderDesc::LightSelection;
    const LS ls = cfg.render.lightSelection;
    s.integrator.selectLights =
        ls == LS::Contribution || (ls == LS::Auto && job.scene->selectableLights() > kAutoSelectLights);
  }
  s.targetRelativeError = cfg.render.targetRelativeError;
  s.maxSpp = cfg.render.maxSpp;
  s.maxSeconds = cfg.render.maxSeconds;
  s.textureFootprint = cfg.render.textureFootprint;
  s.sobol = cfg.render.sobol;
  job.diffraction = cfg.camera.diffraction;
  return job;
}

}  // namespace

FrameJob makeFrameJob(const Config& cfg, StageClock* clock, std::shared_ptr<const Sensor>* budgetSensor,
                      std::shared_ptr<const Scene> scene) {
  const bool shared = scene != nullptr;
  FrameJob job = clock && !shared ? clock->run("scene_build", [&] { return buildJob(cfg, nullptr); })
                                  : buildJob(cfg, std::move(scene));
  if (cfg.render.noiseBudget > 0.0) {
    // The budget needs the sensor before the render: its noise sets how long to sample.
    auto setup = [&] { return std::make_shared<const Sensor>(cfg.sensor, cfg.pixels, job.grid()); };
    const std::shared_ptr<const Sensor> sensor = clock ? clock->run("sensor_setup", setup) : setup();
    job.noiseBudget = sensor->noiseBudget(cfg.render.noiseBudget);
    if (budgetSensor) *budgetSensor = sensor;
  }
  return job;
}

}  // namespace camsim
