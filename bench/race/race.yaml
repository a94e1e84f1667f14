# The race against Blender Cycles (bench/race.sh): a Lambertian floor and three Lambertian spheres
# under one square area light, seen through a 50 mm lens at f/2.8 (Cycles' convention: a stop of
# diameter f/N) focused on the middle sphere, so that the near and far spheres are out of focus.
# bench/race/race_cycles.py builds the same scene in Blender. World frame: z up, metres; nothing
# beyond the floor (a black world). Grey spectra: `bands: auto` renders one band.
render: {spp: 16, max_bounces: 4, seed: 1}
camera:
  model: thin_lens
  position_m: [0, -3.2, 0.9]
  look_at_m: [0, 0, 0.35]
  up: [0, 0, 1]
  focal_length_mm: 50
  aperture_diameter_mm: 17.857142857142858   # 50 mm / 2.8
  focus_distance_m: 3.2469
  transmittance: 1
sensor:
  enabled: false
  resolution_px: [320, 240]
  pixel_pitch_um: 114.26       # Blender's 36 mm / 320 px × v/f (v: the image distance at the focus)
output: {irradiance_exr: true, preview_png: false}
materials:
  floor: {type: lambert, albedo: 0.5}
  near: {type: lambert, albedo: 0.8}
  middle: {type: lambert, albedo: 0.6}
  far: {type: lambert, albedo: 0.3}
objects:
  - {shape: rectangle, size_m: [8, 8], material: floor}
  - {shape: sphere, radius_m: 0.3, material: near, transform: {translate_m: [-0.75, -1.0, 0.3]}}
  - {shape: sphere, radius_m: 0.35, material: middle, transform: {translate_m: [0, 0, 0.35]}}
  - {shape: sphere, radius_m: 0.3, material: far, transform: {translate_m: [0.8, 1.3, 0.3]}}
lights:
  - {type: rectangle, size_m: [0.5, 0.5], power_W: 150, transform: {rotate_deg: [180, 0, 0], translate_m: [0.6, -0.6, 2.0]}}
