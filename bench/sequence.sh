#!/usr/bin/env bash
# Sequences against still frames, one run: configs/examples/sequence.yaml at 640x480 and SPP
# samples per pixel (default 4), rendered
#   still   - one frame of the same scene without the sequence (camera at its first pose, ball at rest)
#   camera  - FRAMES frames (default 100), the camera moving, nothing else
#   full    - FRAMES frames, the camera and the ball moving (the example as it is)
#   camera1, full1 - the first frame of each alone (the still frame's view)
#   blur0   - the full sequence's first frame with motion_blur off (every row at its mid-exposure)
# and prints the time per frame (wall, and the render stage alone) and the render's cost per
# sample. Outputs are raw.png and preview.png only (no irradiance.exr), so the time is the
# render's and the sensor's.
#   bench/sequence.sh [FRAMES] [SPP]        (after scripts/build; CAMSIM_EXE picks another binary)
set -euo pipefail
cd "$(dirname "$0")/.."
exe=${CAMSIM_EXE:-build/sim/camsim}
frames=${1:-100}
spp=${2:-4}
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
cfg=configs/examples/sequence.yaml
common=(--set render.spp="$spp" --set output.irradiance_exr=false --threads 2)
# The still scene: the example without its sequence and motions.
python3 - "$cfg" "$work/still.yaml" <<'PY'
import re, sys
s = open(sys.argv[1]).read()
s = s.replace("sequence: {frames: 30, fps: 30, motion_blur: true}\n", "")
s = re.sub(r"  motion:\n    - \{t_s: 0.0, position_m[^\n]*\n    - [^\n]*\n", "", s)
s = re.sub(r"    motion:\n      - \{t_s: 0.0, translate_m: \[-0.3, 0.0, 0.06\]\}\n      - [^\n]*\n",
           "    transform: {translate_m: [-0.3, 0.0, 0.06]}\n", s)
assert "motion" not in s.split("objects:")[1] and "\nsequence:" not in s
open(sys.argv[2], "w").write(s)
PY
# The camera-only sequence: the ball's motion taken out.
python3 - "$cfg" "$work/camera.yaml" <<'PY'
import re, sys
s = open(sys.argv[1]).read()
s = re.sub(r"    motion:\n      - \{t_s: 0.0, translate_m: \[-0.3, 0.0, 0.06\]\}\n      - [^\n]*\n",
           "    transform: {translate_m: [-0.3, 0.0, 0.06]}\n", s)
open(sys.argv[2], "w").write(s)
PY
run() {  # name, config, extra args...
  local name=$1 conf=$2
  shift 2
  local t0 t1
  t0=$(date +%s.%N)
  "$exe" render "$conf" --out "$work/$name" "${common[@]}" "$@" >/dev/null 2>&1
  t1=$(date +%s.%N)
  python3 - "$work/$name" "$name" "$t0" "$t1" <<'PY'
import json, os, sys
d, name, t0, t1 = sys.argv[1], sys.argv[2], float(sys.argv[3]), float(sys.argv[4])
top = json.load(open(os.path.join(d, "metadata.json")))
metas = [top] if "sequence" not in top else [json.load(open(os.path.join(d, f["folder"], "metadata.json"))) for f in top["sequence"]["frames"]]
render = sum(s["seconds"] for m in metas for s in m["stages"] if s["stage"] == "render")
samples = sum(m["sampling"]["spp"] * m["intrinsics"]["width"] * m["intrinsics"]["height"] for m in metas)
n = len(metas)
print(f"{name:8s} frames {n:4d}  wall {t1 - t0:8.2f} s  per frame {(t1 - t0) / n:6.3f} s  render per frame {render / n:6.3f} s  "
      f"render ns/sample {1e9 * render / samples:7.1f}")
PY
}
echo "configs/examples/sequence.yaml, 640x480, $spp spp, 2 threads, outputs raw.png + preview.png"
run still "$work/still.yaml"
run camera "$work/camera.yaml" --set sequence.frames="$frames"
run full "$cfg" --set sequence.frames="$frames"
run camera1 "$work/camera.yaml" --set sequence.frames=1
run full1 "$cfg" --set sequence.frames=1
run blur0 "$cfg" --set sequence.frames=1 --set sequence.motion_blur=false
