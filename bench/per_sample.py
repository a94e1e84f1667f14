"""One line of a per-sample cost table from a render's metadata.json: the render stage's time, its
ns per sample and the ratio to the first row's (kept in REF, written by the first call); with
--detail, rays per sample and the frame's mean relative standard error too.
    per_sample.py METADATA NAME REF REF_LABEL [--detail]
"""
import json
import os
import sys

meta, name, ref_path, ref_label = sys.argv[1:5]
detail = "--detail" in sys.argv[5:]
m = json.load(open(meta))
render = sum(s["seconds"] for s in m["stages"] if s["stage"] == "render")
n = m["sampling"]["spp"] * m["intrinsics"]["width"] * m["intrinsics"]["height"]
ns = 1e9 * render / n
if not os.path.exists(ref_path):
    open(ref_path, "w").write(str(ns))
ref = float(open(ref_path).read())
width = 28 if detail else 26
line = f"{name:{width}s} render {render:6.2f} s  {ns:7.1f} ns/sample  {ns / ref:5.2f}x {ref_label}"
if detail:
    line += f"  {m['rays']['total'] / n:5.2f} rays/sample  error {m['error']['mean_relative_std_error']:.4f}"
print(line)
