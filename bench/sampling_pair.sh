# Sourced by the bench scripts that compare two ways of sampling one light: renders a 256-spp
# reference of bench/ball_scene.yaml (direct light, 2 threads) with the first way, runs `camsim
# converge` at 1 to 16 spp for each way against it, prints each table and the variance, time and
# efficiency ratios at 16 spp. Sourcing it sets $exe (CAMSIM_EXE, or build/sim/camsim) and $work
# (a directory removed on exit); the caller defines `lights WAY`, printing the --set value of the
# scene's lights.
#   sampling_pair FIRST SECOND
exe=${CAMSIM_EXE:-build/sim/camsim}
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
sampling_pair() {
  local first=$1 second=$2 s
  "$exe" render bench/ball_scene.yaml --out "$work/ref" --threads 2 --set render.spp=256 --set render.max_bounces=0 \
    --set output.irradiance_exr=true --set "$(lights "$first")" >/dev/null 2>&1
  for s in "$first" "$second"; do
    "$exe" converge bench/ball_scene.yaml --out "$work/$s" --threads 2 --max-spp 16 --reference "$work/ref/irradiance.exr" \
      --set render.max_bounces=0 --set "$(lights "$s")" 2>&1 | tail -1 | sed "s/^camsim: /  $s: /; s/; wrote .*//"
    sed "s/^/    /" "$work/$s/convergence.csv"
  done
  /usr/bin/python3 - "$work/$first/convergence.csv" "$work/$second/convergence.csv" "$first" "$second" <<'PY'
import csv, sys
(f, s) = [list(csv.DictReader(open(p)))[-1] for p in sys.argv[1:3]]
v = (float(s["relative_rmse"]) / float(f["relative_rmse"])) ** 2
t = float(s["wall_seconds"]) / float(f["wall_seconds"])
print(f"  at 16 spp, {sys.argv[4].replace('_', ' ')} / {sys.argv[3].replace('_', ' ')}: variance {v:.2f}x, time {t:.2f}x, "
      f"efficiency gain (variance x time) {v * t:.2f}x")
PY
}
