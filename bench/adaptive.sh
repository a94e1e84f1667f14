#!/usr/bin/env bash
# Adaptive sampling (render.target_relative_error) against fixed spp on a scene of uneven noise
# (bench/adaptive_uneven.yaml: a floor lit by a small lamp beside a low wall, and beyond the
# wall, a sixth of the frame, the floor lit only by light that bounced; 320x240, 3 bands, 3
# bounces, 2 threads; the default sampler, Sobol points, for both). Arguments are passed on to
# every render: `bench/adaptive.sh --set 'camera.look_at_m=[0,0.3,0]'` puts half the frame behind
# the wall.
# Each setting renders twice with independent seeds; a pixel's relative error is measured as
# (a − b)/(√2·m), m its mean over every run here (so no reference's own noise enters, and both
# methods share one scale). target_relative_error promises each pixel a relative standard error
# about the target, so the figure of merit is the 95th percentile over the lit pixels of the
# local relative error: the RMS of that error over the 5x5 pixels around each (25 degrees of
# freedom, so the percentile is of the error's size, not of one draw's luck). Also printed:
# the 95th percentile of |error| itself (which favours fixed spp: equal errors put 5 % of all
# pixels past 1.96x the target, where a fixed spp leaves most pixels far below it), and the RMS
# of the relative error over the frame (on which an allocation to equal error can at best tie
# fixed spp: Σσᵢ²/nᵢ at Σnᵢ = N is the same for nᵢ ∝ σᵢ² as for nᵢ = N/P); the time is the one
# camsim reports for rendering. The fixed-spp time to each adaptive run's error comes from
# log-log interpolation between fixed runs.
#   bench/adaptive.sh [--set key=value ...]    (after scripts/build; CAMSIM_EXE picks another binary)
set -euo pipefail
cd "$(dirname "$0")/.."
exe=${CAMSIM_EXE:-build/sim/camsim}
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
extra=("$@")
runs=()
for spp in 16 32 64 128 256 512; do runs+=("fixed:$spp"); done
for t in 0.2 0.14 0.1; do runs+=("adaptive:$t"); done
for r in "${runs[@]}"; do
  kind=${r%%:*} v=${r#*:}
  for seed in 1 2; do
    if [ "$kind" = fixed ]; then set -- --set render.spp="$v"; else set -- --set render.target_relative_error="$v"; fi
    "$exe" render bench/adaptive_uneven.yaml --out "$work/$kind-$v-$seed" --threads 2 --set render.seed=$seed "$@" \
      ${extra[@]+"${extra[@]}"} >"$work/log" 2>&1 || { cat "$work/log"; exit 1; }
  done
done
/usr/bin/python3 - "$work" "${runs[@]}" <<'PY'
import json, math, sys
import numpy as np
import OpenImageIO as oiio
work, runs = sys.argv[1], sys.argv[2:]
def load(d):
    i = oiio.ImageInput.open(d + "/irradiance.exr"); names = list(i.spec().channelnames); a = i.read_image(format="float"); i.close()
    m = json.load(open(d + "/metadata.json"))
    E = sum(a[:, :, names.index(n)].astype(np.float64) for n in names if n.startswith("E."))
    t = next(st["seconds"] for st in m["stages"] if st["stage"] == "render")
    return E, t, m["sampling"].get("adaptive", {}).get("spp_mean")
res = {}
for r in runs:
    kind, v = r.split(":")
    res[r] = [load(f"{work}/{kind}-{v}-{s}") for s in (1, 2)]
m = np.mean([x[0] for r in runs for x in res[r]], axis=0)
lit = m > 0
rows = []
def local_rms(e2, w):
    # Σ over the 5x5 window of e² and of the lit pixels' count, by a padded box sum.
    def box(a):
        p = np.pad(a, 2)
        return sum(p[dy:dy + a.shape[0], dx:dx + a.shape[1]] for dy in range(5) for dx in range(5))
    return np.sqrt(box(e2) / np.maximum(box(w), 1))
print("  run               seconds   mean spp   p95 local err   p95 |rel err|   rms rel err")
for r in runs:
    (a, ta, sa), (b, tb, sb) = res[r]
    e = np.zeros_like(m)
    e[lit] = (a - b)[lit] / (math.sqrt(2.0) * m[lit])
    loc = local_rms(e * e, lit.astype(np.float64))[lit]
    el = e[lit]
    p95l, p95, rms, t = float(np.percentile(loc, 95)), float(np.percentile(np.abs(el), 95)), float(np.sqrt(np.mean(el * el))), (ta + tb) / 2
    spp = (sa + sb) / 2 if sa else float(r.split(":")[1])
    rows.append((r, t, p95l, p95, rms))
    print(f"  {r:16s} {t:8.2f} {spp:10.1f} {p95l:15.4f} {p95:15.4f} {rms:13.4f}")
fixed = [x for x in rows if x[0].startswith("fixed")]
def fixed_time(col, level):
    for a, b in zip(fixed, fixed[1:]):
        if a[col] >= level >= b[col]:
            f = (math.log(a[col]) - math.log(level)) / (math.log(a[col]) - math.log(b[col]))
            return math.exp(math.log(a[1]) + f * (math.log(b[1]) - math.log(a[1])))
    return float("nan")
print("  adaptive against the fixed spp of the same error (interpolated): time of adaptive / fixed")
for r, t, p95l, p95, rms in rows:
    if r.startswith("adaptive"):
        tl, tp, tr = fixed_time(2, p95l), fixed_time(3, p95), fixed_time(4, rms)
        print(f"  {r:16s} p95 local {p95l:.4f}: fixed {tl:6.2f} s -> {t / tl:5.2f}x;  p95 |err|: {t / tp:5.2f}x;  rms: {t / tr:5.2f}x")
PY
