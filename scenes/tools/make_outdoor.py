#!/usr/bin/env python3
"""Writes scenes/outdoor.json and scenes/outdoor-terrain.glb: the paper's Figure 10 setting, a valley
under an analytic sky with mist in its floor. The terrain is a height field (a few octaves of
value noise on sine hills), written as a binary glTF; rocks are spheres. Deterministic (a fixed hash,
no randomness); run from anywhere."""
import json
import math
import os
import struct

SIZE, N = 600.0, 160          # terrain side (m) and grid cells per side


def hash01(*v):
    """A deterministic value in [0, 1) from integers (an xorshift-multiply mix)."""
    h = 0x9E3779B9
    for x in v:
        h ^= (x + 0x7F4A7C15 + (h << 6) + (h >> 2)) & 0xFFFFFFFF
        h = (h * 0x85EBCA6B) & 0xFFFFFFFF
        h ^= h >> 13
        h = (h * 0xC2B2AE35) & 0xFFFFFFFF
        h ^= h >> 16
    return h / 4294967296.0


def value_noise(x, z, octave):
    ix, iz = math.floor(x), math.floor(z)
    fx, fz = x - ix, z - iz
    sx, sz = fx * fx * (3 - 2 * fx), fz * fz * (3 - 2 * fz)
    a, b = hash01(ix, iz, octave), hash01(ix + 1, iz, octave)
    c, d = hash01(ix, iz + 1, octave), hash01(ix + 1, iz + 1, octave)
    return (a + (b - a) * sx) * (1 - sz) + (c + (d - c) * sx) * sz


def height(x, z):
    # A valley along x (low in the middle), hills on both sides, noise for detail.
    valley = 0.00035 * z * z * 0.5
    hills = 12.0 * math.sin(x * 0.011) * math.cos(z * 0.013) + 8.0 * math.sin(x * 0.023 + 1.3)
    detail = sum(18.0 / (2 ** o) * (value_noise(x / (90.0 / 2 ** o), z / (90.0 / 2 ** o), o) - 0.5) for o in range(5))
    return valley + hills + detail


def write_terrain(path):
    pos, nrm, idx = [], [], []
    step = SIZE / N
    h = [[height(-SIZE / 2 + i * step, -SIZE / 2 + j * step) for i in range(N + 1)] for j in range(N + 1)]
    for j in range(N + 1):
        for i in range(N + 1):
            x, z = -SIZE / 2 + i * step, -SIZE / 2 + j * step
            pos += [x, h[j][i], z]
            hl, hr = h[j][max(i - 1, 0)], h[j][min(i + 1, N)]
            hd, hu = h[max(j - 1, 0)][i], h[min(j + 1, N)][i]
            n = (-(hr - hl) / (2 * step), 1.0, -(hu - hd) / (2 * step))
            ln = math.sqrt(sum(c * c for c in n))
            nrm += [c / ln for c in n]
    for j in range(N):
        for i in range(N):
            a = j * (N + 1) + i
            b, c, d = a + 1, a + N + 1, a + N + 2
            idx += [a, c, b, b, c, d]  # counter-clockwise seen from above (+y)
    ys = pos[1::3]
    bin_ = struct.pack("<%df" % len(pos), *pos) + struct.pack("<%df" % len(nrm), *nrm) + struct.pack("<%dI" % len(idx), *idx)
    npos, nidx = len(pos) * 4, len(idx) * 4
    doc = {
        "asset": {"version": "2.0", "generator": "drt scenes/tools/make_outdoor.py"},
        "scene": 0, "scenes": [{"nodes": [0]}], "nodes": [{"mesh": 0, "name": "terrain"}],
        "meshes": [{"name": "terrain", "primitives": [{"attributes": {"POSITION": 0, "NORMAL": 1}, "indices": 2, "material": 0}]}],
        "extensionsUsed": ["KHR_materials_specular"],
        "materials": [{"name": "grass", "pbrMetallicRoughness": {"baseColorFactor": [0.16, 0.22, 0.08, 1.0],
                                                                 "metallicFactor": 0.0, "roughnessFactor": 1.0},
                       "extensions": {"KHR_materials_specular": {"specularFactor": 0.0}}}],
        "accessors": [
            {"bufferView": 0, "componentType": 5126, "count": len(pos) // 3, "type": "VEC3",
             "min": [-SIZE / 2, min(ys), -SIZE / 2], "max": [SIZE / 2, max(ys), SIZE / 2]},
            {"bufferView": 1, "componentType": 5126, "count": len(nrm) // 3, "type": "VEC3"},
            {"bufferView": 2, "componentType": 5125, "count": len(idx), "type": "SCALAR"}],
        "bufferViews": [{"buffer": 0, "byteOffset": 0, "byteLength": npos},
                        {"buffer": 0, "byteOffset": npos, "byteLength": npos},
                        {"buffer": 0, "byteOffset": 2 * npos, "byteLength": nidx}],
        "buffers": [{"byteLength": len(bin_)}],
    }
    js = json.dumps(doc, separators=(",", ":")).encode()
    js += b" " * ((4 - len(js) % 4) % 4)
    bin_ += b"\0" * ((4 - len(bin_) % 4) % 4)
    out = b"glTF" + struct.pack("<II", 2, 12 + 8 + len(js) + 8 + len(bin_))
    out += struct.pack("<I", len(js)) + b"JSON" + js + struct.pack("<I", len(bin_)) + b"BIN\0" + bin_
    with open(path, "wb") as fh:
        fh.write(out)


def main():
    here = os.path.join(os.path.dirname(os.path.abspath(__file__)), "..")
    write_terrain(os.path.join(here, "outdoor-terrain.glb"))
    objects = [{"name": "terrain", "shape": "gltf", "file": "outdoor-terrain.glb"}]
    # Boulders along the valley floor.
    for k in range(14):
        x = -160 + 25 * k + 12 * (hash01(k, 1) - 0.5)
        z = 40 * (hash01(k, 2) - 0.5)
        r = 2.0 + 4.0 * hash01(k, 3)
        objects.append({"name": f"rock{k}", "shape": "sphere", "center": [x, height(x, z) + 0.4 * r, z], "radius": r,
                        "segments": 24, "material": "rock"})
    y0 = height(-200, 0)
    scene = {
        "camera": {"position": [-230, y0 + 14, 6], "target": [0, height(0, 0) + 6, -4], "fov": 50, "exposure": -4.0},
        "environment": {"sky": {"sun_direction": [0.55, 0.22, -0.8], "turbidity": 3.0, "pollution": 0.1}},
        "materials": {"rock": {"diffuse": [0.32, 0.3, 0.27], "specular": 0.05, "phong_exponent": 20}},
        "objects": objects,
        # Mist lying in the valley floor, thinning out with height (paper Figure 10).
        "volumes": [{"type": "mist", "box": {"min": [-300, -30, -300], "max": [300, 25, 300]}, "sigma_t": 0.012,
                     "albedo": [0.9, 0.9, 0.92], "noise": 0.02, "noise_scale": 8.0, "drift": [0.2, 0.0, 0.05],
                     "falloff": 0.12, "steps": 200, "seed": 3}],
    }
    with open(os.path.join(here, "outdoor.json"), "w") as fh:
        json.dump(scene, fh, indent=1)
        fh.write("\n")


if __name__ == "__main__":
    main()
