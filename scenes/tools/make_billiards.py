#!/usr/bin/env python3
"""Writes scenes/billiards.json: a pool hall after Figure 1 of the paper, with a break shot from a small
deterministic 2D billiard simulation (elastic ball-ball and cushion collisions, rolling friction) baked
to one keyframe per frame. Run from anywhere; the output is deterministic (no randomness, fixed steps)."""
import json
import math
import os
import struct
import zlib

FRAMES, FPS = 200, 30
R = 0.028575                     # ball radius (57.15 mm balls)
TABLE_W, TABLE_H = 2.54, 1.27    # playing surface, x along the length, z across
SURFACE_Y = 0.80
MU_ROLL = 0.12                   # rolling deceleration, m/s^2
E_BALL, E_CUSHION = 0.96, 0.78   # restitution
POCKET_R = 0.06
DT = 1.0 / (FPS * 40)            # 40 simulation steps per frame


# 3x5 bitmap digits, rows top to bottom.
DIGITS = {
    "0": ["111", "101", "101", "101", "111"], "1": ["010", "110", "010", "010", "111"],
    "2": ["111", "001", "111", "100", "111"], "3": ["111", "001", "111", "001", "111"],
    "4": ["101", "101", "111", "001", "001"], "5": ["111", "100", "111", "001", "111"],
    "6": ["111", "100", "111", "101", "111"], "7": ["111", "001", "010", "010", "010"],
    "8": ["111", "101", "111", "101", "111"], "9": ["111", "101", "111", "001", "111"],
}
TEX_W, TEX_H = 256, 128


def write_png(path, width, height, pixels):
    """pixels: rows of (r, g, b) bytes, top row first. 8-bit RGB, no external library."""
    raw = b"".join(b"\x00" + bytes(v for px in row for v in px) for row in pixels)
    def chunk(tag, data):
        return struct.pack(">I", len(data)) + tag + data + struct.pack(">I", zlib.crc32(tag + data) & 0xffffffff)
    png = b"\x89PNG\r\n\x1a\n" + chunk(b"IHDR", struct.pack(">IIBBBBB", width, height, 8, 2, 0, 0, 0))
    png += chunk(b"IDAT", zlib.compress(raw, 9)) + chunk(b"IEND", b"")
    with open(path, "wb") as fh:
        fh.write(png)


def srgb_byte(c):
    c = min(max(c, 0.0), 1.0)
    s = 12.92 * c if c <= 0.0031308 else 1.055 * c ** (1 / 2.4) - 0.055
    return int(round(s * 255))


def ball_texture(k, color):
    """Lat-long texture of ball k, as drt's textured sphere maps it (u = longitude / 2 pi from +x
    toward +z, v = colatitude / pi from +y): solids 1-8 in their colour, stripes 9-15 white with a
    band, each with its number in a white disc facing +z and -z; the cue ball white with red dots."""
    white, red = (0.85, 0.85, 0.8), (0.6, 0.03, 0.03)
    label = str(k)
    rows = []
    for j in range(TEX_H):
        theta = math.pi * (j + 0.5) / TEX_H
        row = []
        for i in range(TEX_W):
            phi = 2 * math.pi * (i + 0.5) / TEX_W
            d = (math.sin(theta) * math.cos(phi), math.cos(theta), math.sin(theta) * math.sin(phi))
            c = color if (k <= 8 or abs(d[1]) < 0.45) else white
            if k == 0:
                c = white
                # Four red dots on the equator and two at the poles show the cue ball's spin.
                for axis in ((1, 0, 0), (-1, 0, 0), (0, 0, 1), (0, 0, -1), (0, 1, 0), (0, -1, 0)):
                    if sum(a * b for a, b in zip(d, axis)) > math.cos(0.18):
                        c = red
            else:
                for side in (1, -1):
                    cz = d[2] * side
                    if cz > math.cos(0.42):
                        c = white
                        # The number in the disc's tangent plane (x to the viewer's right, y up).
                        x, y = d[0] * side, d[1]
                        gx = (x + 0.04 * (len(label) * 4 - 1)) / 0.08
                        gy = (0.2 - y) / 0.08
                        col, r = int(math.floor(gx)), int(math.floor(gy))
                        if 0 <= r < 5 and 0 <= col < 4 * len(label):
                            digit, dc = divmod(col, 4)
                            if dc < 3 and DIGITS[label[digit]][r][dc] == "1":
                                c = (0.03, 0.03, 0.03)
            row.append(tuple(srgb_byte(v) for v in c))
        rows.append(row)
    return rows


def simulate():
    """Returns per-frame (x, z, quaternion w,x,y,z, visible) for the 16 balls."""
    # Rack: apex on the foot spot, 5 rows toward +x; cue ball on the head string.
    foot_x = TABLE_W / 4
    pos, vel = [[-TABLE_W / 4, 0.0]], [[7.5, 0.012]]
    for row in range(5):
        for k in range(row + 1):
            pos.append([foot_x + row * R * math.sqrt(3) * 1.0005, (k - row / 2) * 2 * R * 1.0005])
            vel.append([0.0, 0.0])
    quat = [[1.0, 0.0, 0.0, 0.0] for _ in pos]
    alive = [True] * len(pos)
    pockets = [(sx * TABLE_W / 2, sz * TABLE_H / 2) for sx in (-1, 0, 1) for sz in (-1, 1)]
    frames = []
    steps_per_frame = round(1.0 / (FPS * DT))
    for f in range(FRAMES):
        frames.append([(p[0], p[1], tuple(q), a) for p, q, a in zip(pos, quat, alive)])
        for _ in range(steps_per_frame):
            n = len(pos)
            for i in range(n):
                if not alive[i]:
                    continue
                vx, vz = vel[i]
                speed = math.hypot(vx, vz)
                if speed > 0:
                    # Rolling friction, then rolling rotation about the axis up x v.
                    ns = max(0.0, speed - MU_ROLL * DT)
                    vel[i] = [vx * ns / speed, vz * ns / speed]
                    d = ns * DT
                    ax, az = vz / speed, -vx / speed
                    h = 0.5 * d / R
                    s, c = math.sin(h), math.cos(h)
                    w0, x0, y0, z0 = quat[i]
                    # q = rot(axis, d/R) * q
                    qw, qx, qy, qz = c, ax * s, 0.0, az * s
                    quat[i] = [qw * w0 - qx * x0 - qy * y0 - qz * z0, qw * x0 + qx * w0 + qy * z0 - qz * y0,
                               qw * y0 - qx * z0 + qy * w0 + qz * x0, qw * z0 + qx * y0 - qy * x0 + qz * w0]
                pos[i][0] += vel[i][0] * DT
                pos[i][1] += vel[i][1] * DT
                # Pockets swallow balls; cushions reflect them.
                for px, pz in pockets:
                    if math.hypot(pos[i][0] - px, pos[i][1] - pz) < POCKET_R:
                        alive[i] = False
                        vel[i] = [0.0, 0.0]
                        pos[i] = [px, pz]
                if not alive[i]:
                    continue
                for axis, half in ((0, TABLE_W / 2), (1, TABLE_H / 2)):
                    if abs(pos[i][axis]) > half - R:
                        pos[i][axis] = math.copysign(half - R, pos[i][axis])
                        vel[i][axis] = -vel[i][axis] * E_CUSHION
            for i in range(n):
                for j in range(i + 1, n):
                    if not (alive[i] and alive[j]):
                        continue
                    dx, dz = pos[j][0] - pos[i][0], pos[j][1] - pos[i][1]
                    dist = math.hypot(dx, dz)
                    if dist >= 2 * R or dist == 0:
                        continue
                    nx, nz = dx / dist, dz / dist
                    rel = (vel[i][0] - vel[j][0]) * nx + (vel[i][1] - vel[j][1]) * nz
                    if rel > 0:
                        # Equal masses: exchange the normal components (with restitution).
                        imp = 0.5 * (1 + E_BALL) * rel
                        vel[i][0] -= imp * nx; vel[i][1] -= imp * nz
                        vel[j][0] += imp * nx; vel[j][1] += imp * nz
                    push = 0.5 * (2 * R - dist)
                    pos[i][0] -= push * nx; pos[i][1] -= push * nz
                    pos[j][0] += push * nx; pos[j][1] += push * nz
    return frames


def quat_to_axis_angle(q):
    w, x, y, z = q
    w = max(-1.0, min(1.0, w))
    angle = 2 * math.acos(w)
    s = math.sqrt(max(0.0, 1 - w * w))
    if s < 1e-8:
        return [0.0, 1.0, 0.0, 0.0]
    return [x / s, y / s, z / s, math.degrees(angle)]


def r6(v):
    return round(v, 6)


def box(name, lo, hi, material):
    return {"name": name, "shape": "box", "min": [r6(v) for v in lo], "max": [r6(v) for v in hi], "material": material}


def lathe(name, profile, center, segments, material):
    return {"name": name, "shape": "lathe", "profile": [[r6(a), r6(b)] for a, b in profile],
            "center": [r6(v) for v in center], "segments": segments, "material": material}


def turned_leg(height, r0, r1, points):
    """A turned table or chair leg: radius oscillating between r0 and r1 up its height."""
    prof = [(0.0, 0.0)]
    for k in range(points):
        t = k / (points - 1)
        prof.append((r0 + (r1 - r0) * (0.5 + 0.5 * math.sin(t * math.pi * 5)) * (1 - 0.3 * t), t * height))
    prof.append((0.0, height))
    return prof


def main():
    objects, mats = [], {
        "floor": {"diffuse": [0.35, 0.22, 0.12], "reflect": 0.04, "gloss_exponent": 80},
        "wall": {"diffuse": [0.55, 0.5, 0.42]},
        "ceiling": {"diffuse": [0.6, 0.6, 0.6]},
        "cloth": {"diffuse": [0.05, 0.35, 0.12]},
        "wood": {"diffuse": [0.3, 0.14, 0.06], "specular": 0.15, "phong_exponent": 60, "reflect": 0.05, "gloss_exponent": 300},
        "cushion": {"diffuse": [0.04, 0.3, 0.1]},
        "pocket": {"diffuse": [0.02, 0.02, 0.02]},
        "brass": {"diffuse": [0.25, 0.18, 0.05], "reflect": [0.8, 0.6, 0.25], "gloss_exponent": 200},
        "lampshade": {"diffuse": [0.08, 0.25, 0.1], "specular": 0.3, "phong_exponent": 80},
        "glass": {"type": "dielectric", "ior": 1.5, "absorption": [0.6, 0.25, 0.2]},
        "leather": {"diffuse": [0.25, 0.05, 0.04], "specular": 0.1, "phong_exponent": 20},
    }
    ball_colors = [[0.9, 0.9, 0.85], [0.85, 0.7, 0.05], [0.05, 0.1, 0.6], [0.7, 0.05, 0.05], [0.3, 0.05, 0.45],
                   [0.9, 0.35, 0.02], [0.02, 0.35, 0.1], [0.4, 0.05, 0.05], [0.02, 0.02, 0.02]]
    tex_dir = os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "textures")
    os.makedirs(tex_dir, exist_ok=True)
    for k in range(16):
        # Stripes share the solids' colours (ball 9 is yellow like 1, ...).
        c = ball_colors[k] if k < 9 else ball_colors[k - 8]
        write_png(os.path.join(tex_dir, f"ball{k}.png"), TEX_W, TEX_H, ball_texture(k, c))
        mats[f"ball{k}"] = {"diffuse": 1.0, "texture": f"textures/ball{k}.png", "specular": 0.4, "phong_exponent": 300,
                            "reflect": 0.05, "gloss_exponent": 2048}

    # Room: 10 x 3.4 x 8 m.
    X, Y, Z = 5.0, 3.4, 4.0
    objects.append({"name": "floor", "shape": "quad", "material": "floor", "vertices": [[-X, 0, -Z], [-X, 0, Z], [X, 0, Z], [X, 0, -Z]]})
    objects.append({"name": "ceiling", "shape": "quad", "material": "ceiling", "vertices": [[-X, Y, -Z], [X, Y, -Z], [X, Y, Z], [-X, Y, Z]]})
    objects.append({"name": "wall_back", "shape": "quad", "material": "wall", "vertices": [[-X, 0, -Z], [X, 0, -Z], [X, Y, -Z], [-X, Y, -Z]]})
    objects.append({"name": "wall_front", "shape": "quad", "material": "wall", "vertices": [[-X, 0, Z], [-X, Y, Z], [X, Y, Z], [X, 0, Z]]})
    objects.append({"name": "wall_left", "shape": "quad", "material": "wall", "vertices": [[-X, 0, -Z], [-X, Y, -Z], [-X, Y, Z], [-X, 0, Z]]})
    objects.append({"name": "wall_right", "shape": "quad", "material": "wall", "vertices": [[X, 0, -Z], [X, 0, Z], [X, Y, Z], [X, Y, -Z]]})

    # Table: cloth, rails, cushions, frame, turned legs, pockets.
    w2, h2, y = TABLE_W / 2, TABLE_H / 2, SURFACE_Y
    objects.append({"name": "cloth", "shape": "quad", "material": "cloth",
                    "vertices": [[-w2, y, -h2], [-w2, y, h2], [w2, y, h2], [w2, y, -h2]]})
    cw, ch = 0.05, 0.04
    objects += [box("cushion_n", [-w2, y, -h2 - cw], [w2, y + ch, -h2], "cushion"),
                box("cushion_s", [-w2, y, h2], [w2, y + ch, h2 + cw], "cushion"),
                box("cushion_w", [-w2 - cw, y, -h2], [-w2, y + ch, h2], "cushion"),
                box("cushion_e", [w2, y, -h2], [w2 + cw, y + ch, h2], "cushion")]
    rw = 0.15
    objects += [box("rail_n", [-w2 - cw - rw, y - 0.12, -h2 - cw - rw], [w2 + cw + rw, y + ch + 0.01, -h2 - cw], "wood"),
                box("rail_s", [-w2 - cw - rw, y - 0.12, h2 + cw], [w2 + cw + rw, y + ch + 0.01, h2 + cw + rw], "wood"),
                box("rail_w", [-w2 - cw - rw, y - 0.12, -h2 - cw], [-w2 - cw, y + ch + 0.01, h2 + cw], "wood"),
                box("rail_e", [w2 + cw, y - 0.12, -h2 - cw], [w2 + cw + rw, y + ch + 0.01, h2 + cw], "wood"),
                box("frame", [-w2, y - 0.25, -h2], [w2, y - 0.01, h2], "wood")]
    for k, (lx, lz) in enumerate([(-1, -1), (-1, 1), (1, -1), (1, 1), (0, -1), (0, 1)]):
        if lx != 0:
            objects.append(lathe(f"leg{k}", turned_leg(y - 0.25, 0.06, 0.11, 62),
                                 [lx * (w2 - 0.1), 0, lz * (h2 - 0.1)], 96, "wood"))
    for k, (px, pz) in enumerate([(sx * w2, sz * h2) for sx in (-1, 0, 1) for sz in (-1, 1)]):
        prof = [(0.0, y - 0.16)] + [(0.06 + 0.012 * math.sin(t * math.pi / 15), y - 0.16 + 0.17 * t / 15) for t in range(16)]
        objects.append(lathe(f"pocket{k}", prof, [px, 0, pz], 96, "pocket"))

    # Lamp over the table: a shade and the rectangular light under it.
    objects.append(box("lampshade", [-0.9, 1.75, -0.3], [0.9, 1.85, 0.3], "lampshade"))
    objects.append(lathe("lamp_rod_a", [(0.0, 1.85), (0.008, 1.85), (0.008, Y), (0.0, Y)], [-0.6, 0, 0], 24, "brass"))
    objects.append(lathe("lamp_rod_b", [(0.0, 1.85), (0.008, 1.85), (0.008, Y), (0.0, Y)], [0.6, 0, 0], 24, "brass"))

    # Cue rack with cues on the back wall.
    objects.append(box("cue_rack", [-1.2, 0.5, -Z], [1.2, 2.2, -Z + 0.06], "wood"))
    for k in range(10):
        prof = [(0.0, 0.0)] + [(0.0065 + 0.0055 * (1 - t / 29), 1.47 * t / 29) for t in range(30)] + [(0.0, 1.47)]
        objects.append(lathe(f"cue{k}", prof, [-1.0 + 0.22 * k, 0.6, -Z + 0.1], 64, "wood"))

    # Chairs along the front wall.
    for k in range(4):
        cx = -3.0 + 2.0 * k
        cz = Z - 0.7
        objects.append(box(f"chair{k}_seat", [cx - 0.25, 0.45, cz - 0.25], [cx + 0.25, 0.5, cz + 0.25], "leather"))
        objects.append(box(f"chair{k}_back", [cx - 0.25, 0.5, cz + 0.2], [cx + 0.25, 1.0, cz + 0.25], "leather"))
        for j, (dx, dz) in enumerate([(-1, -1), (-1, 1), (1, -1), (1, 1)]):
            objects.append(lathe(f"chair{k}_leg{j}", turned_leg(0.45, 0.015, 0.025, 30),
                                 [cx + dx * 0.21, 0, cz + dz * 0.21], 48, "wood"))

    # Two turned columns in the room corners carry most of the static triangles, as the paper's hall does.
    for k, cx in enumerate([-X + 0.4, X - 0.4]):
        prof = [(0.0, 0.0)] + [(0.16 + 0.03 * math.sin(t * 0.45) + 0.02 * math.sin(t * 1.7), Y * t / 125) for t in range(126)] + [(0.0, Y)]
        objects.append(lathe(f"column{k}", prof, [cx, 0, -Z + 0.4], 224, "wood"))

    # Side table with the glass ashtray.
    objects.append(box("side_table", [2.2, 0.0, -1.6], [2.8, 0.7, -1.0], "wood"))
    ashtray = [(0.0, 0.70), (0.07, 0.70), (0.075, 0.705), (0.075, 0.735), (0.07, 0.74), (0.062, 0.74),
               (0.058, 0.735), (0.05, 0.718), (0.0, 0.715)]
    # 1 mm above the table top: coincident faces would make the nearest hit a tie between the two.
    objects.append(lathe("ashtray", ashtray, [2.5, 0.001, -1.3], 160, "glass"))

    # Balls, keyed per frame from the simulation.
    sim = simulate()
    for b in range(16):
        keys = []
        for f, state in enumerate(sim):
            x, z, q, alive = state[b]
            keys.append({"frame": f, "translate": [r6(x), r6(y + R if alive else y - 0.3), r6(z)],
                         "rotate": [r6(v) for v in quat_to_axis_angle(q)]})
        objects.append({"name": f"ball{b}", "shape": "sphere", "center": [0, 0, 0], "radius": R, "segments": 32,
                        "material": f"ball{b}", "keyframes": keys})

    path = []
    for f, (angle, dist, height, tx) in enumerate([(200, 3.6, 2.2, 0.0), (230, 3.0, 1.7, 0.3), (260, 2.4, 1.4, 0.5),
                                                    (290, 2.2, 1.3, 0.6), (320, 2.6, 1.5, 0.4), (350, 3.2, 1.9, 0.0),
                                                    (380, 3.6, 2.2, -0.2), (400, 3.8, 2.4, -0.3), (410, 3.9, 2.5, -0.3)]):
        a = math.radians(angle)
        path.append({"frame": min(FRAMES - 1, f * 25), "position": [r6(tx + dist * math.cos(a)), height, r6(dist * math.sin(a))],
                     "target": [r6(tx), SURFACE_Y, 0.0]})
    scene = {
        "animation": {"frames": FRAMES, "fps": FPS, "shutter": 0.5},
        "camera": {"position": path[0]["position"], "target": path[0]["target"], "fov": 45, "aperture": 0.02,
                   "focus_distance": 3.3, "path": path},
        "environment": {"color": [0.05, 0.05, 0.06], "lights": False},  # a closed room: it lights nothing
        "materials": mats,
        "lights": [{"center": [0, 1.74, 0], "normal": [0, -1, 0], "size": [1.6, 0.5], "intensity": [14, 12.5, 10]},
                   {"center": [0, Y - 0.02, 2.0], "normal": [0, -1, 0], "size": 0.6, "intensity": [3, 3, 3]}],
        "objects": objects,
        # Cigarette smoke rising from the ashtray (paper section 3.6), drifting upward with time.
        "volumes": [{"type": "smoke", "box": {"min": [2.32, 0.74, -1.48], "max": [2.68, 1.85, -1.12]},
                     "sigma_t": 9.0, "albedo": [0.85, 0.85, 0.88], "noise": 0.45, "noise_scale": 5.0,
                     "drift": [0.05, 0.5, 0.0], "falloff": 0.7, "steps": 200, "seed": 7}],
    }
    out = os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "billiards.json")
    with open(out, "w") as fh:
        json.dump(scene, fh, separators=(",", ":"))
        fh.write("\n")


if __name__ == "__main__":
    main()
