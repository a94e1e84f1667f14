#include "core/cpus.h"
#include "render/render_metadata.h"

#include <algorithm>
#include <cmath>
#include <nlohmann/json.hpp>

#include "scene/scene.h"

namespace camsim {

using nlohmann::json;

json wavelengthGridMetadata(const WavelengthGrid& grid, const std::string& reason) {
  json lower = json::array(), upper = json::array();
  for (int b = 0; b < grid.bands(); ++b) {
    lower.push_back(grid.lower_nm(b));
    upper.push_back(grid.upper_nm(b));
  }
  return {{"bands", grid.bands()}, {"reason", reason}, {"lower_nm", lower}, {"upper_nm", upper}};
}

namespace {

json adaptiveMetadata(const FrameJob& job, const RenderedFrame& frame) {
  const IrradianceImage& img = frame.image;
  const SamplingSettings& s = job.sampling;
  uint32_t lo = ~0u, hi = 0;
  double mean = 0.0;
  for (uint32_t k : img.spp) {
    lo = std::min(lo, k);
    hi = std::max(hi, k);
    mean += k;
  }
  mean /= std::max<size_t>(1, img.spp.size());
  size_t reached = 0;
  for (size_t p = 0; p < img.pixels(); ++p) {
    const double m = img.totalIrradiance(p);
    if (m == 0.0 || std::sqrt(img.variance[p]) <= s.targetRelativeError * m) ++reached;
  }
  const double renderSeconds = frame.stats.seconds;
  const bool budget = job.noiseBudget.enabled();
  return {{"criterion", budget ? "noise budget" : "target relative error"},
          {"noise_budget", job.noiseBudget.fraction},
          {"target_relative_error", s.targetRelativeError},
          {"estimated_seconds_at_fixed_spp_max", mean > 0 ? renderSeconds * hi / mean : 0.0},
          {"estimated_seconds_saved", mean > 0 ? renderSeconds * (hi / mean - 1.0) : 0.0},
          {"time_saved_basis", "a fixed-spp render needs spp_max in every pixel to meet the same criterion everywhere"},
          {"max_spp", s.maxSpp},
          {"max_seconds", s.maxSeconds},
          {"stopped_by", frame.stats.adaptiveStop},
          {"spp_min", lo},
          {"spp_mean", mean},
          {"spp_max", hi},
          {"fraction_of_pixels_at_target",
           budget || !img.pixels() ? json(nullptr) : json(static_cast<double>(reached) / img.pixels())},
          {"spp_map", "irradiance.exr channel spp"}};
}

}  // namespace

json samplingMetadata(const FrameJob& job, const RenderedFrame& frame, int threads, int requested) {
  const SamplingSettings& s = job.sampling;
  const CpuBudget& cpu = cpuBudget();
  json j = {{"spp", s.spp},
            {"seed", s.seed},
            {"threads", threads},
            {"threads_requested", requested > 0 ? json(requested) : json("default")},
            {"threads_capped", requested > cpu.usable},
            {"cpus", {{"affinity", cpu.affinity},
                      {"cgroup_quota", cpu.quota > 0.0 ? json(cpu.quota) : json("none")},
                      {"usable", cpu.usable},
                      {"means", "CPUs the process may use: its affinity mask and its cgroup's CPU quota; the default "
                                "thread count, and the cap on --threads"}}},
            {"sequence", s.sobol
                             ? json{{"type", "sobol"},
                                    {"means", "Owen-scrambled Sobol points (Burley 2020) for the pixel, lens, time, light, "
                                              "BSDF and roulette draws, in two independent replicates (even and odd samples)"},
                                    {"variance", "the replicates' difference, its ratio to the sample variance pooled over "
                                                 "3x3 pixels, times the pixel's sample variance"}}
                             : json{{"type", "stratified"},
                                    {"means", s.sobol ? "adaptive sampling: pixel, lens and time strata, independent draws "
                                                        "beyond (its quotas assume errors falling as 1/sqrt(n))"
                                                      : "pixel, lens and time strata, independent draws beyond"},
                                    {"variance", "the sample variance"}}},
            {"light_selection",
             s.integrator.selectLights
                 ? json{{"mode", "contribution"},
                        {"selectable_lights", job.scene->selectableLights()},
                        {"means", "at each vertex one of the still point, spot, sphere and rectangle lights, picked in "
                                  "proportion to its intensity toward the point over the squared distance times the "
                                  "receiver's greatest cosine over the light; every other light sampled once"}}
                 : json{{"mode", "all"}, {"means", "one sample of every light at each vertex"}}},
            {"max_bounces", s.integrator.maxBounces},
            {"mis", job.scene->hasSampledEmitters()},
            {"indirect", s.integrator.maxBounces > 0}};
  if (!frame.image.spp.empty()) j["adaptive"] = adaptiveMetadata(job, frame);
  return j;
}

json raysMetadata(const RenderStats& stats) {
  return {{"camera", stats.rays.camera},
          {"shadow", stats.rays.shadow},
          {"bounce", stats.rays.bounce},
          {"aov", stats.aovRays},
          {"total", stats.rays.total() + stats.aovRays},
          {"per_second", stats.seconds > 0 ? (stats.rays.total() + stats.aovRays) / stats.seconds : 0.0}};
}

json errorMetadata(const FrameJob& job, const RenderStats& stats) {
  json err = {{"quantity", "total focal-plane irradiance per pixel"},
              {"estimator", job.sampling.sobol
                                ? "two independent replicates' difference, as a ratio to the sample variance pooled over 3x3 "
                                  "pixels, times the pixel's sample variance of the mean (sampling.sequence)"
                                : "sample variance of the pixel mean (conservative for stratified samples)"},
              {"pixels_with_signal", stats.pixelsWithSignal}};
  if (job.sampling.spp > 1) {
    err["mean_relative_std_error"] = stats.meanRelativeStdError;
    err["p95_relative_std_error"] = stats.p95RelativeStdError;
    err["frame_relative_std_error"] = stats.frameRelativeStdError;
  } else {
    err["mean_relative_std_error"] = nullptr;
    err["note"] = "not estimated: one sample per pixel has no sample variance";
  }
  return err;
}

json irradianceMetadata(const IrradianceImage& img, const BandValues& photopic) {
  double sumE = 0.0, maxE = 0.0, sumY = 0.0;
  for (size_t p = 0; p < img.pixels(); ++p) {
    const double e = img.totalIrradiance(p);
    sumE += e;
    maxE = std::max(maxE, e);
    for (int b = 0; b < img.bands; ++b) sumY += photopic[b] * img.E[p * img.bands + b];
  }
  const double npx = static_cast<double>(img.pixels());
  return {{"mean_W_per_m2", npx > 0 ? sumE / npx : 0.0},
          {"max_W_per_m2", maxE},
          {"mean_illuminance_lux", npx > 0 ? sumY / npx : 0.0}};
}

json idsMetadata(const Scene& scene) {
  json objects = json::array(), materials = json::array();
  for (size_t i = 0; i < scene.objectCount(); ++i) {
    const int o = static_cast<int>(i), m = scene.objectMaterial(o), l = scene.objectLight(o);
    json e = {{"id", i + 1}, {"name", scene.objectName(o)}, {"kind", l >= 0 ? "area light" : "shape"}};
    if (m >= 0) e["material_id"] = m + 1;
    objects.push_back(std::move(e));
  }
  for (size_t i = 0; i < scene.materials().size(); ++i)
    materials.push_back({{"id", i + 1}, {"name", scene.materials()[i].name()}});
  return {{"none", 0},
          {"channels", "irradiance.exr id.object and id.material (uint32): the first surface each pixel's centre ray hits"},
          {"object", objects},
          {"material", materials}};
}

}  // namespace camsim
