# An 8192x8192 sensor
# Stresses: refused up front: 9.1 GiB estimated against the 8 GiB default render.memory_limit_MiB
# Run it: camsim render configs/stability/sensor_8192.yaml --out DIR; tests/stability checks its invariants.
render: {spp: 4, seed: 7, bands: 16}
camera: {position_m: [0, 0, 0], look_at_m: [0, 1, 0], up: [0, 0, 1], focal_length_mm: 2, f_number: 2.8}
sensor: {resolution_px: [8192, 8192], pixel_pitch_um: 1, exposure_time_ms: 2}
materials: {grey: {type: lambert, albedo: 0.5}}
objects:
  - {shape: rectangle, size_m: [4, 4], material: grey, transform: {rotate_deg: [90, 0, 0], translate_m: [0, 1, 0]}}
lights:
  - {type: directional, direction: [0, 1, -1], illuminance_lux: 1000}
