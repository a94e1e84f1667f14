#!/usr/bin/env bash
# What sampling a rectangle light by solid angle (Ureña et al. 2013) gains over sampling it by
# area, one run: bench/ball_scene.yaml (a Lambertian sphere on a floor, 640x480, 16 bands, direct
# light only, 2 threads) lit by one large softbox, 2 × 2 m and 0.3 m above the ball's top, so that
# the distance and the cosines vary widely over it. `camsim converge` measures each sampling's
# relative RMSE against one 256-spp solid-angle reference at 1 to 16 spp; printed: its
# convergence table, and the variance and efficiency ratios at 16 spp.
#   bench/rect_light.sh    (after scripts/build; CAMSIM_EXE picks another binary)
set -euo pipefail
cd "$(dirname "$0")/.."
. bench/sampling_pair.sh  # sets exe (CAMSIM_EXE or build/sim/camsim) and a work directory
lights() { echo "lights=[{type: rectangle, size_m: [2, 2], power_W: 300, sampling: $1, transform: {rotate_deg: [180, 0, 0], translate_m: [0, 0, 0.9]}}]"; }
echo "bench/rect_light.sh: 640x480, 16 bands, direct light, 2 threads; a 2 x 2 m softbox 0.9 m above the floor; reference 256 spp (solid angle)"
sampling_pair solid_angle area
