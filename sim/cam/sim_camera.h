// The sim backend of the frame interface: a camera defined by a camsim config (scene, optics,
// sensor) whose frames come from the render and the sensor stage.
#pragma once

#include <memory>
#include <string>

#include "sim/cam/camera.h"
#include "sim/config.h"

namespace camsim::cam {

/// \brief A sim camera. Each queued request is exposed with its controls (ExposureTime,
/// AnalogueGain, DigitalGain, FrameDurationLimits); frames complete in order on a producer
/// thread; the scene is rendered once and reused while scene and optics are unchanged.
std::shared_ptr<Camera> makeSimCamera(const std::string& id, Config cfg, int threads = 0);
/// A rig camera of a sequence: `cfg` its config (a rig camera's), `onRig` its fixed place on the
/// rig frame (rigOffsetOf), which the config's camera motion moves. It has a scene of its own, so
/// that it streams at its own times.
std::shared_ptr<Camera> makeSimRigCamera(const std::string& id, Config cfg, const Pose& onRig, int threads = 0);

/// How many times a sim camera has rendered its scene (-1 if `c` is not a sim camera).
int simRenderCount(const Camera& c);

}  // namespace camsim::cam
