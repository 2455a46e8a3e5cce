#!/usr/bin/env python3
"""Writes scenes/forest.json: 2,500 pines (one 9,216-triangle lathe, stored once, placed by 2,500 instances, each
moved, turned and scaled) on a ground under a sun and a blue sky: the bench's scene for instancing (23 M placed
triangles from 9 K stored).

Usage: scenes/tools/make_forest.py [OUT] (default scenes/forest.json). Deterministic."""
import json
import math
import random
import sys

rng = random.Random(20261217)


def pine_profile():
    """(radius, height) points up a trunk and a crown of three tiers."""
    p = [[0.0, 0.0], [0.06, 0.0], [0.05, 0.5]]
    for tier in range(3):
        base, top = 0.5 + 0.55 * tier, 0.5 + 0.55 * tier + 0.9
        r = 0.55 - 0.13 * tier
        for k in range(15):
            t = k / 14.0
            p.append([round(r * (1.0 - t) ** 1.2, 5), round(base + (top - base) * t, 5)])
    p.append([0.0, p[-1][1]])
    return p


def main():
    out = sys.argv[1] if len(sys.argv) > 1 else "scenes/forest.json"
    side = 50
    places = []
    for i in range(side * side):
        x = (i % side - side / 2 + rng.uniform(-0.35, 0.35)) * 1.3
        z = (i // side - side / 2 + rng.uniform(-0.35, 0.35)) * 1.3
        s = round(rng.uniform(0.7, 1.3), 3)
        places.append({"translate": [round(x, 3), 0, round(z, 3)], "rotate": [0, 1, 0, round(rng.uniform(0, 360), 1)],
                       "scale": [s, round(s * rng.uniform(0.85, 1.15), 3), s]})
    scene = {
        "camera": {"position": [-20.0, 9.0, -26.0], "target": [2.0, 0.0, 4.0], "fov": 40},
        "environment": {"color": [0.35, 0.5, 0.8], "intensity": 0.6},
        "materials": {
            "ground": {"type": "pbr", "base_color": [0.25, 0.2, 0.12], "roughness": 0.9},
            "pine": {"type": "pbr", "base_color": [0.08, 0.3, 0.1], "roughness": 0.6},
        },
        "lights": [{"type": "distant", "direction": [0.5, -0.7, 0.4], "intensity": [3.0, 2.8, 2.5],
                    "angular_diameter": 1.0}],
        "objects": [
            {"name": "ground", "shape": "plane", "center": [0, 0, 0], "normal": [0, 1, 0], "size": 90,
             "material": "ground"},
            {"name": "pine", "shape": "lathe", "profile": pine_profile(), "segments": 96, "material": "pine",
             "instances": places},
        ],
    }
    with open(out, "w") as f:
        json.dump(scene, f, separators=(",", ":"))
        f.write("\n")


if __name__ == "__main__":
    main()
