axes:
  - {key: sensor.analogue_gain, kind: logspace, from: 1, to: 1024, count: 11}
  - {kind: zip, keys: [sensor.exposure_time_ms, render.spp], values: [[1, 2], [3, 4]]}
