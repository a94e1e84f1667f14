"""Writes a textured glTF 2.0 forest for bench/gltf.sh: a 40 x 40 m ground quad whose base colour
(2048^2) and normal map (1024^2) repeat 20 times across it, and N trees (a trunk and a crown
cone, 2 x SEGMENTS x RINGS triangles, each with its own 512^2 base colour texture) on a jittered
lattice. With --flatten every tree is its own mesh (a copy of the triangles), so the BVH holds
N copies; without, the trees are N nodes of one mesh, N Embree instances of one copy.
    /usr/bin/python3 bench/make_forest_gltf.py OUT_DIR N [--flatten]
"""
import json
import math
import os
import struct
import sys

import cv2
import numpy as np

out, n = sys.argv[1], int(sys.argv[2])
flatten = "--flatten" in sys.argv[3:]
os.makedirs(out, exist_ok=True)
rng = np.random.default_rng(1)

# Textures: a noisy ground, its normal map, bark.
ground = (rng.random((2048, 2048, 3)) * 60 + np.array([40, 90, 60])).astype(np.uint8)
cv2.imwrite(os.path.join(out, "ground.png"), ground)
h = cv2.GaussianBlur(rng.random((1024, 1024)).astype(np.float32), (0, 0), 3)
gx, gy = np.gradient(h * 40)
nrm = np.dstack([-gx, -gy, np.ones_like(h)])
nrm /= np.linalg.norm(nrm, axis=2, keepdims=True)
cv2.imwrite(os.path.join(out, "ground_normal.png"), ((nrm[:, :, ::-1] * 0.5 + 0.5) * 255).astype(np.uint8))
bark = (rng.random((512, 512, 3)) * 50 + np.array([30, 50, 80])).astype(np.uint8)
cv2.imwrite(os.path.join(out, "bark.png"), bark)

buf = bytearray()
views, accessors = [], []


def add(data, fmt, count, comp, typ, target=None, minmax=False):
    while len(buf) % 4:
        buf.append(0)
    off = len(buf)
    buf.extend(struct.pack("<" + fmt * (len(data)), *data))
    views.append({"buffer": 0, "byteOffset": off, "byteLength": len(buf) - off})
    a = {"bufferView": len(views) - 1, "componentType": comp, "count": count, "type": typ}
    if minmax:
        xs, ys, zs = data[0::3], data[1::3], data[2::3]
        a["min"], a["max"] = [min(xs), min(ys), min(zs)], [max(xs), max(ys), max(zs)]
    accessors.append(a)
    return len(accessors) - 1


def mesh(P, N, T, I, material):
    return {"primitives": [{"attributes": {"POSITION": add(P, "f", len(P) // 3, 5126, "VEC3", minmax=True),
                                           "NORMAL": add(N, "f", len(N) // 3, 5126, "VEC3"),
                                           "TEXCOORD_0": add(T, "f", len(T) // 2, 5126, "VEC2")},
                            "indices": add(I, "I", len(I), 5125, "SCALAR"), "material": material}]}


# glTF is +Y up: the ground in xz, the trees along +y.
ground_mesh = mesh([-20, 0, 20, 20, 0, 20, 20, 0, -20, -20, 0, -20], [0, 1, 0] * 4, [0, 20, 20, 20, 20, 0, 0, 0],
                   [0, 1, 2, 0, 2, 3], 0)

SEG, RINGS = 48, 12
P, N, T, I = [], [], [], []


def cone(r0, r1, y0, y1):
    base = len(P) // 3
    for k in range(RINGS + 1):
        y = y0 + (y1 - y0) * k / RINGS
        r = r0 + (r1 - r0) * k / RINGS
        for s in range(SEG + 1):
            a = 2 * math.pi * s / SEG
            P.extend([r * math.cos(a), y, r * math.sin(a)])
            slope = (r0 - r1) / (y1 - y0)
            nn = math.sqrt(1 + slope * slope)
            N.extend([math.cos(a) / nn, slope / nn, math.sin(a) / nn])
            T.extend([s / SEG, k / RINGS])
    for k in range(RINGS):
        for s in range(SEG):
            a = base + k * (SEG + 1) + s
            b, c, d = a + 1, a + SEG + 1, a + SEG + 2
            I.extend([a, c, b, b, c, d])


cone(0.15, 0.1, 0, 2.0)
cone(1.2, 0.02, 1.5, 5.0)
tree = (P, N, T, I)
tris = len(I) // 3

meshes = [ground_mesh]
nodes = [{"mesh": 0}]
side = max(1, int(math.ceil(math.sqrt(n))))
if not flatten:
    meshes.append(mesh(*tree, 1))
for i in range(n):
    x = -18 + 36 * ((i % side) + 0.5 + 0.3 * rng.standard_normal()) / side
    z = -18 + 36 * ((i // side) + 0.5 + 0.3 * rng.standard_normal()) / side
    if flatten:
        meshes.append(mesh(*tree, 1))
    s = 0.7 + 0.6 * rng.random()
    nodes.append({"mesh": len(meshes) - 1 if flatten else 1, "translation": [x, 0, z], "scale": [s, s, s],
                  "rotation": [0, math.sin(i), 0, math.cos(i)]})

doc = {
    "asset": {"version": "2.0", "generator": "camsim bench/make_forest_gltf.py"},
    "scene": 0, "scenes": [{"nodes": list(range(len(nodes)))}], "nodes": nodes, "meshes": meshes,
    "materials": [{"name": "ground", "pbrMetallicRoughness": {"baseColorTexture": {"index": 0}, "metallicFactor": 0, "roughnessFactor": 0.9},
                   "normalTexture": {"index": 1}},
                  {"name": "bark", "pbrMetallicRoughness": {"baseColorTexture": {"index": 2}, "metallicFactor": 0, "roughnessFactor": 0.7}}],
    "textures": [{"source": 0}, {"source": 1}, {"source": 2}],
    "images": [{"uri": "ground.png"}, {"uri": "ground_normal.png"}, {"uri": "bark.png"}],
    "accessors": accessors, "bufferViews": views,
    "buffers": [{"uri": "forest.bin", "byteLength": len(buf)}],
}
open(os.path.join(out, "forest.bin"), "wb").write(buf)
json.dump(doc, open(os.path.join(out, "forest.gltf"), "w"))
print(f"{n} trees of {tris} triangles ({'flattened' if flatten else 'instanced'}), {len(buf) / 1e6:.1f} MB of buffer")
