"""drt against Mitsuba 3 on the engine view of scenes/engine.json: time at equal samples and at equal noise.

Run from the source folder with the venv that `scripts/install-deps.sh --mitsuba` makes:
    .venv-mitsuba/bin/python scripts/mitsuba_compare.py [--rounds 5] [--threads 2] [--res 512] [--spp 16]
        [--variant llvm_ad_rgb] [--integrators direct,path] [--samplers independent,ldsampler] [--noise]
        [--ref-spp 1024] [--drt build/bin/drt-render] [--out-dir DIR]
The scene is the one drt renders: the glTF engine's triangles and shading normals (node transforms applied, one
mesh per material), the ground square, both rectangular lights (radiance = intensity / area, emitting along their
normal), the thin-lens camera (drt's `aperture` is the lens diameter) and the constant environment, which lights
the scene in both renderers. Materials are Mitsuba's `principled` BSDF: the glTF base colour, metallic and
roughness (drt renders glTF's metallic-roughness model; the two differ in the diffuse lobe, Disney's against
Lambert's), and for the ground the drt material's diffuse colour with a specular reflectance of `reflect` and the
Phong exponent's equivalent roughness, as scripts/cycles_engine.py maps it. 16 spp, box filter, linear RGB.

Integrators: Mitsuba's `direct` (light and BSDF samples at the first hit, combined by MIS: it traces no glossy
reflection paths, so it does less than drt) and `path` with max_depth 6 (five bounces like drt's --max-depth 5, but
every bounce, diffuse ones too: more than drt). drt's default is between them.

Timing: every Mitsuba configuration renders once untimed (the LLVM kernels are compiled and cached), then each round
runs one drt-render and one Mitsuba render of every configuration, interleaved; the medians and the ratios are
printed. drt's figure is its report's render seconds (the scene built, Embree's BVH too, before the clock starts);
Mitsuba's is mi.render() until the image is evaluated (its scene and BVH are built before).

--noise adds equal-noise figures: the RMSE of each renderer's 16-spp images (linear RGB, all pixels) against its
own converged image (drt-render at --ref-spp; Mitsuba's mean of --ref-spp / 64 renders of 64 spp with other
seeds), averaged over the timed rounds' seeds, and the efficiency 1 / (seconds x MSE): the time each renderer needs
for a given noise is proportional to seconds x MSE."""
import argparse
import json
import os
import statistics
import struct
import subprocess
import sys
import tempfile
import time

import numpy as np

try:
    import drjit as dr
    import mitsuba as mi
except ImportError:
    print("mitsuba_compare: no mitsuba in this Python (scripts/install-deps.sh --mitsuba makes .venv-mitsuba)",
          file=sys.stderr)
    sys.exit(2)

GLTF_COMPONENTS = {5121: np.uint8, 5123: np.uint16, 5125: np.uint32, 5126: np.float32}
GLTF_WIDTH = {"SCALAR": 1, "VEC2": 2, "VEC3": 3, "VEC4": 4, "MAT4": 16}


def read_glb(path):
    """The JSON and binary chunks of a .glb file."""
    data = open(path, "rb").read()
    if data[:4] != b"glTF":
        raise SystemExit(f"mitsuba_compare: {path}: not a binary glTF file")
    json_len = struct.unpack_from("<I", data, 12)[0]
    gltf = json.loads(data[20:20 + json_len])
    bin_start = 20 + json_len
    bin_len = struct.unpack_from("<I", data, bin_start)[0]
    return gltf, data[bin_start + 8:bin_start + 8 + bin_len]


def accessor(gltf, blob, index):
    """An accessor's elements as an (count, width) array."""
    a = gltf["accessors"][index]
    view = gltf["bufferViews"][a["bufferView"]]
    dtype = np.dtype(GLTF_COMPONENTS[a["componentType"]])
    width = GLTF_WIDTH[a["type"]]
    start = view.get("byteOffset", 0) + a.get("byteOffset", 0)
    stride = view.get("byteStride", dtype.itemsize * width)
    rows = np.ndarray((a["count"], width), dtype, blob, start, (stride, dtype.itemsize))
    return rows.astype(np.float32 if dtype == np.float32 else np.uint32)


def node_matrix(node):
    """A node's local transform (column-major matrix, or translation x rotation x scale)."""
    if "matrix" in node:
        return np.array(node["matrix"], np.float64).reshape(4, 4).T
    t = np.eye(4)
    t[:3, 3] = node.get("translation", [0, 0, 0])
    x, y, z, w = node.get("rotation", [0, 0, 0, 1])
    r = np.eye(4)
    r[:3, :3] = [[1 - 2 * (y * y + z * z), 2 * (x * y - z * w), 2 * (x * z + y * w)],
                 [2 * (x * y + z * w), 1 - 2 * (x * x + z * z), 2 * (y * z - x * w)],
                 [2 * (x * z - y * w), 2 * (y * z + x * w), 1 - 2 * (x * x + y * y)]]
    s = np.diag([*node.get("scale", [1, 1, 1]), 1])
    return t @ r @ s


def gltf_meshes(path):
    """The glTF file's triangles in world space, grouped by material: {material: (positions, normals, faces)}."""
    gltf, blob = read_glb(path)
    groups = {}

    def visit(index, parent):
        node = gltf["nodes"][index]
        world = parent @ node_matrix(node)
        normal_matrix = np.linalg.inv(world[:3, :3]).T
        for prim in gltf["meshes"][node["mesh"]]["primitives"] if "mesh" in node else []:
            if prim.get("mode", 4) != 4:
                continue
            p = accessor(gltf, blob, prim["attributes"]["POSITION"]).astype(np.float64)
            p = p @ world[:3, :3].T + world[:3, 3]
            n = accessor(gltf, blob, prim["attributes"]["NORMAL"]).astype(np.float64) @ normal_matrix.T
            n /= np.maximum(np.linalg.norm(n, axis=1, keepdims=True), 1e-30)
            idx = accessor(gltf, blob, prim["indices"]).reshape(-1, 3) if "indices" in prim else \
                np.arange(len(p), dtype=np.uint32).reshape(-1, 3)
            if np.linalg.det(world[:3, :3]) < 0:
                idx = idx[:, ::-1]
            groups.setdefault(prim.get("material", -1), []).append((p, n, idx))
        for child in node.get("children", []):
            visit(child, world)

    for root in gltf["scenes"][gltf.get("scene", 0)]["nodes"]:
        visit(root, np.eye(4))
    meshes = {}
    for material, parts in groups.items():
        offsets = np.cumsum([0] + [len(p) for p, _, _ in parts[:-1]])
        meshes[material] = (np.concatenate([p for p, _, _ in parts]), np.concatenate([n for _, n, _ in parts]),
                            np.concatenate([i + o for (_, _, i), o in zip(parts, offsets)]))
    return gltf.get("materials", []), meshes


def write_ply(path, positions, normals, faces):
    """A binary PLY with vertex normals."""
    header = (f"ply\nformat binary_little_endian 1.0\nelement vertex {len(positions)}\n"
              "property float x\nproperty float y\nproperty float z\n"
              "property float nx\nproperty float ny\nproperty float nz\n"
              f"element face {len(faces)}\nproperty list uchar uint vertex_indices\nend_header\n")
    vertices = np.hstack([positions, normals]).astype("<f4")
    rows = np.zeros(len(faces), dtype=[("n", "u1"), ("i", "<u4", 3)])
    rows["n"], rows["i"] = 3, faces
    with open(path, "wb") as f:
        f.write(header.encode())
        f.write(vertices.tobytes())
        f.write(rows.tobytes())


def rgb(c):
    return {"type": "rgb", "value": [float(x) for x in c]}


def square(center, normal, size):
    """Mitsuba's rectangle ([-1, 1]^2, normal +z) as a square of side `size` facing `normal`."""
    n = np.array(normal, np.float64)
    n /= np.linalg.norm(n)
    up = [0, 1, 0] if abs(n[1]) < 0.9 else [1, 0, 0]
    T = mi.ScalarTransform4f
    frame = T().look_at(origin=[float(x) for x in center], target=[float(x) for x in np.add(center, n)], up=up)
    return frame @ T().scale([size / 2, size / 2, 1])


def engine_scene(desc, mesh_dir, res, spp, sampler, integrator):
    """The engine view as a Mitsuba scene dictionary."""
    c = desc["camera"]
    scene = {
        "type": "scene",
        "integrator": {"type": integrator, **({"max_depth": 6} if integrator == "path" else {})},
        "sensor": {
            "type": "thinlens" if c.get("aperture", 0) > 0 else "perspective",
            "fov": c["fov"], "fov_axis": "y",
            "to_world": mi.ScalarTransform4f().look_at(origin=c["position"], target=c["target"], up=[0, 1, 0]),
            **({"aperture_radius": c["aperture"] / 2, "focus_distance": c["focus_distance"]}
               if c.get("aperture", 0) > 0 else {}),
            "sampler": {"type": sampler, "sample_count": spp},
            "film": {"type": "hdrfilm", "width": res, "height": res, "rfilter": {"type": "box"},
                     "pixel_format": "rgb"},
        },
        "environment": {"type": "constant", "radiance": rgb(desc["environment"]["color"])},
    }
    for i, light in enumerate(desc["lights"]):
        area = light["size"] ** 2
        scene[f"light{i}"] = {"type": "rectangle", "to_world": square(light["center"], light["normal"], light["size"]),
                              "emitter": {"type": "area", "radiance": rgb(np.array(light["intensity"]) / area)},
                              "bsdf": {"type": "diffuse", "reflectance": rgb([0, 0, 0])}}
    for o in desc["objects"]:
        if o["shape"] == "plane":
            m = desc["materials"][o["material"]]
            roughness = float(np.sqrt(np.sqrt(2.0 / (m["gloss_exponent"] + 2.0))))
            scene[o["name"]] = {"type": "rectangle", "to_world": square(o["center"], o["normal"], o["size"]),
                                "bsdf": {"type": "principled", "base_color": rgb(m["diffuse"]),
                                         "roughness": roughness, "specular": m["reflect"] / 0.08}}
        elif o["shape"] == "gltf":
            materials, meshes = gltf_meshes(o["file"])
            for k, (p, n, f) in meshes.items():
                path = os.path.join(mesh_dir, f"{o['name']}_{k + 1}.ply")
                write_ply(path, p, n, f)
                pbr = materials[k].get("pbrMetallicRoughness", {}) if k >= 0 else {}
                scene[f"{o['name']}_{k + 1}"] = {
                    "type": "ply", "filename": path, "face_normals": False,
                    "bsdf": {"type": "principled", "base_color": rgb(pbr.get("baseColorFactor", [1, 1, 1])[:3]),
                             "metallic": float(pbr.get("metallicFactor", 1.0)),
                             "roughness": float(pbr.get("roughnessFactor", 1.0))}}
        else:
            raise SystemExit(f"mitsuba_compare: object shape {o['shape']} is not mapped")
    return scene


def render_mitsuba(scene, spp, seed):
    t0 = time.perf_counter()
    img = mi.render(scene, spp=spp, seed=seed)
    dr.eval(img)
    dr.sync_thread()
    seconds = time.perf_counter() - t0
    return seconds, np.array(img, dtype=np.float64)[:, :, :3]


def render_drt(args, tmp, spp, seed, name):
    out, report = os.path.join(tmp, f"{name}.exr"), os.path.join(tmp, f"{name}.json")
    cmd = [args.drt, "scenes/engine.json", "--res", f"{args.res}x{args.res}", "--spp", str(spp),
           "--threads", str(args.threads), "-o", out, "--report", report, "--seed", str(seed)]
    run = subprocess.run(cmd, capture_output=True, text=True)
    if run.returncode != 0:
        raise SystemExit(f"mitsuba_compare: drt-render failed: {run.stderr.strip()}")
    seconds = json.load(open(report))["seconds"]["render"]
    return seconds, np.array(mi.Bitmap(out), dtype=np.float64)[:, :, :3]


def rmse(img, ref):
    return float(np.sqrt(np.mean((img - ref) ** 2)))


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--rounds", type=int, default=5)
    ap.add_argument("--threads", type=int, default=2)
    ap.add_argument("--res", type=int, default=512)
    ap.add_argument("--spp", type=int, default=16)
    ap.add_argument("--variant", default="llvm_ad_rgb")
    ap.add_argument("--integrators", default="direct,path")
    ap.add_argument("--samplers", default="independent,ldsampler")
    ap.add_argument("--noise", action="store_true", help="also RMSE against each renderer's converged image")
    ap.add_argument("--ref-spp", type=int, default=1024)
    ap.add_argument("--drt", default="build/bin/drt-render", help="the drt-render binary")
    ap.add_argument("--out-dir", default="", help="write the last round's images (EXR) and a JSON of the figures")
    args = ap.parse_args()
    if args.rounds < 1 or args.threads < 1 or args.res < 1 or args.spp < 1 or args.ref_spp < 64:
        ap.error("--rounds, --threads, --res and --spp must be >= 1 and --ref-spp >= 64")
    if not os.access(args.drt, os.X_OK) or not os.path.exists("scenes/engine.json"):
        raise SystemExit(f"mitsuba_compare: no {args.drt} or scenes/engine.json: build drt, run from the source folder")
    try:
        mi.set_variant(args.variant)
    except Exception as e:
        raise SystemExit(f"mitsuba_compare: variant {args.variant}: {e} (the llvm variants need libllvm19)")
    dr.set_thread_count(args.threads)
    desc = json.load(open("scenes/engine.json"))
    tmp = tempfile.mkdtemp(prefix="mitsuba_compare_")
    configs = [(i, s) for i in args.integrators.split(",") for s in args.samplers.split(",")]
    scenes = {cfg: mi.load_dict(engine_scene(desc, tmp, args.res, args.spp, cfg[1], cfg[0])) for cfg in configs}
    print(f"mitsuba_compare: Mitsuba {mi.__version__} {args.variant}, {args.threads} threads, "
          f"{args.res}x{args.res}, {args.spp} spp; configurations {configs}", flush=True)
    for cfg in configs:
        render_mitsuba(scenes[cfg], args.spp, 1000)  # compile and cache the kernels
    times = {"drt": []} | {cfg: [] for cfg in configs}
    images = {"drt": []} | {cfg: [] for cfg in configs}
    for r in range(args.rounds):
        t, img = render_drt(args, tmp, args.spp, r, "drt")
        times["drt"].append(t)
        images["drt"].append(img)
        for cfg in configs:
            t, img = render_mitsuba(scenes[cfg], args.spp, r)
            times[cfg].append(t)
            images[cfg].append(img)
        print(f"round {r + 1}: " + ", ".join(f"{name if name == 'drt' else '/'.join(name)} {ts[-1]:.3f} s"
                                             for name, ts in times.items()), flush=True)
    drt_median = statistics.median(times["drt"])
    figures = {"drt": {"seconds": drt_median, "mean": float(np.mean(images["drt"][-1]))}}
    for cfg in configs:
        m = statistics.median(times[cfg])
        figures["/".join(cfg)] = {"seconds": m, "drt_over_mitsuba": drt_median / m,
                                  "mean": float(np.mean(images[cfg][-1]))}
    if args.noise:
        _, drt_ref = render_drt(args, tmp, args.ref_spp, 999, "drt_ref")
        figures["drt"]["rmse"] = statistics.mean(rmse(img, drt_ref) for img in images["drt"])
        for cfg in configs:
            ref = np.zeros_like(drt_ref)
            for k in range(args.ref_spp // 64):
                ref += render_mitsuba(scenes[cfg], 64, 5000 + k)[1]
            ref /= args.ref_spp // 64
            f = figures["/".join(cfg)]
            f["rmse"] = statistics.mean(rmse(img, ref) for img in images[cfg])
            # Time to a given noise is proportional to seconds x MSE: drt's over Mitsuba's.
            f["equal_noise_drt_over_mitsuba"] = (drt_median * figures["drt"]["rmse"] ** 2) / (f["seconds"] * f["rmse"] ** 2)
    print(f"medians of {args.rounds} rounds:")
    for name, f in figures.items():
        line = f"  {name:24s} {f['seconds']:.3f} s, mean {f['mean']:.4f}"
        if "drt_over_mitsuba" in f:
            line += f", drt / this {f['drt_over_mitsuba']:.2f}x"
        if "rmse" in f:
            line += f", RMSE {f['rmse']:.5f}"
        if "equal_noise_drt_over_mitsuba" in f:
            line += f", drt / this at equal noise {f['equal_noise_drt_over_mitsuba']:.2f}x"
        print(line)
    if args.out_dir:
        os.makedirs(args.out_dir, exist_ok=True)
        for name, imgs in images.items():
            label = name if name == "drt" else "mitsuba-" + "-".join(name)
            mi.Bitmap(imgs[-1].astype(np.float32)).write(os.path.join(args.out_dir, f"{label}.exr"))
        json.dump({"variant": args.variant, "threads": args.threads, "res": args.res, "spp": args.spp,
                   "rounds": args.rounds, "figures": figures}, open(os.path.join(args.out_dir, "figures.json"), "w"),
                  indent=1)


if __name__ == "__main__":
    main()
