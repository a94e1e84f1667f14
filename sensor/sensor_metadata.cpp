#include "sensor/sensor_metadata.h"

#include <nlohmann/json.hpp>

#include "sensor/sensor.h"

namespace camsim {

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
          {"saturated_means", "clipped at the full well or at the ADC's top code"}};
}

}  // namespace camsim
