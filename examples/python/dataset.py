#!/usr/bin/python3
"""A dataset generator: the default scene seen from a camera circling it, each view written as
an image, a depth map and an instance mask, with a labels file naming the instances.

    PYTHONPATH=build/python /usr/bin/python3 examples/python/dataset.py --out data --views 8

Per view k: image_k.png (the sensor's colour preview), depth_k.png (16-bit, millimetres along the
optical axis, 0 where nothing was hit), mask_k.png (16-bit object ids, 0 for none), pose_k.json
(the camera's pose and intrinsics, OpenCV's convention). labels.json maps ids to names.
"""
import argparse
import json
import math
import os

import cv2
import numpy as np

import camsim


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--out", required=True)
    ap.add_argument("--views", type=int, default=8)
    ap.add_argument("--size", type=int, nargs=2, default=[640, 480], metavar=("W", "H"))
    ap.add_argument("--spp", type=int, default=16)
    args = ap.parse_args()
    os.makedirs(args.out, exist_ok=True)
    target = [0.0, 0.1, 0.16]  # what the default camera looks at
    labels = None
    for k in range(args.views):
        a = -math.pi / 2 + (k - (args.views - 1) / 2) * math.radians(12)  # ±12° steps around the front
        pos = [target[0] + 1.65 * math.cos(a), target[1] + 1.65 * math.sin(a), 0.55]
        cfg = camsim.Config.default(set=[f"camera.position_m=[{pos[0]:.4f}, {pos[1]:.4f}, {pos[2]}]",
                                         f"sensor.resolution_px=[{args.size[0]}, {args.size[1]}]",
                                         f"render.spp={args.spp}", f"render.seed={k + 1}"])
        r = camsim.render(cfg)
        cv2.imwrite(os.path.join(args.out, f"image_{k:04d}.png"), r.preview_bgr)
        depth_mm = np.where(np.isfinite(r.depth), np.clip(r.depth * 1000.0, 0, 65535), 0).astype(np.uint16)
        cv2.imwrite(os.path.join(args.out, f"depth_{k:04d}.png"), depth_mm)
        cv2.imwrite(os.path.join(args.out, f"mask_{k:04d}.png"), r.object_id.astype(np.uint16))
        meta = r.metadata
        with open(os.path.join(args.out, f"pose_{k:04d}.json"), "w") as f:
            json.dump({"pose": meta["pose"], "intrinsics": meta["intrinsics"]}, f, indent=2)
        labels = {o["id"]: o["name"] for o in meta["ids"]["object"]}
        print(f"view {k}: {r.seconds:.2f} s, objects seen: {sorted(set(np.unique(r.object_id)) - {0})}")
    with open(os.path.join(args.out, "labels.json"), "w") as f:
        json.dump(labels, f, indent=2)


if __name__ == "__main__":
    main()
