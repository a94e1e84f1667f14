#!/usr/bin/env bash
# A textured glTF scene's cost, one run: bench/make_forest_gltf.py's forest (a 40 m ground quad
# with a 2048^2 base colour and a 1024^2 normal map repeating across it, N trees of 2304
# triangles with a 512^2 bark texture), its trees instanced (one mesh, N nodes) or flattened (N
# copies), under a sun and a sky, 640x480, 16 bands, 16 spp, max_bounces 2, 2 threads. Prints the
# config stage (reading the glTF), the scene build (decoding textures, mip-maps, the BVH), the
# render and its ns/sample, the peak resident memory, and the render with texture_filter point
# (the footprint filter's cost).
#   bench/gltf.sh [N]        (after scripts/build; CAMSIM_EXE picks another binary)
set -euo pipefail
cd "$(dirname "$0")/.."
exe=$(realpath "${CAMSIM_EXE:-build/sim/camsim}")
n=${1:-2500}
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
cat >"$work/forest.yaml" <<YAML
render: {spp: 16, max_bounces: 2, bands: 16}
camera: {model: pinhole, position_m: [-17, -17, 1.7], look_at_m: [0, 0, 1.2], up: [0, 0, 1], focal_length_mm: 12}
sensor: {enabled: false, resolution_px: [640, 480], pixel_pitch_um: 5}
objects: [{gltf: forest.gltf, name: forest}]
lights:
  - {type: directional, direction: [0.4, 0.3, -0.6], illuminance_lux: 80000, angular_diameter_deg: 0.533}
  - {type: environment, radiance_W_per_sr_m2: 20}
YAML
echo "bench/gltf.sh: $n trees, 640x480, 16 spp, 16 bands, max_bounces 2, 2 threads"
for mode in instanced flattened; do
  rm -rf "$work/scene" && mkdir -p "$work/scene"
  /usr/bin/python3 bench/make_forest_gltf.py "$work/scene" "$n" $([ $mode = flattened ] && echo --flatten) | sed "s/^/  $mode: /"
  cp "$work/forest.yaml" "$work/scene/"
  for filter in footprint point; do
    [ $mode = flattened ] && [ $filter = point ] && continue
    /usr/bin/time -f "%M" -o "$work/rss" "$exe" render "$work/scene/forest.yaml" --out "$work/out_${mode}_$filter" --threads 2 \
      --set "render.texture_filter=$filter" >/dev/null 2>&1
    /usr/bin/python3 - "$work/out_${mode}_$filter/metadata.json" "$mode, texture_filter $filter" "$(cat "$work/rss")" <<'PY'
import json, sys
m = json.load(open(sys.argv[1]))
st = {s["stage"]: s["seconds"] for s in m["stages"]}
n = m["sampling"]["spp"] * m["intrinsics"]["width"] * m["intrinsics"]["height"]
imp = m["resolved_config"]["objects"][0]["imported"]
print(f"  {sys.argv[2]:34s} glTF read {st['config']:5.2f} s  scene build {st['scene_build']:5.2f} s  "
      f"render {st['render']:6.2f} s ({1e9 * st['render'] / n:6.1f} ns/sample)  peak RSS {int(sys.argv[3]) / 1024:6.0f} MiB  "
      f"[{imp['shapes']} shapes, {imp['meshes']} meshes, {imp['triangles']} triangles stored]")
PY
  done
done
