#!/usr/bin/env bash
# The cost per sample of each material against Lambert, one run: bench/ball_scene.yaml (a sphere
# filling most of a 640x480 view on a Lambertian floor, under a square area light and a dim sky,
# 16 bands for all, so that only the material differs), SPP samples per pixel (default 16), 2 threads, the render
# stage's time from metadata.json (no sensor, no outputs but metadata). Prints each material's
# render ns/sample and its ratio to Lambert's.
#   bench/materials.sh [SPP]        (after scripts/build; CAMSIM_EXE picks another binary)
set -euo pipefail
cd "$(dirname "$0")/.."
exe=${CAMSIM_EXE:-build/sim/camsim}
spp=${1:-16}
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
run() {  # name, material (YAML flow map)
  "$exe" render bench/ball_scene.yaml --out "$work/$1" --threads 2 --set "render.spp=$spp" --set "materials.ball=$2" >/dev/null 2>&1
  python3 bench/per_sample.py "$work/$1/metadata.json" "$1" "$work/ref.txt" Lambert
}
echo "bench/materials.sh: 640x480, $spp spp, 16 bands, 2 threads; the sphere's material varies"
run lambert "{type: lambert, albedo: 0.7}"
run phong "{type: phong, albedo: 0.5, specular: 0.2, exponent: 80}"
run conductor_Au_rough_0.3 "{type: conductor, metal: Au, roughness: 0.3}"
run conductor_Au_aniso "{type: conductor, metal: Au, roughness: [0.2, 0.5]}"
run conductor_Au_smooth "{type: conductor, metal: Au, roughness: 0}"
run glass_smooth_1.5 "{type: dielectric, ior: 1.5}"
run glass_smooth_N-BK7 "{type: dielectric, ior: N-BK7}"
run glass_rough_0.3 "{type: dielectric, ior: 1.5, roughness: 0.3}"
run glass_rough_N-BK7_0.3 "{type: dielectric, ior: N-BK7, roughness: 0.3}"
run plastic_smooth "{type: plastic, albedo: 0.7}"
run plastic_rough_0.4 "{type: plastic, albedo: 0.7, roughness: 0.4}"
run metallic_roughness_0.5 "{type: metallic_roughness, base_color: 0.7, metallic: 0.5, roughness: 0.5}"
