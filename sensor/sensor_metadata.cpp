#include "sensor/sensor_metadata.h"

#include <cmath>
#include <nlohmann/json.hpp>

#include "sensor/sensor.h"

namespace camsim {

namespace {

// The defect map: counts, and each defective pixel as [x, y] of the frame (up to 100 000).
nlohmann::json defectsMetadata(const Sensor& sensor) {
  const std::vector<uint8_t>& map = sensor.defectMap();
  if (map.empty()) return false;
  const auto& df = sensor.desc().defects;
  nlohmann::json hot = nlohmann::json::array(), dead = nlohmann::json::array(), stuck = nlohmann::json::array();
  size_t counts[4] = {0, 0, 0, 0}, listed = 0;
  constexpr size_t kMaxListed = 100000;
  const int w = sensor.width();
  for (size_t p = 0; p < map.size(); ++p) {
    if (!map[p]) continue;
    ++counts[map[p]];
    if (++listed > kMaxListed) continue;
    const nlohmann::json xy = {static_cast<int>(p % w), static_cast<int>(p / w)};
    (map[p] == Sensor::kHot ? hot : map[p] == Sensor::kDead ? dead : stuck).push_back(xy);
  }
  return {{"hot_fraction", df.hotFraction},
          {"dead_fraction", df.deadFraction},
          {"stuck_fraction", df.stuckFraction},
          {"hot_dark_current_e_per_s", df.hotDarkCurrent_e_per_s},
          {"stuck_DN", df.stuckDN < 0 ? std::ldexp(1.0, sensor.desc().adcBits) - 1.0 : df.stuckDN},
          {"hot_count", counts[Sensor::kHot]},
          {"dead_count", counts[Sensor::kDead]},
          {"stuck_count", counts[Sensor::kStuck]},
          {"map_means", "frame pixel [x, y] of each defect, fixed by sensor_seed; listed up to 100000"},
          {"listed_all", listed <= kMaxListed},
          {"hot", hot},
          {"dead", dead},
          {"stuck", stuck}};
}

}  // namespace

nlohmann::json sensorMetadata(const Sensor& sensor, uint64_t frameSeed, const RawFrame& raw) {
  const SensorDesc& d = sensor.desc();
  double sum = 0.0;
  for (uint16_t v : raw.dn) sum += v;
  return {{"model", "EMVA 1288 linear camera: mu_y = K(eta mu_p + mu_d) + black"},
          {"exposure_time_s", d.exposureTime_s},
          {"cfa", cfaName(sensor.frameCfa())},
          {"cfa_means", "the pattern as seen from the frame's first pixel (the region of interest's origin)"},
          {"cfa_of_full_sensor", cfaName(d.cfa)},
          {"system_gain_DN_per_e", d.systemGain_DN_per_e},
          {"analogue_gain", d.analogueGain},
          {"K_DN_per_e", d.K()},
          {"black_level_DN", d.blackLevel_DN},
          {"adc_bits", d.adcBits},
          {"full_well_e", d.fullWell_e},
          {"read_noise_e", d.readNoise_e},
          {"read_noise_shape", d.readNoiseTukey ? "tukey_lambda" : "gaussian"},
          {"read_noise_post_gain_e", d.readNoisePostGain_e},
          {"nonlinearity_at_full_well_percent", d.nonlinearity * 100.0},
          {"read_noise_input_referred_e",
           std::sqrt(d.readNoise_e * d.readNoise_e + std::pow(d.readNoisePostGain_e / d.analogueGain, 2))},
          {"row_noise_e", d.rowNoise_e},
          {"column_noise_e", d.columnNoise_e},
          {"dsnu_e", d.dsnu_e},
          {"prnu_percent", d.prnu * 100.0},
          {"dark_current_e_per_s", d.darkCurrentAtTemperature_e_per_s()},
          {"temperature_C", d.temperature_C},
          {"mean_dark_electrons", sensor.meanDarkElectrons()},
          {"frame_seed", frameSeed},
          {"sensor_seed", d.seed},
          {"stages", sensor.stages()},
          {"raw_convention", "raw.png: 16-bit greyscale PNG, DN in the low adc_bits bits (not shifted), rows top to bottom"},
          {"mean_DN", raw.dn.empty() ? 0.0 : sum / raw.dn.size()},
          {"saturated_fraction", raw.dn.empty() ? 0.0 : static_cast<double>(raw.saturated) / raw.dn.size()},
          {"saturated_means", "clipped at the full well or at the ADC's top code"},
          {"defects", defectsMetadata(sensor)},
          {"crosstalk", d.crosstalk.empty() ? nlohmann::json(false)
                        : nlohmann::json({{"kernels", d.crosstalk},
                                          {"kernels_means", d.crosstalk.size() == 1
                                                                ? "one 3x3 kernel (row-major, centre 4) for every pixel"
                                                                : "3x3 kernels (row-major, centre 4) of the R, Gr, Gb and B sites"}})}};
}

}  // namespace camsim
