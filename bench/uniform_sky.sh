#!/usr/bin/env bash
# What drawing a uniform environment's light samples by the receiver's cosine gains over drawing
# them uniformly over the sphere, one run. (1) bench/ball_scene.yaml (a Lambertian sphere on a
# floor, 640x480, 16 bands, direct light only, 2 threads) lit by a uniform sky alone: `camsim
# converge` measures each sampling's relative RMSE against one 256-spp cosine-sampled reference
# at 1 to 16 spp; printed: the convergence tables and the variance and efficiency ratios at 16
# spp. (2) The built-in default scene (its sky and its lamps, 3 bounces) at 64 spp: the frame's
# mean relative standard error and the render stage's time under each.
#   bench/uniform_sky.sh   (after scripts/build; CAMSIM_EXE picks another binary)
set -euo pipefail
cd "$(dirname "$0")/.."
. bench/sampling_pair.sh  # sets exe (CAMSIM_EXE or build/sim/camsim) and a work directory
lights() { echo "lights=[{type: environment, radiance_W_per_sr_m2: 5, sampling: $1}]"; }
echo "bench/uniform_sky.sh: (1) 640x480, 16 bands, direct light, 2 threads; a uniform sky; reference 256 spp (cosine)"
sampling_pair cosine uniform
echo "bench/uniform_sky.sh: (2) the default scene, 64 spp, 2 threads"
for s in cosine uniform; do
  "$exe" render --out "$work/d_$s" --threads 2 --set render.spp=64 --set "lights.2.sampling=$s" >/dev/null 2>&1  # lights.2: the sky
done
/usr/bin/python3 - "$work/d_cosine/metadata.json" "$work/d_uniform/metadata.json" <<'PY'
import json, sys
m = [json.load(open(p)) for p in sys.argv[1:3]]
e = [x["error"]["mean_relative_std_error"] for x in m]
t = [[s["seconds"] for s in x["stages"] if s["stage"] == "render"][0] for x in m]
print(f"  cosine: mean relative standard error {e[0]:.5f}, render {t[0]:.2f} s; uniform: {e[1]:.5f}, {t[1]:.2f} s")
print(f"  uniform / cosine: variance {(e[1] / e[0]) ** 2:.2f}x, time {t[1] / t[0]:.2f}x, efficiency gain {(e[1] / e[0]) ** 2 * t[1] / t[0]:.2f}x")
PY
