# Outdoors under an analytic clear sky (Preetham, Shirley & Smits 1999) with the sun's disc: a
# grey ground, a white and a grey box and a silver ball, the sun 20° high behind the camera's right, at
# turbidity 3. The sky's luminance and colour and the sun's spectrum at the ground follow from
# those two numbers; nothing here is scaled by hand. docs/config.md (`type: sky`) lists the keys.
#   camsim render configs/examples/sky.yaml --out sky

render: {spp: 32, seed: 1, bands: 16}

camera:
  position_m: [0.0, -6.5, 1.7]
  look_at_m: [0.0, 0.0, 1.3]
  up: [0, 0, 1]
  focal_length_mm: 3.2
  f_number: 8

sensor:
  resolution_px: [640, 400]
  pixel_pitch_um: 3.45
  exposure_time_ms: 2
  cfa: RGGB
  ir_cut:
    tabulated: [[380, 0.0], [400, 0.9], [640, 0.92], [660, 0.5], [680, 0.05], [730, 0.0]]

materials:
  ground: {type: lambert, albedo: 0.18}
  white: {type: lambert, albedo: 0.6}
  grey: {type: lambert, albedo: 0.3}
  silver: {type: conductor, metal: Ag, roughness: 0.02}

objects:
  - {name: ground, shape: rectangle, size_m: [400, 400], material: ground}
  - {name: white_box, shape: box, size_m: [1, 1, 1], material: white, transform: {rotate_deg: [0, 0, 20], translate_m: [-1.4, 0.5, 0.5]}}
  - {name: grey_box, shape: box, size_m: [0.8, 0.8, 1.6], material: grey, transform: {rotate_deg: [0, 0, -15], translate_m: [1.5, 1.5, 0.8]}}
  - {name: silver_ball, shape: sphere, radius_m: 0.5, material: silver, transform: {translate_m: [0.2, -1.0, 0.5]}}

lights:
  - {name: sky, type: sky, sun_elevation_deg: 20, sun_azimuth_deg: -30, turbidity: 3, ground_albedo: 0.18}
