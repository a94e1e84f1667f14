# A room's floor lit by a small lamp on one side of a low wall; beyond the wall (the right sixth
# of the frame), the floor the lamp cannot see, lit only by what the ceiling and the wall send
# back: its relative noise is some 5-30x the lit floor's (bench/adaptive.sh).
render: {spp: 16, max_bounces: 3, seed: 1, bands: 3, max_spp: 8192}
camera: {model: pinhole, position_m: [0, -2.4, 1.5], look_at_m: [-0.6, 0.3, 0], up: [0, 0, 1], focal_length_mm: 4.0, f_number: 2.8}
sensor: {resolution_px: [320, 240], pixel_pitch_um: 6.9, exposure_time_ms: 8, enabled: false}
output: {preview_png: false}
materials:
  floor: {type: lambert, albedo: 0.6}
  wall: {type: lambert, albedo: 0.8}
objects:
  - {name: floor, shape: rectangle, size_m: [6, 6], material: floor}
  - {name: ceiling, shape: rectangle, size_m: [6, 6], material: wall, transform: {translate_m: [0, 0, 2.2]}}
  - {name: wall, shape: box, size_m: [0.1, 3.0, 0.6], material: wall, transform: {translate_m: [0.0, 0.3, 0.3]}}
lights:
  - {type: sphere, radius_m: 0.05, position_m: [-1.0, 0.3, 0.45], power_W: 60}
