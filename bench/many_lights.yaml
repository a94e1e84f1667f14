# Many lamps, for bench/many_lights.sh: a Lambertian floor 400 m along x and 12 m across, a few
# spheres and boxes on it, seen from 7 m away, under small spherical lamps 3.5 m up and out of
# the camera's view (the script sets `lights`: a hall's grid or a street's row); direct light and
# one bounce, 16 bands, no sensor, no outputs but metadata.
render: {spp: 16, bands: 16, seed: 1, max_bounces: 1}
camera: {model: pinhole, position_m: [0, -7, 1.8], look_at_m: [0, 0, 0], up: [0, 0, 1], focal_length_mm: 4}
sensor: {enabled: false, resolution_px: [640, 480], pixel_pitch_um: 6}
output: {irradiance_exr: false, preview_png: false}
materials:
  floor: {type: lambert, albedo: 0.4}
  grey: {type: lambert, albedo: 0.7}
objects:
  - {shape: rectangle, size_m: [400, 12], material: floor}
  - {shape: sphere, radius_m: 0.5, material: grey, transform: {translate_m: [-1.5, 0, 0.5]}}
  - {shape: sphere, radius_m: 0.4, material: grey, transform: {translate_m: [2, 1.5, 0.4]}}
  - {shape: box, size_m: [0.8, 0.8, 1.2], material: grey, transform: {rotate_deg: [0, 0, 30], translate_m: [0.5, -1.5, 0.6]}}
  - {shape: box, size_m: [1.5, 0.6, 0.6], material: grey, transform: {translate_m: [-2.5, 2.5, 0.3]}}
lights:
  - {type: sphere, radius_m: 0.05, position_m: [0, 0, 2.5], power_W: 50}
