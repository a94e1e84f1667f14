#!/usr/bin/env bash
# Shadow rays in packets: two binaries' render stage on the same scenes, alternately, in one run
# (the render stage's seconds from metadata.json, 2 threads). Scenes: the default scene at
# 320x240 and 64 spp (16 bands, a rectangle, a point and an environment light, 3 bounces); the
# race scene at 64 spp (one band, one rectangle light); bench/make_forest_gltf.py's forest of
# 500 flattened trees (1.15 M triangles), 320x240, 16 spp, a sun and a sky.
#   bench/shadow_packets.sh BEFORE_EXE [AFTER_EXE] [RUNS]   (AFTER_EXE: build/sim/camsim; RUNS: 3)
# BEFORE_EXE is a build of the tree before the change, e.g.
#   git worktree add /tmp/before <commit> && cmake -S /tmp/before -B /tmp/before/build -G Ninja \
#     -DCMAKE_BUILD_TYPE=Release -DCAMSIM_BUILD_TESTS=OFF -DCAMSIM_BUILD_BENCH=OFF -DCAMSIM_WITH_PYTHON=OFF \
#     && ninja -C /tmp/before/build sim/camsim
set -euo pipefail
cd "$(dirname "$0")/.."
before=$(realpath "${1:?usage: bench/shadow_packets.sh BEFORE_EXE [AFTER_EXE] [RUNS]}")
after=$(realpath "${2:-build/sim/camsim}")
runs=${3:-3}
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
mkdir -p "$work/forest"
/usr/bin/python3 bench/make_forest_gltf.py "$work/forest" 500 --flatten >/dev/null
cat >"$work/forest/forest.yaml" <<YAML
render: {spp: 16, max_bounces: 2, bands: 16}
camera: {model: pinhole, position_m: [-17, -17, 1.7], look_at_m: [0, 0, 1.2], up: [0, 0, 1], focal_length_mm: 12}
sensor: {enabled: false, resolution_px: [320, 240], pixel_pitch_um: 10}
objects: [{gltf: forest.gltf, name: forest}]
lights:
  - {type: directional, direction: [0.4, 0.3, -0.6], illuminance_lux: 80000, angular_diameter_deg: 0.533}
  - {type: environment, radiance_W_per_sr_m2: 20}
YAML
off=(--set output.irradiance_exr=false --set output.preview_png=false --threads 2)
render_s() {  # exe scene-args...: the render stage's seconds
  local exe=$1
  shift
  rm -rf "$work/out"
  "$exe" render "$@" --out "$work/out" "${off[@]}" >/dev/null 2>&1
  /usr/bin/python3 -c "import json,sys; m=json.load(open(sys.argv[1])); print(next(s['seconds'] for s in m['stages'] if s['stage']=='render'))" "$work/out/metadata.json"
}
echo "bench/shadow_packets.sh: render stage (s), before and after alternately, $runs runs each, 2 threads"
for scene in default race forest; do
  case $scene in
    default) args=(--set 'sensor.resolution_px=[320,240]' --set sensor.pixel_pitch_um=6.9 --set render.spp=64) ;;
    race) args=(bench/race/race.yaml --set render.spp=64) ;;
    forest) args=("$work/forest/forest.yaml") ;;
  esac
  b=() a=()
  for ((r = 0; r < runs; ++r)); do
    b+=("$(render_s "$before" "${args[@]}")")
    a+=("$(render_s "$after" "${args[@]}")")
  done
  /usr/bin/python3 - "$scene" "${b[*]}" "${a[*]}" <<'PY'
import statistics, sys
b = [float(x) for x in sys.argv[2].split()]
a = [float(x) for x in sys.argv[3].split()]
mb, ma = statistics.median(b), statistics.median(a)
print(f"  {sys.argv[1]:8s} before {', '.join(f'{x:.3f}' for x in b)}   after {', '.join(f'{x:.3f}' for x in a)}"
      f"   after/before (medians) {ma / mb:.3f}")
PY
done
