#!/usr/bin/env bash
# The cost per sample of participating media against none, one run: the scene of
# bench/materials.sh (a Lambertian sphere on a floor under a square area light and a dim sky,
# 640x480, 16 bands, max_bounces 3, SPP samples per pixel, default 16, 2 threads), its air
# filled with fog in a box (material none) around the camera and the scene, or fog filling the
# scene, at several visibilities. Prints render ns/sample, its ratio to no medium, rays per
# sample and the frame's mean relative standard error (what the time buys).
#   bench/media.sh [SPP]        (after scripts/build; CAMSIM_EXE picks another binary)
set -euo pipefail
cd "$(dirname "$0")/.."
exe=${CAMSIM_EXE:-build/sim/camsim}
spp=${1:-16}
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
cat > "$work/scene.yaml" <<YAML
render: {spp: $spp, bands: 16, seed: 1, max_bounces: 3}
camera: {model: pinhole, position_m: [0, -1.2, 0.45], look_at_m: [0, 0, 0.3], up: [0, 0, 1], focal_length_mm: 6}
sensor: {enabled: false, resolution_px: [640, 480], pixel_pitch_um: 6}
output: {irradiance_exr: false, preview_png: false}
materials:
  floor: {type: lambert, albedo: 0.4}
  ball: {type: lambert, albedo: 0.7}
objects:
  - {shape: rectangle, size_m: [6, 6], material: floor}
  - {shape: sphere, radius_m: 0.3, material: ball, transform: {translate_m: [0, 0, 0.3]}}
lights:
  - {type: rectangle, size_m: [0.6, 0.6], power_W: 300, transform: {rotate_deg: [180, 0, 0], translate_m: [0.4, -0.4, 1.6]}}
  - {type: environment, radiance_W_per_sr_m2: 0.5}
YAML
box='{shape: box, size_m: [6, 6, 3], material: none, interior_medium: fog, transform: {translate_m: [0, 0, 1.49]}}'
run() {  # name, then --set arguments
  local name=$1
  shift
  "$exe" render "$work/scene.yaml" --out "$work/$name" --threads 2 "$@" >/dev/null 2>&1
  python3 - "$work/$name/metadata.json" "$name" "$work/ref.txt" <<'PY'
import json, os, sys
m = json.load(open(sys.argv[1]))
render = sum(s["seconds"] for s in m["stages"] if s["stage"] == "render")
n = m["sampling"]["spp"] * m["intrinsics"]["width"] * m["intrinsics"]["height"]
ns = 1e9 * render / n
if not os.path.exists(sys.argv[3]):
    open(sys.argv[3], "w").write(str(ns))
ref = float(open(sys.argv[3]).read())
rays = m["rays"]["total"] / n
err = m["error"]["mean_relative_std_error"]
print(f"{sys.argv[2]:28s} render {render:6.2f} s  {ns:7.1f} ns/sample  {ns / ref:5.2f}x none  {rays:5.2f} rays/sample  error {err:.4f}")
PY
}
echo "bench/media.sh: 640x480, $spp spp, 16 bands, max_bounces 3, 2 threads; the air varies"
run none
for v in 1000 50 10; do
  run "fog_box_visibility_${v}m" --set "media={fog: {visibility_m: $v, albedo: 0.95, g: 0.7}}" --set "objects=[{shape: rectangle, size_m: [6, 6], material: floor}, {shape: sphere, radius_m: 0.3, material: ball, transform: {translate_m: [0, 0, 0.3]}}, $box]"
done
run fog_fills_scene_50m --set "media={fog: {visibility_m: 50, albedo: 0.95, g: 0.7, fills_scene: true}}"
run absorber_box_sigma_0.1 --set "media={fog: {sigma_a_per_m: 0.1}}" --set "objects=[{shape: rectangle, size_m: [6, 6], material: floor}, {shape: sphere, radius_m: 0.3, material: ball, transform: {translate_m: [0, 0, 0.3]}}, $box]"
