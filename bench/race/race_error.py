"""The race's arithmetic (bench/race.sh): each engine's relative RMSE of luminance against its own
pair of high-spp references, the time to reach 10, 5, 2 and 1 %, and the physics check.

    /usr/bin/python3 bench/race/race_error.py WORK_DIR

WORK_DIR holds times.csv (engine,spp,seconds), camsim's renders as camsim_<spp>/irradiance.exr
and camsim_ref_a, camsim_ref_b; Cycles' as cycles_<spp>.npy and cycles_ref_a.npy, cycles_ref_b.npy.

Error: with A and B the two references (independent seeds) and x a render, the reference is
(A + B)/2, whose own noise per pixel is E[(A − B)²]/4; relative RMSE = √(mean((x − ref)²) −
mean((A − B)²)/4) / mean(ref), the reference noise removed (as `camsim converge` does). Luminance:
camsim's `Y` channel (illuminance at the focal plane, lx), Cycles' 0.2126 R + 0.7152 G + 0.0722 B
(Rec. 709, Blender's scene-linear space); the scene is grey, so both are proportional to radiance.

Time to reach a level: log(error) against log(time), linear between the two measured renders
around it; below the smallest error measured, the line through the last two (marked
"extrapolated").

Physics: camsim's total irradiance E per pixel over the stop's view of a uniform radiance L, the
closed form for a disc of radius R at distance v seen from a point x off the axis on a parallel
plane, E = (πL/2)(1 − (v² + x² − R²)/√((v² + x² + R²)² − 4x²R²)) (the irradiance from a
Lambertian disc), gives L = E/K(x); Cycles' pixel is L itself. Means over each object's pixels
(camsim's id.object, eroded by 3 pixels away from edges) of both references' average.
"""
import csv
import json
import math
import os
import sys

import numpy as np
import OpenImageIO as oiio
from scipy import ndimage

work = sys.argv[1]
LEVELS = (0.10, 0.05, 0.02, 0.01)


def exr(path):
    buf = oiio.ImageBuf(path)
    spec = buf.spec()
    px = buf.get_pixels(oiio.FLOAT)
    if px is None:
        sys.exit(f"race_error.py: cannot read {path}")
    return {n: px[:, :, i].astype(np.float64) for i, n in enumerate(spec.channelnames)}


def luminance(engine, name):
    if engine == "camsim":
        return exr(os.path.join(work, f"camsim_{name}", "irradiance.exr"))["Y"]
    rgb = np.load(os.path.join(work, f"cycles_{name}.npy")).astype(np.float64)
    return 0.2126 * rgb[..., 0] + 0.7152 * rgb[..., 1] + 0.0722 * rgb[..., 2]


times = {}
for row in csv.DictReader(open(os.path.join(work, "times.csv"))):
    times.setdefault(row["engine"], []).append((int(row["spp"]), float(row["seconds"])))

curves = {}
for engine in ("camsim", "cycles"):
    a, b = luminance(engine, "ref_a"), luminance(engine, "ref_b")
    ref = 0.5 * (a + b)
    ref_noise = np.mean((a - b) ** 2) / 4.0
    mean = ref.mean()
    rows = []
    for spp, seconds in sorted(times[engine]):
        x = luminance(engine, str(spp))
        mse = np.mean((x - ref) ** 2) - ref_noise
        rows.append((spp, seconds, math.sqrt(max(mse, 0.0)) / mean))
    curves[engine] = rows
    print(f"{engine}: reference noise {math.sqrt(ref_noise) / mean * 100:.3f} % of the mean (relative RMSE of the pair's average)")
    print("  spp   seconds   relative RMSE   slope vs spp")
    for i, (spp, seconds, err) in enumerate(rows):
        slope = "" if i == 0 else f"{math.log(err / rows[i - 1][2]) / math.log(spp / rows[i - 1][0]):+.2f}"
        print(f"  {spp:4d}  {seconds:8.3f}   {err * 100:8.3f} %      {slope}")


def time_to(rows, level):
    pts = [(math.log(s), math.log(e)) for _, s, e in rows if e > 0 and s > 0]
    for (t0, e0), (t1, e1) in zip(pts, pts[1:]):
        if e0 >= math.log(level) >= e1 and e0 != e1:
            return math.exp(t0 + (math.log(level) - e0) * (t1 - t0) / (e1 - e0)), False
    if math.log(level) > pts[0][1]:
        return None, False
    (t0, e0), (t1, e1) = pts[-2], pts[-1]
    return math.exp(t1 + (math.log(level) - e1) * (t1 - t0) / (e1 - e0)), True


print("\nlevel   camsim s   Cycles s   camsim / Cycles")
for level in LEVELS:
    (tc, xc), (ty, xy) = time_to(curves["camsim"], level), time_to(curves["cycles"], level)
    mark = " (extrapolated)" if xc or xy else ""
    if tc is None or ty is None:
        print(f"{level * 100:4.0f} %   above the 1-spp error of one engine")
        continue
    print(f"{level * 100:4.0f} %   {tc:8.2f}   {ty:8.2f}   {tc / ty:6.2f}x{mark}")

# Physics: region means of radiance, camsim's converted by the disc's closed form.
meta = json.load(open(os.path.join(work, "camsim_ref_a", "metadata.json")))
ca, cb = exr(os.path.join(work, "camsim_ref_a", "irradiance.exr")), exr(os.path.join(work, "camsim_ref_b", "irradiance.exr"))
band = [n for n in ca if n.startswith("E.b")]
e_tot = sum(0.5 * (ca[n] + cb[n]) for n in band)
h, w = e_tot.shape
v = meta["camera"]["image_distance_m"]
r = meta["camera"]["entrance_pupil_diameter_m"] / 2
pitch = meta["camera"]["pixel_pitch_m"]
yy, xx = np.mgrid[0:h, 0:w]
x2 = ((xx - (w - 1) / 2) * pitch[0]) ** 2 + ((yy - (h - 1) / 2) * pitch[1]) ** 2
k = math.pi / 2 * (1 - (v * v + x2 - r * r) / np.sqrt((v * v + x2 + r * r) ** 2 - 4 * x2 * r * r))
l_camsim = e_tot / k
l_cycles = 0.5 * (np.load(os.path.join(work, "cycles_ref_a.npy")) + np.load(os.path.join(work, "cycles_ref_b.npy")))[..., 1]
ids = np.rint(ca["id.object"] * 4294967295.0).astype(int)  # uint32 ids, read as normalised floats
names = {o["id"]: o["name"] for o in meta["ids"]["object"]}
labels = {"object0": "floor", "object1": "near sphere (out of focus)", "object2": "middle sphere (in focus)",
          "object3": "far sphere (out of focus)"}
print("\nphysics: mean radiance over each object's pixels (W/(sr m^2)), both references averaged")
worst = 0.0
for oid in sorted(names):
    mask = ndimage.binary_erosion(ids == oid, iterations=3)
    if mask.sum() < 100 or names[oid] not in labels:
        continue
    lc, ly = l_camsim[mask].mean(), l_cycles[mask].mean()
    worst = max(worst, abs(ly / lc - 1))
    print(f"  {labels[names[oid]]:28s} {mask.sum():7d} px  camsim {lc:.5f}  Cycles {ly:.5f}  Cycles/camsim {ly / lc:.4f}")
lc, ly = l_camsim.mean(), l_cycles.mean()
worst = max(worst, abs(ly / lc - 1))
print(f"  {'whole frame':28s} {h * w:7d} px  camsim {lc:.5f}  Cycles {ly:.5f}  Cycles/camsim {ly / lc:.4f}")
print(f"  largest difference {worst * 100:.2f} % (the issue's bound: 0.5 %)")
