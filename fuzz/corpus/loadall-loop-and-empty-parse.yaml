, 1], focal_length_mm: 1, f_number: 2.8}
sensor: {resolution_px: [32, 24], pixel_pitch_um: 5, blackcfa_level_DN: 32, exposure_time_ms: 2, read_noise_e: 2, dark_current_e_per_s: 1}
materials: {grey: {type: lambert, albedo: 0.5}}
objects:
  - {shape: rectangle, size_m: [0.3, 0.3], material: grey, transform: {rotate_deg: [90, 0, 0], translate_m: [-0.1, 1, 0]}}
  - {shape: box, size_m: [0.2, 0.2, 0.2], material: grey, transform: {translate_m: [-0.1, 0.8, 0.25]}}
lights:
  - {type: sphere, position_m: [0.12, 1.5, 0.0], radius_m: 0.02, radiance_W_per_sr_m2: 1.0e9}
 grey, transform: {rotate_deg: null  0,]0, translate_m: [0, 1, 0]}}
  - {shape: sphere, radius_m: 0.01, material: grey, transfor_sr_m2: 0.1 0], up: [0, 0, 1], focal_length_mm: 2, f_number: 2.8}
sensor: {resolution_px: [32, 24], pixel_pitch_um: 5, black_level_DN: 32, exposure_timÿÿÿe_ms: 2, read_noise_e: 2, dark_current_e_per_s: 1}
materials: {grey: {type: lambert, albedo: 0.5}}
objects:
  - {shape: rectangle, size_m: [4, 4], material: grey, transform: {rotate_deg: null  0,]0, translate_m: [0, 1, 0]}}
  - {shape: sphere, radius_m: 0.01, material: grey, transfor_sr_m2: 0.1}
