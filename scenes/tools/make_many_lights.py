#!/usr/bin/env python3
"""Writes scenes/many-lights.json: a gallery of 48 objects, each of its own material, under 42 lights of
every kind (rectangles, some visible, points, spots and two distant lights), the bench's scene for the
paths that the two-light, few-material benchmark scenes never take.

Usage: scenes/tools/make_many_lights.py [OUT] (default scenes/many-lights.json). Deterministic."""
import json
import math
import random
import sys

rng = random.Random(20261216)


def material(k):
    """Material k of 48: diffuse, highlights, glossy and mirror metals, and glass, in turn."""
    hue = k / 48.0
    base = [0.25 + 0.6 * (0.5 + 0.5 * math.cos(2 * math.pi * (hue + s))) for s in (0.0, 1 / 3, 2 / 3)]
    kind = k % 6
    if kind == 0:
        return {"diffuse": base}
    if kind == 1:
        return {"diffuse": base, "specular": 0.25, "phong_exponent": 32 + 8 * k}
    if kind == 2:
        return {"diffuse": [0.6 * c for c in base], "reflect": 0.08, "gloss_exponent": 60 + 10 * k}
    if kind == 3:
        return {"diffuse": [0.1 * c for c in base], "reflect": [0.9 * c for c in base], "gloss_exponent": 200 + 20 * k}
    if kind == 4:
        return {"diffuse": [0.05, 0.05, 0.05], "reflect": 0.85, "gloss_exponent": 0}
    return {"type": "dielectric", "ior": 1.4 + 0.01 * k, "absorption": [0.2 * (1 - c) for c in base]}


def main(out):
    materials = {f"m{k:02d}": material(k) for k in range(48)}
    materials["floor"] = {"diffuse": [0.45, 0.43, 0.4], "reflect": 0.03, "gloss_exponent": 40}
    materials["wall"] = {"diffuse": [0.6, 0.6, 0.62]}
    objects = [
        {"name": "floor", "shape": "plane", "material": "floor", "center": [0, 0, 0], "normal": [0, 1, 0], "size": 40},
        {"name": "back", "shape": "quad", "material": "wall",
         "vertices": [[-20, 0, 12], [-20, 12, 12], [20, 12, 12], [20, 0, 12]]},
    ]
    # 48 objects on an 8 x 6 grid: spheres and boxes, each with its own material. The boxes sink a
    # millimetre into the floor: a glass box's bottom face on the floor's plane would put two surfaces
    # at the same distance along a ray inside it, and which of the two Embree reports depends on its
    # traversal (8- or 16-wide, coherent or not), so the image would depend on the query kernel. (A
    # millimetre above the floor instead, the air gap's paths were touchy: packet and naive renders
    # parted by 0.01 in one of 262,144 pixels.)
    for k in range(48):
        gx, gz = k % 8, k // 8
        x, z = -8.75 + 2.5 * gx, -4.0 + 2.6 * gz
        name = f"m{k:02d}"
        if (gx + gz) % 3 == 2:
            h = 0.6 + 0.8 * rng.random()
            objects.append({"name": f"box{k}", "shape": "box", "material": name,
                            "min": [x - 0.55, -0.001, z - 0.55], "max": [x + 0.55, h, z + 0.55]})
        else:
            r = 0.5 + 0.25 * rng.random()
            objects.append({"name": f"sphere{k}", "shape": "sphere", "material": name,
                            "center": [x, r, z], "radius": r, "segments": 32})
    lights = []
    # 24 rectangles over the rows, every third one visible.
    for k in range(24):
        x, z = -9.0 + 18.0 * (k % 8) / 7.0, -3.0 + 4.5 * (k // 8)
        lights.append({"type": "rect", "center": [x, 5.5 + 0.3 * (k % 3), z], "normal": [0, -1, 0],
                       "size": [0.6 + 0.1 * (k % 4), 0.5], "visible": k % 3 == 0,
                       "intensity": [5.0 + 1.0 * (k % 5), 4.4 + 0.6 * (k % 3), 3.6 + 0.8 * (k % 2)]})
    # 10 points, low among the objects.
    for k in range(10):
        lights.append({"type": "point", "center": [-9 + 2 * k, 1.6 + 0.2 * (k % 3), -5.5 + 1.3 * (k % 4) * 3],
                       "intensity": [0.5 + 0.1 * (k % 3), 0.45, 0.6 - 0.05 * (k % 4)]})
    # 6 spots from the back wall toward the floor.
    for k in range(6):
        x = -8 + 3.2 * k
        lights.append({"type": "spot", "center": [x, 6.0, 10.5], "direction": [0.1 * (k - 2.5), -0.8, -1.0],
                       "inner_angle": 12 + 2 * k, "outer_angle": 22 + 2 * k, "intensity": [6, 5.5, 5]})
    # 2 dim distant lights (a moon and a blue fill).
    lights.append({"type": "distant", "direction": [0.3, -1.0, 0.4], "angular_diameter": 0.53,
                   "intensity": [0.08, 0.08, 0.1]})
    lights.append({"type": "distant", "direction": [-0.5, -0.6, -0.2], "angular_diameter": 2.0,
                   "intensity": [0.03, 0.04, 0.07]})
    scene = {
        "camera": {"position": [0, 7.5, -15], "target": [0, 0.8, 1.5], "up": [0, 1, 0], "fov": 50,
                   "aperture": 0.05, "focus_distance": 16.5, "shutter_open": 0, "shutter_close": 0},
        "environment": {"color": [0.02, 0.025, 0.04]},
        "materials": materials,
        "lights": lights,
        "objects": objects,
    }
    assert len(lights) >= 40 and len(materials) >= 48
    with open(out, "w") as f:
        json.dump(scene, f, indent=1)
        f.write("\n")


if __name__ == "__main__":
    main(sys.argv[1] if len(sys.argv) > 1 else "scenes/many-lights.json")
