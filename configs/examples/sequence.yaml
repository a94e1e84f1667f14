# A sequence: a camera gliding past the test bench while a ball rolls across it, seen by a
# rolling-shutter Bayer sensor at 30 fps. Every key is documented in docs/config.md (`sequence`).
#   camsim render configs/examples/sequence.yaml --out seq
# writes seq/frames/000000/ ... seq/frames/000029/, seq/trajectory.txt (TUM) and seq/metadata.json.

render: {spp: 16, seed: 1}

sequence: {frames: 30, fps: 30, motion_blur: true}

camera:
  position_m: [-0.15, -1.55, 0.55]
  look_at_m: [0.0, 0.1, 0.16]
  up: [0, 0, 1]
  focal_length_mm: 3.5
  motion:
    - {t_s: 0.0, position_m: [-0.15, -1.55, 0.55], look_at_m: [0.0, 0.1, 0.16]}
    - {t_s: 1.0, position_m: [0.15, -1.45, 0.5], look_at_m: [0.05, 0.1, 0.16]}

sensor:
  resolution_px: [640, 480]
  pixel_pitch_um: 3.45
  exposure_time_ms: 4
  cfa: RGGB
  full_well_e: 10500
  system_gain_DN_per_e: 0.39
  black_level_DN: 64
  read_noise_e: 2.3
  readout: {shutter: rolling, line_time_us: 30}   # 14.4 ms to read 480 rows

materials:
  floor: {type: lambert, albedo: 0.35}
  target: {type: lambert, albedo: {checker: {a: 0.85, b: 0.04, square_size_m: 0.04}}}
  white: {type: lambert, albedo: 0.8}

objects:
  - {name: floor, shape: rectangle, size_m: [4.0, 4.0], material: floor}
  - name: checkerboard
    shape: rectangle
    size_m: [0.36, 0.28]
    material: target
    transform: {rotate_deg: [90, 0, 0], translate_m: [0.0, 0.42, 0.145]}
  - name: ball                         # rolls 0.6 m in 1 s: 2 m/s would blur; this is 0.6 m/s
    shape: sphere
    radius_m: 0.06
    material: white
    motion:
      - {t_s: 0.0, translate_m: [-0.3, 0.0, 0.06]}
      - {t_s: 1.0, translate_m: [0.3, 0.0, 0.06], rotate_deg: [0, 573, 0]}

lights:
  - {name: softbox, type: rectangle, size_m: [0.6, 0.6], power_W: 40, spectrum: {cie: D65},
     transform: {rotate_deg: [180, 0, 0], translate_m: [0.0, -0.2, 1.6]}}
  - {name: sky, type: environment, radiance_W_per_sr_m2: 0.2, spectrum: {cie: D65}}
