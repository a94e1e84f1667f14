# The scene bench/materials.sh and bench/media.sh price things on: a Lambertian sphere filling
# most of a 640x480 view on a Lambertian floor, under a square area light and a dim sky, 16 bands
# for all (so that only the thing measured differs); no sensor, no outputs but metadata. The
# scripts set render.spp (and their own variations) with --set.
render: {spp: 16, bands: 16, seed: 1}
camera: {model: pinhole, position_m: [0, -1.2, 0.45], look_at_m: [0, 0, 0.3], up: [0, 0, 1], focal_length_mm: 6}
sensor: {enabled: false, resolution_px: [640, 480], pixel_pitch_um: 6}
output: {irradiance_exr: false, preview_png: false}
materials:
  floor: {type: lambert, albedo: 0.4}
  ball: {type: lambert, albedo: 0.7}
objects:
  - {shape: rectangle, size_m: [6, 6], material: floor}
  - {shape: sphere, radius_m: 0.3, material: ball, transform: {translate_m: [0, 0, 0.3]}}
lights:
  - {type: rectangle, size_m: [0.6, 0.6], power_W: 300, transform: {rotate_deg: [180, 0, 0], translate_m: [0.4, -0.4, 1.6]}}
  - {type: environment, radiance_W_per_sr_m2: 0.5}
