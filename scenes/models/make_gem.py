#!/usr/bin/env python3
"""Writes gem.gltf: a small two-mesh glTF model for scenes/gltf-model.toml.

- "Gem": an icosphere (one subdivision, 80 flat faces), one vertex per face corner, so
  every face has its own UVs and the file has the seams and split vertices a real export
  has (the loader must weld them for the outline).
- "Base": a hexagonal prism under the gem, indexed, no texture coordinates.

A root node turns the model and two child nodes place the meshes, so the loader's
world transforms are exercised. The buffer is embedded as base64; run this script from
any folder to regenerate the file next to it.
"""
import base64, json, math, os, struct

def normalize(v):
    l = math.sqrt(sum(c * c for c in v))
    return [c / l for c in v]

def icosphere():
    t = (1 + math.sqrt(5)) / 2
    verts = [normalize(v) for v in [
        [-1, t, 0], [1, t, 0], [-1, -t, 0], [1, -t, 0],
        [0, -1, t], [0, 1, t], [0, -1, -t], [0, 1, -t],
        [t, 0, -1], [t, 0, 1], [-t, 0, -1], [-t, 0, 1]]]
    faces = [
        [0, 11, 5], [0, 5, 1], [0, 1, 7], [0, 7, 10], [0, 10, 11],
        [1, 5, 9], [5, 11, 4], [11, 10, 2], [10, 7, 6], [7, 1, 8],
        [3, 9, 4], [3, 4, 2], [3, 2, 6], [3, 6, 8], [3, 8, 9],
        [4, 9, 5], [2, 4, 11], [6, 2, 10], [8, 6, 7], [9, 8, 1]]
    cache = {}
    def mid(a, b):
        key = (min(a, b), max(a, b))
        if key not in cache:
            verts.append(normalize([(verts[a][i] + verts[b][i]) / 2 for i in range(3)]))
            cache[key] = len(verts) - 1
        return cache[key]
    out = []
    for a, b, c in faces:
        ab, bc, ca = mid(a, b), mid(b, c), mid(c, a)
        out += [[a, ab, ca], [b, bc, ab], [c, ca, bc], [ab, bc, ca]]
    return verts, out

def spherical_uv(p, ref_u=None):
    u = 0.5 + math.atan2(p[0], p[2]) / (2 * math.pi)
    v = 0.5 - math.asin(max(-1.0, min(1.0, p[1]))) / math.pi
    if ref_u is not None:  # keep a face's corners on one side of the seam
        if u - ref_u > 0.5:
            u -= 1
        elif ref_u - u > 0.5:
            u += 1
    return [u, v]

def gem():
    verts, faces = icosphere()
    positions, uvs = [], []
    for face in faces:
        centre = normalize([sum(verts[i][k] for i in face) for k in range(3)])
        ref = spherical_uv(centre)[0]
        for i in face:
            p = [round(c * 0.7, 6) for c in verts[i]]
            positions.append(p)
            uvs.append([round(c, 6) for c in spherical_uv(verts[i], ref)])
    return positions, uvs

def base():
    positions, indices = [], []
    for y in (0.0, 0.25):
        for k in range(6):
            a = 2 * math.pi * k / 6
            positions.append([round(0.8 * math.sin(a), 6), y, round(0.8 * math.cos(a), 6)])
    positions += [[0.0, 0.0, 0.0], [0.0, 0.25, 0.0]]
    for k in range(6):
        n = (k + 1) % 6
        indices += [k, n, 6 + n, k, 6 + n, 6 + k]   # sides, outward
        indices += [12, n, k]                       # bottom, facing down
        indices += [13, 6 + k, 6 + n]               # top, facing up
    return positions, indices

gp, guv = gem()
bp, bi = base()
blob = b"".join(struct.pack("<3f", *p) for p in gp)
uv_offset = len(blob)
blob += b"".join(struct.pack("<2f", *t) for t in guv)
base_offset = len(blob)
blob += b"".join(struct.pack("<3f", *p) for p in bp)
index_offset = len(blob)
blob += b"".join(struct.pack("<H", i) for i in bi)
while len(blob) % 4:
    blob += b"\0"

def bounds(ps):
    return [min(p[k] for p in ps) for k in range(3)], [max(p[k] for p in ps) for k in range(3)]

gmin, gmax = bounds(gp)
bmin, bmax = bounds(bp)
doc = {
    "asset": {"version": "2.0", "generator": "scenes/models/make_gem.py"},
    "scene": 0,
    "scenes": [{"nodes": [0]}],
    "nodes": [
        {"name": "Model", "rotation": [0.0, math.sin(math.radians(10)), 0.0, math.cos(math.radians(10))],
         "children": [1, 2]},
        {"name": "Gem", "mesh": 0, "translation": [0.0, 0.95, 0.0]},
        {"name": "Base", "mesh": 1},
    ],
    "meshes": [
        {"name": "Gem", "primitives": [{"attributes": {"POSITION": 0, "TEXCOORD_0": 1}, "mode": 4}]},
        {"name": "Base", "primitives": [{"attributes": {"POSITION": 2}, "indices": 3, "mode": 4}]},
    ],
    "buffers": [{"byteLength": len(blob),
                 "uri": "data:application/octet-stream;base64," + base64.b64encode(blob).decode()}],
    "bufferViews": [
        {"buffer": 0, "byteOffset": 0, "byteLength": uv_offset},
        {"buffer": 0, "byteOffset": uv_offset, "byteLength": base_offset - uv_offset},
        {"buffer": 0, "byteOffset": base_offset, "byteLength": index_offset - base_offset},
        {"buffer": 0, "byteOffset": index_offset, "byteLength": len(bi) * 2},
    ],
    "accessors": [
        {"bufferView": 0, "componentType": 5126, "count": len(gp), "type": "VEC3", "min": gmin, "max": gmax},
        {"bufferView": 1, "componentType": 5126, "count": len(guv), "type": "VEC2"},
        {"bufferView": 2, "componentType": 5126, "count": len(bp), "type": "VEC3", "min": bmin, "max": bmax},
        {"bufferView": 3, "componentType": 5123, "count": len(bi), "type": "SCALAR"},
    ],
}
here = os.path.dirname(os.path.abspath(__file__))
with open(os.path.join(here, "gem.gltf"), "w") as f:
    json.dump(doc, f, indent=1)
    f.write("\n")
