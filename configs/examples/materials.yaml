# Physically based materials on a test bench: a gold ball (Johnson & Christy's n, k), a clear
# N-BK7 glass ball (Sellmeier dispersion), brushed aluminium (anisotropic GGX), a red plastic
# (a smooth coating over Lambert) and a painted glTF-style ball (metallic-roughness), on a
# checkered floor under a softbox and a dim sky. Every key is documented in docs/config.md
# (`materials`).
#   camsim render configs/examples/materials.yaml --out materials

render: {spp: 64, seed: 1}

camera:
  position_m: [0.0, -1.3, 0.42]
  look_at_m: [0.0, 0.05, 0.1]
  up: [0, 0, 1]
  focal_length_mm: 4.5

sensor:
  resolution_px: [640, 480]
  pixel_pitch_um: 3.45
  exposure_time_ms: 8
  cfa: RGGB
  ir_cut:
    tabulated: [[380, 0.0], [400, 0.9], [640, 0.92], [660, 0.5], [680, 0.05], [730, 0.0]]

materials:
  floor:
    type: lambert
    albedo: {checker: {a: 0.7, b: 0.08, square_size_m: 0.1}}
  backdrop: {type: lambert, albedo: 0.5}
  gold: {type: conductor, metal: Au, roughness: 0.15}
  glass: {type: dielectric, ior: N-BK7}
  brushed: {type: conductor, metal: Al, roughness: [0.1, 0.45]}
  red_plastic:
    type: plastic
    ior: 1.5
    roughness: 0.05
    albedo:
      tabulated: [[380, 0.05], [560, 0.06], [600, 0.45], [650, 0.65], [730, 0.7]]
  paint: {type: metallic_roughness, base_color: 0.25, metallic: 0.0, roughness: 0.35}

objects:
  - {name: floor, shape: rectangle, size_m: [4, 4], material: floor}
  - {name: backdrop, shape: rectangle, size_m: [4, 2], material: backdrop,
     transform: {rotate_deg: [90, 0, 0], translate_m: [0, 0.7, 1.0]}}
  - {name: gold_ball, shape: sphere, radius_m: 0.09, material: gold, transform: {translate_m: [-0.3, 0.1, 0.09]}}
  - {name: glass_ball, shape: sphere, radius_m: 0.09, material: glass, transform: {translate_m: [-0.05, -0.12, 0.09]}}
  - {name: brushed_ball, shape: sphere, radius_m: 0.09, material: brushed, transform: {translate_m: [0.2, 0.12, 0.09]}}
  - {name: plastic_box, shape: box, size_m: [0.12, 0.12, 0.12], material: red_plastic,
     transform: {rotate_deg: [0, 0, 30], translate_m: [0.3, -0.3, 0.06]}}
  - {name: paint_ball, shape: sphere, radius_m: 0.06, material: paint, transform: {translate_m: [0.05, 0.3, 0.06]}}

lights:
  - name: softbox
    type: rectangle
    size_m: [0.6, 0.6]
    power_W: 30
    spectrum: {cie: D65}
    transform: {rotate_deg: [200, 0, 0], translate_m: [0.2, -0.6, 1.4]}
  - {name: sky, type: environment, radiance_W_per_sr_m2: 0.15}
