#!/usr/bin/env bash
# What picking one light by its contribution (render.light_selection: contribution) gains over
# one sample of every light (all), one run: bench/many_lights.yaml (a floor with spheres and
# boxes, 640x480, 16 bands, one bounce, 2 threads) under small spherical lamps 3.5 m up, their
# powers 20 to 100 W, laid out as `hall:n`, an n × n grid over 10 × 10 m (every lamp lights the
# whole view about equally, and the objects shadow many of them: the hard case for picking one),
# or `street:n`, n lamps 4 m apart along a road 4n m long on alternate sides (a few lamps light
# each place). For each case `camsim converge` measures each mode's relative RMSE against one
# 512-spp reference (`contribution`: the cheaper; both are unbiased) at 1 to 16 spp; printed:
# the last rows and the variance, time and efficiency ratios at 16 spp.
#   bench/many_lights.sh [LAYOUT:n ...]   (default: hall:2 hall:3 hall:4 hall:8 street:16 street:64;
#                                          after scripts/build; CAMSIM_EXE picks another binary)
set -euo pipefail
cd "$(dirname "$0")/.."
exe=${CAMSIM_EXE:-build/sim/camsim}
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
lamps() {  # LAYOUT N: the lights' --set value (hall: an N x N grid over 10 x 10 m; street: N along x, 4 m apart)
  /usr/bin/python3 - "$1" "$2" <<'PY'
import sys
layout, n = sys.argv[1], int(sys.argv[2])
if layout == "hall":
    at = [(-5 + 10 * (i + 0.5) / n, -5 + 10 * (j + 0.5) / n) for i in range(n) for j in range(n)]
else:
    at = [(-2 * n + 2 + 4 * i, 4 if i % 2 else -4) for i in range(n)]
lamps = []
for k, (x, y) in enumerate(at):
    p = 20 + 80 * ((7 * k + 13 * (k // 5)) % 11) / 10
    lamps.append(f"{{type: sphere, radius_m: 0.05, position_m: [{x:.4f}, {y:.4f}, 3.5], power_W: {p:.1f}}}")
print("lights=[" + ", ".join(lamps) + "]")
PY
}
echo "bench/many_lights.sh: 640x480, 16 bands, one bounce, 2 threads; reference 512 spp (contribution); $(date -u +%F)"
cases=("$@")
[[ ${#cases[@]} -gt 0 ]] || cases=(hall:2 hall:3 hall:4 hall:8 street:16 street:64)
for c in "${cases[@]}"; do
  layout=${c%%:*} m=${c#*:}
  lights=$(lamps "$layout" "$m")
  "$exe" render bench/many_lights.yaml --out "$work/ref" --threads 2 --set render.spp=512 --set render.light_selection=contribution \
    --set output.irradiance_exr=true --set "$lights" >/dev/null 2>&1
  echo "$layout, $([[ $layout == hall ]] && echo $((m * m)) || echo "$m") lights:"
  for mode in all contribution; do
    "$exe" converge bench/many_lights.yaml --out "$work/$mode" --threads 2 --max-spp 16 --reference "$work/ref/irradiance.exr" \
      --set render.light_selection=$mode --set "$lights" 2>&1 | tail -1 | sed "s/^camsim: /  $mode: /; s/; wrote .*//"
    tail -1 "$work/$mode/convergence.csv" | sed "s/^/    spp,wall_seconds,rays,rmse,relative_rmse,est: /"
  done
  /usr/bin/python3 - "$work/all/convergence.csv" "$work/contribution/convergence.csv" <<'PY'
import csv, sys
(a, c) = [list(csv.DictReader(open(p)))[-1] for p in sys.argv[1:3]]
v = (float(c["relative_rmse"]) / float(a["relative_rmse"])) ** 2
t = float(c["wall_seconds"]) / float(a["wall_seconds"])
print(f"  at 16 spp, contribution / all: variance {v:.2f}x, time {t:.2f}x, efficiency gain (1 / (variance x time)) {1 / (v * t):.2f}x")
PY
done
