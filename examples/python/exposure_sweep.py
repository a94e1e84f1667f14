#!/usr/bin/python3
"""An exposure sweep in numpy: one render, re-exposed at exposure times from 0.25 to 32 ms
(no ray traced again), the mean signal and temporal noise of a patch at each, and the photon
transfer they follow.

    PYTHONPATH=build/python /usr/bin/python3 examples/python/exposure_sweep.py
"""
import argparse

import numpy as np

import camsim


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--size", type=int, nargs=2, default=[320, 240], metavar=("W", "H"))
    args = ap.parse_args()
    base = [f"sensor.resolution_px=[{args.size[0]}, {args.size[1]}]", "sensor.cfa=mono"]
    r = camsim.render(camsim.Config.default(set=base))
    h, w = args.size[1], args.size[0]
    patch = (slice(int(0.80 * h), int(0.95 * h)), slice(int(0.05 * w), int(0.25 * w)))  # the floor, front left
    print(f"{'t_ms':>7} {'mean_DN':>9} {'noise_DN':>9} {'SNR':>7}")
    rows = []
    for t in 0.25 * 2.0 ** np.arange(8):
        cfg = camsim.Config.default(set=base + [f"sensor.exposure_time_ms={t}"])
        a = camsim.expose(r.irradiance, cfg, band_edges_nm=r.band_edges_nm, seed=1)
        b = camsim.expose(r.irradiance, cfg, band_edges_nm=r.band_edges_nm, seed=2)
        black = a.metadata["sensor"]["black_level_DN"]
        mean = 0.5 * (a.raw[patch].mean() + b.raw[patch].mean()) - black
        noise = np.std(a.raw[patch].astype(float) - b.raw[patch].astype(float)) / np.sqrt(2)  # temporal only
        rows.append((t, mean, noise))
        print(f"{t:7.2f} {mean:9.2f} {noise:9.3f} {mean / noise:7.1f}")
    t, mean, _ = np.array(rows).T
    linear = mean < 0.25 * (2 ** a.metadata["sensor"]["adc_bits"] - 1)  # well below saturation
    slope = np.polyfit(t[linear], mean[linear], 1)[0]
    print(f"responsivity on the patch: {slope:.2f} DN/ms")


if __name__ == "__main__":
    main()
