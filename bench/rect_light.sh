#!/usr/bin/env bash
# What sampling a rectangle light by solid angle (Ureña et al. 2013) gains over sampling it by
# area, one run: bench/ball_scene.yaml (a Lambertian sphere on a floor, 640x480, 16 bands, direct
# light only, 2 threads) lit by one large softbox, 2 × 2 m and 0.3 m above the ball's top, so that
# the distance and the cosines vary widely over it. `camsim converge` measures each sampling's
# relative RMSE against one 256-spp solid-angle reference at 1 to 16 spp; printed: its
# convergence table, and the variance and efficiency ratios at 16 spp.
#   bench/rect_light.sh    (after scripts/build; CAMSIM_EXE picks another binary)
set -euo pipefail
cd "$(dirname "$0")/.."
exe=${CAMSIM_EXE:-build/sim/camsim}
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
lights() { echo "lights=[{type: rectangle, size_m: [2, 2], power_W: 300, sampling: $1, transform: {rotate_deg: [180, 0, 0], translate_m: [0, 0, 0.9]}}]"; }
echo "bench/rect_light.sh: 640x480, 16 bands, direct light, 2 threads; a 2 x 2 m softbox 0.9 m above the floor; reference 256 spp (solid angle)"
"$exe" render bench/ball_scene.yaml --out "$work/ref" --threads 2 --set render.spp=256 --set render.max_bounces=0 \
  --set output.irradiance_exr=true --set "$(lights solid_angle)" >/dev/null 2>&1
for s in solid_angle area; do
  "$exe" converge bench/ball_scene.yaml --out "$work/$s" --threads 2 --max-spp 16 --reference "$work/ref/irradiance.exr" \
    --set render.max_bounces=0 --set "$(lights $s)" 2>&1 | tail -1 | sed "s/^camsim: /  $s: /; s/; wrote .*//"
  sed "s/^/    /" "$work/$s/convergence.csv"
done
/usr/bin/python3 - "$work/solid_angle/convergence.csv" "$work/area/convergence.csv" <<'PY'
import csv, sys
(s, a) = [list(csv.DictReader(open(p)))[-1] for p in sys.argv[1:3]]
v = (float(a["relative_rmse"]) / float(s["relative_rmse"])) ** 2
t = float(a["wall_seconds"]) / float(s["wall_seconds"])
print(f"  at 16 spp, area / solid angle: variance {v:.2f}x, time {t:.2f}x, efficiency gain (variance x time) {v * t:.2f}x")
PY
