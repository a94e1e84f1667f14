# The scene of docs/frame-interface.md and tests/test_frame_interface.cpp: a small, dim camera
# for the frame interface. A 64×48 RGGB sensor (34.5 µm pixels, so the default 3.5 mm lens sees
# the whole grey wall) under a faint uniform sky: far from saturation at 1–10 ms, the mean DN
# rising 31.7 per millisecond.
#   build/examples/camsim_capture --config configs/examples/frame_interface.yaml --out frames
#   build/examples/camsim_simple_cam configs/examples/frame_interface.yaml
render: {spp: 2}
camera: {position_m: [0, -1.55, 0.55], look_at_m: [0, 0.1, 0.16], up: [0, 0, 1], focal_length_mm: 3.5, f_number: 2.8}
sensor: {resolution_px: [64, 48], pixel_pitch_um: 34.5, cfa: RGGB, black_level_DN: 64, exposure_time_ms: 2}
lights: [{type: environment, radiance_W_per_sr_m2: 0.01}]
objects: [{shape: rectangle, size_m: [3, 3], material: m, transform: {rotate_deg: [90, 0, 0], translate_m: [0, 1, 0]}}]
materials: {m: {type: lambert, albedo: 0.5}}
