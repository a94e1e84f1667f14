# A small exposure × gain study of the default scene: 24 points, one render.
#   camsim sweep docs/sweep-example.yaml --out out/sweep --jobs 2
set:
  sensor.resolution_px: [320, 240]
  render.spp: 8
axes:
  - {key: sensor.exposure_time_ms, kind: logspace, from: 0.5, to: 32, count: 8}
  - {key: sensor.analogue_gain, values: [1, 4, 16]}
