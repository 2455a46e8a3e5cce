#!/usr/bin/env python3
"""Writes a drt scene lit by a 2 x 2 rectangle light cut into N equal square tiles (N a square: 4, 16, 64, 256; or
2: two 1 x 1 tiles side by side), over a white ground with a grey box that casts a soft shadow, black world: the
many-light scenes of issue 30's sampler measurements (every tile's intensity is its share of the whole light's).
Usage: scripts/make_light_tiles.py N OUT.json"""
import json
import math
import sys

if len(sys.argv) != 3 or not sys.argv[1].isdigit():
    sys.exit("usage: scripts/make_light_tiles.py N OUT.json")
n = int(sys.argv[1])
side = int(round(math.sqrt(n)))
if n == 2:
    tiles = [(-0.5, 0.0, 1.0), (0.5, 0.0, 1.0)]  # (x, z, size)
elif n >= 1 and side * side == n:
    w = 2.0 / side
    tiles = [(-1 + w * (i + 0.5), -1 + w * (j + 0.5), w) for i in range(side) for j in range(side)]
else:
    sys.exit("make_light_tiles: N must be 2 or a square")
total = 24.0  # radiant intensity of the whole 2 x 2 light along its normal
lights = [{"center": [x, 3.0, z], "normal": [0, -1, 0], "size": s,
           "intensity": [total * s * s / 4.0] * 3} for x, z, s in tiles]
scene = {"camera": {"position": [0, 5, -6], "target": [0, 0, 0], "fov": 40},
         "environment": {"color": [0, 0, 0]},
         "materials": {"white": {"diffuse": [0.7, 0.7, 0.7]}, "grey": {"diffuse": [0.5, 0.5, 0.5]}},
         "lights": lights,
         "objects": [{"shape": "quad", "material": "white",
                      "vertices": [[-5, 0, -5], [-5, 0, 5], [5, 0, 5], [5, 0, -5]]},
                     {"shape": "box", "min": [-0.5, 0, -0.5], "max": [0.5, 1.2, 0.5], "material": "grey"}]}
with open(sys.argv[2], "w") as f:
    json.dump(scene, f, indent=1)
