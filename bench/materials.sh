#!/usr/bin/env bash
# The cost per sample of each material against Lambert, one run: a sphere filling most of a
# 640x480 view on a Lambertian floor, under a square area light and a dim sky, 16 bands for all
# (so that only the material differs), SPP samples per pixel (default 16), 2 threads, the render
# stage's time from metadata.json (no sensor, no outputs but metadata). Prints each material's
# render ns/sample and its ratio to Lambert's.
#   bench/materials.sh [SPP]        (after scripts/build; CAMSIM_EXE picks another binary)
set -euo pipefail
cd "$(dirname "$0")/.."
exe=${CAMSIM_EXE:-build/sim/camsim}
spp=${1:-16}
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
cat > "$work/scene.yaml" <<YAML
render: {spp: $spp, bands: 16, seed: 1}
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
run() {  # name, material (YAML flow map)
  "$exe" render "$work/scene.yaml" --out "$work/$1" --threads 2 --set "materials.ball=$2" >/dev/null 2>&1
  python3 - "$work/$1/metadata.json" "$1" "$work/ref.txt" <<'PY'
import json, os, sys
m = json.load(open(sys.argv[1]))
render = sum(s["seconds"] for s in m["stages"] if s["stage"] == "render")
ns = 1e9 * render / (m["sampling"]["spp"] * m["intrinsics"]["width"] * m["intrinsics"]["height"])
if not os.path.exists(sys.argv[3]):
    open(sys.argv[3], "w").write(str(ns))
ref = float(open(sys.argv[3]).read())
print(f"{sys.argv[2]:26s} render {render:6.2f} s  {ns:7.1f} ns/sample  {ns / ref:5.2f}x Lambert")
PY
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
