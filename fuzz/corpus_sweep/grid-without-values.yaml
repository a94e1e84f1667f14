axes:
  - {key:  1024, count: 11}
  - {kind: zip, keys: [sp2ensor.ex: 0.5, to: posure_time_ms, render.spp], values: [[1, 2], [3, 4]]}
