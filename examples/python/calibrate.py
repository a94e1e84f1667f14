#!/usr/bin/python3
"""Camera calibration on rendered frames: a 9×7 checkerboard seen from several poses, its inner
corners found with cv2.findChessboardCorners, cv2.calibrateCamera, and the result compared with
the intrinsics camsim rendered with (metadata).

    PYTHONPATH=build/python /usr/bin/python3 examples/python/calibrate.py --views 8
"""
import argparse
import math

import cv2
import numpy as np

import camsim

SQUARE = 0.04  # m


def scene(position, size, spp, seed):
    """A board of 9 × 7 squares of 40 mm standing at y = 0.4 m on a white mount, lit by a directional light (no
    sampling noise in its shading) and a dim sky, seen by a 6 mm lens on a monochrome 3.45 µm sensor."""
    return camsim.Config.from_dict({
        "render": {"spp": spp, "seed": seed},
        "camera": {"model": "pinhole", "position_m": position, "look_at_m": [0.0, 0.4, 0.15], "up": [0, 0, 1],
                   "focal_length_mm": 6, "f_number": 2.8},
        "sensor": {"resolution_px": size, "pixel_pitch_um": 3.45, "cfa": "mono", "exposure_time_ms": 8,
                   "full_well_e": 10500, "system_gain_DN_per_e": 0.39, "black_level_DN": 64, "read_noise_e": 2.3},
        "materials": {"board": {"type": "lambert", "albedo": {"checker": {"a": 0.85, "b": 0.04, "square_size_m": SQUARE}}},
                      "mount": {"type": "lambert", "albedo": 0.85},
                      "floor": {"type": "lambert", "albedo": 0.3}},
        "objects": [{"shape": "rectangle", "size_m": [0.36, 0.28], "material": "board",
                     "transform": {"rotate_deg": [90, 0, 0], "translate_m": [0.0, 0.4, 0.15]}},
                    # a white mount 1 cm behind: the quiet zone findChessboardCorners needs
                    {"shape": "rectangle", "size_m": [0.48, 0.40], "material": "mount",
                     "transform": {"rotate_deg": [90, 0, 0], "translate_m": [0.0, 0.41, 0.15]}},
                    {"shape": "rectangle", "size_m": [4, 4], "material": "floor"}],
        "lights": [{"type": "directional", "direction": [0, 1, 0], "irradiance_W_per_m2": 1.5},
                   {"type": "environment", "radiance_W_per_sr_m2": 0.02}],
    })


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--views", type=int, default=8)
    ap.add_argument("--size", type=int, nargs=2, default=[640, 480], metavar=("W", "H"))
    ap.add_argument("--spp", type=int, default=4)
    args = ap.parse_args()
    pattern = (8, 6)  # inner corners of 9 × 7 squares
    board = np.zeros((pattern[0] * pattern[1], 3), np.float32)
    board[:, :2] = np.mgrid[0:pattern[0], 0:pattern[1]].T.reshape(-1, 2) * SQUARE
    obj, img, K_true = [], [], None
    for k in range(args.views):
        a = math.radians(-30 + 60 * k / max(1, args.views - 1))  # views from 30° left to 30° right
        h = 0.15 + 0.25 * math.sin(2.0 * k)                        # and at different heights
        pos = [1.6 * math.sin(a), 0.4 - 1.6 * math.cos(a), h]
        r = camsim.render(scene(pos, args.size, args.spp, k + 1))
        black = r.metadata["sensor"]["black_level_DN"]
        white = 2 ** r.metadata["sensor"]["adc_bits"] - 1
        grey = np.clip((r.raw.astype(np.float32) - black) / (white - black) * 255, 0, 255).astype(np.uint8)
        found, corners = cv2.findChessboardCorners(grey, pattern)
        if not found:
            print(f"view {k}: board not found")
            continue
        corners = cv2.cornerSubPix(grey, corners, (5, 5), (-1, -1),
                                   (cv2.TERM_CRITERIA_EPS + cv2.TERM_CRITERIA_MAX_ITER, 50, 1e-3))
        obj.append(board)
        img.append(corners)
        K_true = np.array(r.metadata["intrinsics"]["camera_matrix"])
    if len(obj) < 3:
        raise SystemExit(f"calibrate: the board was found in only {len(obj)} views")
    # A pinhole without distortion was rendered: fit k1 alone (higher terms and tangential ones
    # trade off against the principal point on views this alike).
    flags = cv2.CALIB_ZERO_TANGENT_DIST | cv2.CALIB_FIX_K2 | cv2.CALIB_FIX_K3
    rms, K, dist, _, _ = cv2.calibrateCamera(obj, img, tuple(args.size), None, None, flags=flags)
    print(f"{len(obj)} views, reprojection RMS {rms:.3f} px")
    print(f"fx {K[0, 0]:.2f} (rendered with {K_true[0, 0]:.2f}), fy {K[1, 1]:.2f} ({K_true[1, 1]:.2f}), "
          f"cx {K[0, 2]:.2f} ({K_true[0, 2]:.2f}), cy {K[1, 2]:.2f} ({K_true[1, 2]:.2f})")
    print("distortion", np.round(dist.ravel(), 4))


if __name__ == "__main__":
    main()
