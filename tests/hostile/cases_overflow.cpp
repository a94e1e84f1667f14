// Finite values whose arithmetic overflows: each is refused by the config's bounds, naming the
// key, before anything is rendered (a camera 10²⁰ m out tripped an Embree assertion; 1e308 W gave
// an infinite irradiance; f/1e-20 and a light of 1e-300 m gave NaN).
#include "hostile_case.h"

namespace camsim::hostile {

void overflowCases(std::vector<Case>& v) {
  static std::vector<std::string> names;
  names.reserve(128);
  const std::pair<std::string, std::string> scene{"scene.yaml", kScene};
  struct Set {
    const char* name;
    const char* set;     // --set key=value
    const char* expect;  // what the message must say beyond the key
  };
  const Set sets[] = {
      {"camera_far_from_the_origin", "camera.position_m=[1e20,0,0]", "out of range"},
      {"camera_looks_at_a_far_point", "camera.look_at_m=[0,1e300,0]", "out of range"},
      {"camera_up_overflows", "camera.up=[1e308,0,1]", "out of range"},
      {"f_number_tiny", "camera.f_number=1e-20", "out of range"},
      {"f_number_below_the_sine_limit", "camera.f_number=0.3", "faster than f/0.5"},
      {"f_number_huge", "camera.f_number=1e300", "out of range"},
      {"focal_length_huge", "camera.focal_length_mm=1e308", "out of range"},
      {"light_power_overflows", "lights.0.power_W=1e308", "out of range"},
      {"light_far_away", "lights.0.position_m=[0,0,1e300]", "out of range"},
      {"light_intensity_overflows", "lights.0={type: point, intensity_W_per_sr: 1e300}", "out of range"},
      {"light_lumens_overflow", "lights.0={type: point, power_lm: 1e300}", "out of range"},
      {"spot_direction_overflows", "lights.0={type: spot, direction: [1e308, 1e308, -1], power_W: 1}", "out of range"},
      {"sphere_light_radius_tiny", "lights.0={type: sphere, radius_m: 1e-300, power_W: 1}", "out of range"},
      {"rectangle_light_size_tiny", "lights.0={type: rectangle, size_m: [1e-300, 1], power_W: 1}", "out of range"},
      {"sun_irradiance_overflows", "lights.0={type: directional, irradiance_W_per_m2: 1e300}", "out of range"},
      {"sky_radiance_overflows", "lights.0={type: environment, radiance_W_per_sr_m2: 1e308}", "out of range"},
      {"sky_luminance_overflows", "lights.0={type: environment, luminance_cd_per_m2: 1e308}", "out of range"},
      {"lux_at_a_tiny_distance", "lights.0={type: point, illuminance_lux: 1, distance_m: 1e-300}", "out of range"},
      {"sphere_radius_huge", "objects.0.radius_m=1e300", "out of range"},
      {"sphere_radius_tiny", "objects.0.radius_m=1e-300", "out of range"},
      {"object_translated_far", "objects.0.transform.translate_m=[1e20,0,0]", "out of range"},
      {"object_scale_huge", "objects.0.transform.scale=1e300", "out of range"},
      {"object_scaled_past_the_bounds", "objects.0.transform={scale: 1000000, translate_m: [900000, 0, 0]}", "the scaled shape reaches"},
      {"object_rotation_huge", "objects.0.transform.rotate_deg=[1e300,0,0]", "out of range"},
      {"sensor_size_overflows", "sensor={resolution_px: [16, 12], sensor_size_mm: [1e308, 1e308]}", "out of range"},
      {"pixel_pitch_huge", "sensor.pixel_pitch_um=1e300", "out of range"},
      {"dark_current_huge", "sensor.dark_current_e_per_s=1e300", "out of range"},
      {"read_noise_huge", "sensor.read_noise_e=1e300", "out of range"},
      {"row_noise_huge", "sensor.row_noise_e=1e300", "out of range"},
      {"dsnu_huge", "sensor.dsnu_e=1e300", "out of range"},
      {"post_gain_read_noise_huge", "sensor.read_noise_post_gain_e=1e300", "out of range"},
      {"defect_fraction_above_one", "sensor.defects.hot_fraction=2", "out of range"},
      {"defect_fractions_summing_past_one", "sensor.defects={hot_fraction: 0.6, dead_fraction: 0.5}", "exceeds 1"},
      {"stuck_code_above_the_adc", "sensor.defects={stuck_fraction: 0.1, stuck_DN: 5000}", "above the largest code"},
      {"crosstalk_creates_charge", "sensor.crosstalk=[[0, 0.1, 0], [0.1, 0.9, 0.1], [0, 0.1, 0]]", "the fractions sum to 1.3"},
      {"crosstalk_negative_fraction", "sensor.crosstalk=[[0, -0.1, 0], [0, 1.1, 0], [0, 0, 0]]", "out of range"},
      {"crosstalk_per_site_on_mono", "sensor.crosstalk={r: [[0, 0, 0], [0, 1, 0], [0, 0, 0]]}", "a mono sensor takes one 3×3 kernel"},
      {"crosstalk_not_three_rows", "sensor.crosstalk=[[0, 1, 0]]", "expected a 3×3 kernel"},
      {"black_level_huge", "sensor.black_level_DN=1e300", "out of range"},
      {"full_well_huge", "sensor.full_well_e=1e300", "out of range"},
      {"exposure_huge", "sensor.exposure_time_ms=1e300", "out of range"},
      {"max_seconds_huge", "render.max_seconds=1e300", "out of range"},
      {"emission_spectrum_huge", "lights.0.spectrum={tabulated: [[400, 1e300], [700, 1]]}", "out of range"},
      {"checker_square_tiny", "materials.m.albedo={checker: {square_size_m: 1e-300}}", "out of range"},
  };
  for (const Set& s : sets) {
    const std::string set = s.set;
    const std::string key = set.substr(0, set.find('='));
    v.push_back({names.emplace_back(s.name).c_str(), "overflow", {scene}, "render scene.yaml --out out --set '" + set + "'",
                 2, {"--set " + set + ": " + key.substr(0, key.find('.', key.find('.') + 1)), s.expect}});
  }
  // A focus distance of 10³⁰⁸ m rendered black with the metadata of infinity.
  v.push_back({"focus_distance_huge", "overflow", {scene},
               "render scene.yaml --out out --set camera.model=thin_lens --set camera.focus_distance_m=1e308", 2,
               {"--set camera.focus_distance_m=1e308: camera.focus_distance_m: out of range"}});
  // The diffraction kernel at f/1000: 8583² px and 1.9·10¹⁰ PSF evaluations, refused at once.
  v.push_back({"diffraction_kernel_at_f1000", "overflow", {scene},
               "render scene.yaml --out out --set camera.f_number=1000 --set camera.diffraction=true "
               "--set sensor.pixel_pitch_um=3.45 --set sensor.resolution_px=[640,480] --set render.bands=16", 2,
               {"camera.diffraction: at working f/1000 the Airy pattern", "PSF evaluations"}});
  v.push_back({"diffraction_kernel_beyond_the_memory_limit", "overflow", {scene},
               "render scene.yaml --out out --set camera.f_number=16 --set camera.diffraction=true "
               "--set sensor.resolution_px=[1000,750] --set sensor.pixel_pitch_um=3.45 --set render.bands=1 "
               "--set render.memory_limit_MiB=100",
               2, {"camera.diffraction: ", "render.memory_limit_MiB = 100"}});
  // Not an overflow but a range: a tungsten light seen by the generic mono sensor (no IR-cut)
  // takes the automatic grid to ~1100 nm, beyond a reflectance table that ends at 730 nm; a
  // table is zero where it has no samples, so the surface would silently go black there.
  v.push_back({"reflectance_table_short_of_the_infrared_grid", "overflow", {scene},
               "render scene.yaml --out out --set 'lights.0.spectrum={blackbody_K: 2856}' "
               "--set 'materials.m.albedo={tabulated: [[380, 0.5], [730, 0.5]]}'",
               2, {"materials.m.albedo.tabulated: the table covers 380–730 nm but the render's wavelength grid is 380–",
                   "render.wavelength_max_nm is auto", "give sensor.ir_cut"}});
  // A rig camera's pose is its place in the rig frame; a key of its own camera map is named by
  // its rig path; two cameras cannot share a name (their output folders).
  v.push_back({"rig_camera_with_its_own_position", "overflow", {scene},
               "render scene.yaml --out out --set 'rig=[{name: a}, {name: b, camera: {position_m: [0, 0, 1]}}]'", 2,
               {"rig.1.camera.position_m: a rig camera's pose is its offset_m and rotate_deg in the rig frame"}});
  v.push_back({"rig_camera_with_an_unknown_key", "overflow", {scene},
               "render scene.yaml --out out --set 'rig=[{name: a, camera: {focal_length_cm: 3}}]'", 2,
               {"rig.0.camera.focal_length_cm: unknown key"}});
  v.push_back({"rig_cameras_with_one_name", "overflow", {scene},
               "render scene.yaml --out out --set 'rig=[{name: a}, {name: a, offset_m: [0.1, 0, 0]}]'", 2,
               {"rig.1.name: two rig cameras are named 'a'"}});
  // Commands that take one camera refuse a rig rather than use its first camera.
  v.push_back({"rig_given_to_sfr", "overflow", {scene}, "sfr scene.yaml --out out --set 'rig=[{name: a}]'", 2,
               {"scene.yaml: rig: `camsim sfr` takes one camera"}});
  v.push_back({"rig_given_to_characterize", "overflow", {scene},
               "characterize scene.yaml --out out --set 'rig=[{name: a}]'", 2, {"rig: `camsim characterize` takes one camera"}});
  // A sequence's frames are not one still frame: the single-frame commands refuse it; a frame
  // whose exposure and readout outlast the frame period, a trajectory that runs back in time, a
  // rig camera moving on its own, and a sequence of 10⁷ frames are refused when the config is read.
  v.push_back({"sequence_given_to_sfr", "overflow", {scene}, "sfr scene.yaml --out out --set sequence.frames=3", 2,
               {"scene.yaml: sequence: `camsim sfr` takes one still frame"}});
  v.push_back({"sequence_given_to_converge", "overflow", {scene}, "converge scene.yaml --out out --set sequence.frames=3", 2,
               {"sequence: `camsim converge` takes one still frame"}});
  v.push_back({"sequence_exposure_longer_than_the_frame", "overflow", {scene},
               "render scene.yaml --out out --set sequence.fps=1000 --set sequence.frames=2 --set sensor.exposure_time_ms=2", 2,
               {"sequence: sensor.exposure_time_ms (2 ms) plus the readout", "longer than the 1 ms frame period at 1000 fps"}});
  v.push_back({"sequence_keyframes_back_in_time", "overflow", {scene},
               "render scene.yaml --out out --set sequence.frames=2 --set 'objects.0.motion=[{t_s: 1}, {t_s: 1, translate_m: [1, 0, 0]}]'", 2,
               {"objects.0.motion.1.t_s: 1 s does not follow the previous keyframe's 1 s"}});
  v.push_back({"sequence_with_a_rig_camera_of_its_own_motion", "overflow", {scene},
               "render scene.yaml --out out --set sequence.frames=2 --set 'rig=[{name: a, camera: {motion: [{t_s: 0}]}}]'", 2,
               {"rig.0.camera.motion: a rig camera's pose is its offset_m and rotate_deg in the rig frame"}});
  v.push_back({"sequence_of_ten_million_frames", "overflow", {scene}, "render scene.yaml --out out --set sequence.frames=10000000", 2,
               {"sequence.frames: out of range: 10000000 is not in [1, 1000000]"}});
}

}  // namespace camsim::hostile
