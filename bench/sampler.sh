#!/usr/bin/env bash
# What Owen-scrambled Sobol points gain over pixel, lens and time strata with independent draws
# beyond, in one run: the built-in default scene (640x480, 16 bands, 3 bounces, 2 threads).
# `camsim converge` measures each sampler's relative RMSE against its own 512-spp reference
# (rendered with an independent seed, its estimated noise removed) at 1 to 128 spp. Printed:
# both convergence tables, the time each takes to reach 10, 5, 2 and 1 % (log-log interpolation
# between measured points, the fitted line beyond them) and the ratio, and at 128 spp the
# variance, time and efficiency ratios and the estimated over the measured error.
#   bench/sampler.sh    (after scripts/build; CAMSIM_EXE picks another binary)
set -euo pipefail
cd "$(dirname "$0")/.."
exe=${CAMSIM_EXE:-build/sim/camsim}
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
echo "bench/sampler.sh: default scene, 640x480, 16 bands, 3 bounces, 2 threads; each sampler against its own 512-spp reference"
for s in sobol stratified; do
  "$exe" converge --out "$work/$s" --threads 2 --max-spp 128 --set render.sampler=$s 2>&1 | tail -1 |
    sed "s/^camsim: /  $s: /; s/; wrote .*//"
  sed "s/^/    /" "$work/$s/convergence.csv"
done
/usr/bin/python3 - "$work/sobol/convergence.csv" "$work/stratified/convergence.csv" <<'PY'
import csv, math, sys
rows = [[r for r in csv.DictReader(open(p))] for p in sys.argv[1:3]]
def fit(rs):
    pts = [(math.log(float(r["wall_seconds"])), math.log(float(r["relative_rmse"]))) for r in rs if int(r["spp"]) >= 4]
    n = len(pts); mx = sum(p[0] for p in pts) / n; my = sum(p[1] for p in pts) / n
    b = sum((x - mx) * (y - my) for x, y in pts) / sum((x - mx) ** 2 for x, _ in pts)
    return b, my - b * mx
def time_to(rs, level):
    for a, b in zip(rs, rs[1:]):
        ea, eb = float(a["relative_rmse"]), float(b["relative_rmse"])
        if ea >= level >= eb and ea > eb:
            ta, tb = math.log(float(a["wall_seconds"])), math.log(float(b["wall_seconds"]))
            f = (math.log(ea) - math.log(level)) / (math.log(ea) - math.log(eb))
            return math.exp(ta + f * (tb - ta)), "measured"
    b, c = fit(rs)
    return math.exp((math.log(level) - c) / b), "fit"
print("  time to a relative RMSE (s): sobol, stratified, stratified / sobol")
for level in (0.10, 0.05, 0.02, 0.01):
    (ts, ks), (tt, kt) = time_to(rows[0], level), time_to(rows[1], level)
    print(f"    {level * 100:4.0f} %: {ts:8.2f} ({ks}) {tt:8.2f} ({kt})  {tt / ts:5.2f}x")
s, t = rows[0][-1], rows[1][-1]
v = (float(t["relative_rmse"]) / float(s["relative_rmse"])) ** 2
tm = float(s["wall_seconds"]) / float(t["wall_seconds"])
print(f"  at {s['spp']} spp, stratified / sobol: variance {v:.2f}x; sobol / stratified time {tm:.3f}x; efficiency gain {v / tm:.2f}x")
for name, r in (("sobol", s), ("stratified", t)):
    print(f"  {name}: estimated standard error / measured RMSE at {r['spp']} spp: "
          f"{float(r['estimated_std_error_W_per_m2']) / float(r['rmse_W_per_m2']):.3f}")
PY
