#!/usr/bin/env python3
"""Writes a .glb whose NODES nodes all use one sphere mesh of about TRIANGLES triangles, on a square grid
on the ground (each turned and scaled a little), with a ground quad: the scale benchmark of issue 28.
Usage: scripts/make_instanced_gltf.py NODES TRIANGLES OUT.glb"""
import json
import math
import struct
import sys


def sphere(triangles):
    # A UV sphere: rings x segments quads, two triangles each, segments = 2 rings.
    rings = max(2, int(math.sqrt(triangles / 4.0)))
    segs = 2 * rings
    pos, nrm, idx = [], [], []
    for r in range(rings + 1):
        th = math.pi * r / rings
        for s in range(segs + 1):
            ph = 2.0 * math.pi * s / segs
            n = (math.sin(th) * math.cos(ph), math.cos(th), math.sin(th) * math.sin(ph))
            nrm.append(n)
            pos.append((0.4 * n[0], 0.4 * n[1] + 0.4, 0.4 * n[2]))
    for r in range(rings):
        for s in range(segs):
            a = r * (segs + 1) + s
            b = a + segs + 1
            idx += [a, a + 1, b, a + 1, b + 1, b]
    return pos, nrm, idx


def main():
    if len(sys.argv) != 4:
        sys.exit(__doc__)
    nodes, triangles, out = int(sys.argv[1]), int(sys.argv[2]), sys.argv[3]
    pos, nrm, idx = sphere(triangles)
    blob = b"".join(struct.pack("<3f", *p) for p in pos)
    nrm_off = len(blob)
    blob += b"".join(struct.pack("<3f", *n) for n in nrm)
    idx_off = len(blob)
    blob += struct.pack("<%dI" % len(idx), *idx)
    side = int(math.ceil(math.sqrt(nodes)))
    ground = [(-1.0, 0.0, -1.0), (side + 0.0, 0.0, -1.0), (side + 0.0, 0.0, side + 0.0), (-1.0, 0.0, side + 0.0)]
    g_off = len(blob)
    blob += b"".join(struct.pack("<3f", *p) for p in ground)
    gi_off = len(blob)
    blob += struct.pack("<6I", 0, 2, 1, 0, 3, 2)
    lo = [min(p[k] for p in pos) for k in range(3)]
    hi = [max(p[k] for p in pos) for k in range(3)]
    node_list = []
    for i in range(nodes):
        x, z = i % side, i // side
        turn = 0.37 * i
        s = 0.8 + 0.4 * ((i * 7919) % 101) / 100.0
        node_list.append({"mesh": 0, "translation": [float(x), 0.0, float(z)], "scale": [s, s, s],
                          "rotation": [0.0, math.sin(turn / 2), 0.0, math.cos(turn / 2)]})
    node_list.append({"mesh": 1})
    doc = {
        "asset": {"version": "2.0", "generator": "drt scripts/make_instanced_gltf.py"},
        "scene": 0,
        "scenes": [{"nodes": list(range(nodes + 1))}],
        "nodes": node_list,
        "materials": [{"pbrMetallicRoughness": {"baseColorFactor": [0.8, 0.3, 0.2, 1], "metallicFactor": 0.0,
                                                "roughnessFactor": 0.4}},
                      {"pbrMetallicRoughness": {"baseColorFactor": [0.5, 0.5, 0.5, 1], "metallicFactor": 0.0}}],
        "meshes": [{"name": "ball", "primitives": [{"attributes": {"POSITION": 0, "NORMAL": 1}, "indices": 2,
                                                     "material": 0}]},
                   {"name": "ground", "primitives": [{"attributes": {"POSITION": 3}, "indices": 4, "material": 1}]}],
        "accessors": [
            {"bufferView": 0, "componentType": 5126, "count": len(pos), "type": "VEC3", "min": lo, "max": hi},
            {"bufferView": 1, "componentType": 5126, "count": len(nrm), "type": "VEC3"},
            {"bufferView": 2, "componentType": 5125, "count": len(idx), "type": "SCALAR"},
            {"bufferView": 3, "componentType": 5126, "count": 4, "type": "VEC3",
             "min": [-1.0, 0.0, -1.0], "max": [side + 0.0, 0.0, side + 0.0]},
            {"bufferView": 4, "componentType": 5125, "count": 6, "type": "SCALAR"}],
        "bufferViews": [{"buffer": 0, "byteOffset": 0, "byteLength": nrm_off},
                        {"buffer": 0, "byteOffset": nrm_off, "byteLength": idx_off - nrm_off},
                        {"buffer": 0, "byteOffset": idx_off, "byteLength": g_off - idx_off},
                        {"buffer": 0, "byteOffset": g_off, "byteLength": gi_off - g_off},
                        {"buffer": 0, "byteOffset": gi_off, "byteLength": 24}],
        "buffers": [{"byteLength": len(blob)}],
    }
    js = json.dumps(doc, separators=(",", ":")).encode()
    js += b" " * ((4 - len(js) % 4) % 4)
    blob += b"\0" * ((4 - len(blob) % 4) % 4)
    with open(out, "wb") as f:
        f.write(struct.pack("<4sII", b"glTF", 2, 12 + 8 + len(js) + 8 + len(blob)))
        f.write(struct.pack("<I4s", len(js), b"JSON") + js)
        f.write(struct.pack("<I4s", len(blob), b"BIN\0") + blob)
    print("%s: %d nodes x %d triangles = %d instanced triangles" % (out, nodes, len(idx) // 3, nodes * len(idx) // 3))


if __name__ == "__main__":
    main()
