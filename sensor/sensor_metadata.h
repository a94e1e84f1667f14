// The sensor's part of metadata.json: its model, parameters, the terms that ran, the seeds and
// what the frame holds.
#pragma once

#include <cstdint>
#include <nlohmann/json_fwd.hpp>

namespace camsim {

class Sensor;
struct RawFrame;

/// \brief "sensor": the EMVA 1288 parameters in SI units, the chain's terms in order, the frame
/// and sensor seeds, the raw convention, the frame's mean DN and saturated fraction.
nlohmann::json sensorMetadata(const Sensor& sensor, uint64_t frameSeed, const RawFrame& raw);

}  // namespace camsim
