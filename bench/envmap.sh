#!/usr/bin/env bash
# What the environment map's importance sampling gains over uniform sampling, one run:
# bench/ball_scene.yaml (a Lambertian sphere on a floor, 640x480, 16 bands, direct light only,
# 2 threads) lit by an equirectangular map alone, a dim sky with a small sun patch 10^4 times
# brighter (6 x 6 of 512 x 256 texels, 23° above the horizon), its light samples drawn by the
# map or uniformly over the sphere. `camsim converge` measures each one's relative RMSE against
# one 256-spp importance-sampled reference at 1 to 16 spp (the frame's own standard error
# estimate would miss the sun a uniform sampler never found); printed: its convergence table,
# and the variance and efficiency ratios at 16 spp.
#   bench/envmap.sh        (after scripts/build; CAMSIM_EXE picks another binary)
set -euo pipefail
cd "$(dirname "$0")/.."
exe=${CAMSIM_EXE:-build/sim/camsim}
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
OPENCV_IO_ENABLE_OPENEXR=1 /usr/bin/python3 - "$work/sky.exr" <<'PY'
import sys
import cv2
import numpy as np
m = np.full((256, 512, 3), 0.2, np.float32)
m[60:66, 300:306] = 2000.0
assert cv2.imwrite(sys.argv[1], m)
PY
lights() { echo "lights=[{type: environment, radiance_W_per_sr_m2: 5, map: {file: $work/sky.exr, sampling: $1}}]"; }
echo "bench/envmap.sh: 640x480, 16 bands, direct light, 2 threads; a sky map with a sun patch; reference 256 spp (importance)"
"$exe" render bench/ball_scene.yaml --out "$work/ref" --threads 2 --set render.spp=256 --set render.max_bounces=0 \
  --set output.irradiance_exr=true --set "$(lights importance)" >/dev/null 2>&1
for s in importance uniform; do
  "$exe" converge bench/ball_scene.yaml --out "$work/$s" --threads 2 --max-spp 16 --reference "$work/ref/irradiance.exr" \
    --set render.max_bounces=0 --set "$(lights $s)" 2>&1 | tail -1 | sed "s/^camsim: /  $s: /; s/; wrote .*//"
  sed "s/^/    /" "$work/$s/convergence.csv"
done
/usr/bin/python3 - "$work/importance/convergence.csv" "$work/uniform/convergence.csv" <<'PY'
import csv, sys
last = [list(csv.DictReader(open(p)))[-1] for p in sys.argv[1:3]]
(i, u) = last
v = (float(u["relative_rmse"]) / float(i["relative_rmse"])) ** 2
t = float(u["wall_seconds"]) / float(i["wall_seconds"])
print(f"  at 16 spp, uniform / importance: variance {v:.0f}x, time {t:.2f}x, efficiency gain (variance x time) {v * t:.0f}x")
PY
