#!/usr/bin/env python3
"""The issue's sweep target: a 100-point exposure x gain sweep (320x240, 8 spp) against one
render of the same scene, each binary given run alternately, the median of N runs each.

    python3 bench/sweep_ratio.py [--runs N] CAMSIM [CAMSIM ...]

Writes the sweep file (bench/RESULTS.md's sweep100.yaml) and the outputs to a temporary folder.
"""
import argparse
import os
import shutil
import statistics
import subprocess
import tempfile
import time

SWEEP = """set: {sensor.resolution_px: [320, 240], sensor.pixel_pitch_um: 6.9, render.spp: 8}
axes:
  - {key: sensor.exposure_time_ms, kind: logspace, from: 0.5, to: 16, count: 10}
  - {key: sensor.analogue_gain, kind: logspace, from: 1, to: 16, count: 10}
"""
RENDER = ["--set", "sensor.resolution_px=[320,240]", "--set", "sensor.pixel_pitch_um=6.9", "--set", "render.spp=8",
          "--set", "output.irradiance_exr=false", "--set", "output.preview_png=false"]


def timed(cmd, out):
    shutil.rmtree(out, ignore_errors=True)
    t0 = time.perf_counter()
    subprocess.run(cmd, capture_output=True, check=True)
    return time.perf_counter() - t0


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--runs", type=int, default=6)
    ap.add_argument("camsim", nargs="+")
    a = ap.parse_args()
    work = tempfile.mkdtemp(prefix="sweep_ratio_")
    try:
        sweep = os.path.join(work, "sweep100.yaml")
        with open(sweep, "w") as f:
            f.write(SWEEP)
        times = {c: ([], []) for c in a.camsim}
        for _ in range(a.runs):
            for c in a.camsim:
                times[c][0].append(timed([c, "sweep", sweep, "--out", os.path.join(work, "s")], os.path.join(work, "s")))
                times[c][1].append(timed([c, "render", "--out", os.path.join(work, "r")] + RENDER, os.path.join(work, "r")))
        for c in a.camsim:
            s, r = statistics.median(times[c][0]), statistics.median(times[c][1])
            print(f"{c}: sweep {s:.3f} s, one render {r:.3f} s (medians of {a.runs}): {s / r:.2f}x")
    finally:
        shutil.rmtree(work, ignore_errors=True)


if __name__ == "__main__":
    main()
