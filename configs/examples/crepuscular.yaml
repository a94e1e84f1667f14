# Crepuscular rays: low sunlight through the gaps of a barn's back wall into a foggy room. The
# fog (visibility 40 m, forward-scattering droplets, g = 0.7) fills the room's box, bounded by a
# `none` surface; the sun (a 0.533 deg disc) shines through the gaps and the beams glow where it
# scatters toward the camera. Every key is documented in docs/config.md (`media`).
#   camsim render configs/examples/crepuscular.yaml --out crepuscular
# (README's picture: --set render.spp=512; fog is noisy where beams cross a line of sight)

render: {spp: 64, seed: 1, max_bounces: 4}

camera:
  position_m: [1.2, -2.6, 1.1]
  look_at_m: [-0.4, 3.0, 1.5]
  up: [0, 0, 1]
  focal_length_mm: 2.4

sensor:
  resolution_px: [640, 480]
  pixel_pitch_um: 3.45
  exposure_time_ms: 0.25
  cfa: RGGB
  ir_cut:
    tabulated: [[380, 0.0], [400, 0.9], [640, 0.92], [660, 0.5], [680, 0.05], [730, 0.0]]

media:
  fog: {visibility_m: 40, albedo: 0.95, g: 0.7}

materials:
  wood: {type: lambert, albedo: 0.35}
  floor: {type: lambert, albedo: {checker: {a: 0.5, b: 0.25, square_size_m: 0.5}}}

objects:
  # The room's air: a box of fog with no surface of its own.
  - {name: air, shape: box, size_m: [6.0, 6.0, 3.0], material: none, interior_medium: fog,
     transform: {translate_m: [0, 0, 1.5]}}
  - {name: floor, shape: rectangle, size_m: [6.2, 6.2], material: floor}
  - {name: roof, shape: box, size_m: [6.4, 6.4, 0.1], material: wood, transform: {translate_m: [0, 0, 3.06]}}
  - {name: left_wall, shape: box, size_m: [0.1, 6.4, 3.1], material: wood, transform: {translate_m: [-3.06, 0, 1.5]}}
  - {name: right_wall, shape: box, size_m: [0.1, 6.4, 3.1], material: wood, transform: {translate_m: [3.06, 0, 1.5]}}
  # The back wall: vertical boards with gaps between them.
  - {name: board0, shape: box, size_m: [0.8, 0.1, 3.1], material: wood, transform: {translate_m: [-2.6, 3.06, 1.5]}}
  - {name: board1, shape: box, size_m: [0.8, 0.1, 3.1], material: wood, transform: {translate_m: [-1.55, 3.06, 1.5]}}
  - {name: board2, shape: box, size_m: [0.8, 0.1, 3.1], material: wood, transform: {translate_m: [-0.5, 3.06, 1.5]}}
  - {name: board3, shape: box, size_m: [0.8, 0.1, 3.1], material: wood, transform: {translate_m: [0.55, 3.06, 1.5]}}
  - {name: board4, shape: box, size_m: [0.8, 0.1, 3.1], material: wood, transform: {translate_m: [1.6, 3.06, 1.5]}}
  - {name: board5, shape: box, size_m: [0.6, 0.1, 3.1], material: wood, transform: {translate_m: [2.65, 3.06, 1.5]}}

lights:
  - name: sun
    type: directional
    direction: [0.25, -0.8, -0.45]
    irradiance_W_per_m2: 900
    angular_diameter_deg: 0.533
    spectrum: {blackbody_K: 5800}
  - {name: sky, type: environment, radiance_W_per_sr_m2: 2}
