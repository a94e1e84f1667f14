#!/usr/bin/env bash
# The race against Blender 3.4 Cycles: the time each engine needs to reach 10, 5, 2 and 1 %
# relative RMSE of luminance on the same scene (bench/race/race.yaml, and bench/race/race_cycles.py
# for Blender), each against its own pair of high-spp references with the reference noise removed,
# one thread each. camsim runs on CPU 0 and Cycles on CPU 1 at the same time (taskset; the two
# cores are the same kind), each engine's renders one after another. Times: camsim's config,
# scene build and render stages (metadata.json; not the EXR write), Cycles' bpy.ops.render.render
# (sync, BVH and sampling; not Blender's start-up nor the save). Prints the convergence tables,
# the times to each level with camsim / Cycles, and the physics check (bench/race/race_error.py).
#   bench/race.sh    (after scripts/build; needs Debian's blender and python3-openimageio,
#                     python3-scipy: apt-get install blender python3-openimageio python3-scipy)
# Environment: RACE_WIDTH (640), RACE_HEIGHT (480), RACE_REF_SPP (1024), RACE_MAX_SPP (512),
# RACE_KEEP (a directory to keep the renders in), CAMSIM_EXE (build/sim/camsim).
set -euo pipefail
cd "$(dirname "$0")/.."
exe=${CAMSIM_EXE:-build/sim/camsim}
w=${RACE_WIDTH:-640} h=${RACE_HEIGHT:-480} ref=${RACE_REF_SPP:-1024} max=${RACE_MAX_SPP:-512}
for tool in blender /usr/bin/python3; do
  command -v "$tool" >/dev/null || { echo "bench/race.sh: $tool not found (apt-get install blender python3-openimageio python3-scipy)" >&2; exit 2; }
done
/usr/bin/python3 -c "import OpenImageIO, scipy" 2>/dev/null || { echo "bench/race.sh: /usr/bin/python3 lacks OpenImageIO or scipy (apt-get install python3-openimageio python3-scipy)" >&2; exit 2; }
if [[ -n ${RACE_KEEP:-} ]]; then work=$RACE_KEEP; mkdir -p "$work"; else work=$(mktemp -d); trap 'rm -rf "$work"' EXIT; fi
# race.yaml's pitch is for 320 px across: Blender's 36 mm / 320 × v/f.
pitch=$(/usr/bin/python3 -c "print(114.26 * 320 / $w)")
spps=(); for ((s = 1; s <= max; s *= 2)); do spps+=("$s"); done
echo "bench/race.sh: ${w}x${h}, 1 thread each, references 2 x $ref spp, renders 1 to $max spp; $(date -u +%F)"

camsim_one() {  # NAME SPP SEED
  taskset -c 0 "$exe" render bench/race/race.yaml --out "$work/camsim_$1" --threads 1 --set render.spp="$2" \
    --set render.seed="$3" --set "sensor.resolution_px=[$w, $h]" --set sensor.pixel_pitch_um="$pitch" >/dev/null 2>&1
  /usr/bin/python3 -c "import json,sys; m=json.load(open(sys.argv[1])); print(sum(s['seconds'] for s in m['stages'] if s['stage'] in ('config','scene_build','render')))" \
    "$work/camsim_$1/metadata.json"
}
cycles_one() {  # NAME SPP SEED
  taskset -c 1 blender -b --factory-startup -t 1 -P bench/race/race_cycles.py -- "$2" "$3" "$work/cycles_$1.npy" "$w" "$h" 2>&1 |
    sed -n 's/^cycles_render_seconds //p'
}
series() {  # ENGINE
  local s t
  "$1_one" ref_a "$ref" 1001 >/dev/null
  "$1_one" ref_b "$ref" 1002 >/dev/null
  for s in "${spps[@]}"; do t=$("$1_one" "$s" "$s" 1); echo "$1,$s,$t"; done > "$work/times_$1.csv"
}
series camsim & pid=$!
series cycles
wait "$pid"
{ echo engine,spp,seconds; cat "$work/times_camsim.csv" "$work/times_cycles.csv"; } > "$work/times.csv"
/usr/bin/python3 bench/race/race_error.py "$work"
