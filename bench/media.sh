#!/usr/bin/env bash
# The cost per sample of participating media against none, one run: bench/ball_scene.yaml
# (a Lambertian sphere on a floor under a square area light and a dim sky,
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
box='{shape: box, size_m: [6, 6, 3], material: none, interior_medium: fog, transform: {translate_m: [0, 0, 1.49]}}'
run() {  # name, then --set arguments
  local name=$1
  shift
  "$exe" render bench/ball_scene.yaml --out "$work/$name" --threads 2 --set "render.spp=$spp" --set render.max_bounces=3 "$@" \
    >/dev/null 2>&1
  python3 bench/per_sample.py "$work/$name/metadata.json" "$name" "$work/ref.txt" none --detail
}
echo "bench/media.sh: 640x480, $spp spp, 16 bands, max_bounces 3, 2 threads; the air varies"
run none
for v in 1000 50 10; do
  run "fog_box_visibility_${v}m" --set "media={fog: {visibility_m: $v, albedo: 0.95, g: 0.7}}" --set "objects=[{shape: rectangle, size_m: [6, 6], material: floor}, {shape: sphere, radius_m: 0.3, material: ball, transform: {translate_m: [0, 0, 0.3]}}, $box]"
done
run fog_fills_scene_50m --set "media={fog: {visibility_m: 50, albedo: 0.95, g: 0.7, fills_scene: true}}"
run absorber_box_sigma_0.1 --set "media={fog: {sigma_a_per_m: 0.1}}" --set "objects=[{shape: rectangle, size_m: [6, 6], material: floor}, {shape: sphere, radius_m: 0.3, material: ball, transform: {translate_m: [0, 0, 0.3]}}, $box]"
