"""The engine view of scenes/engine.json in Blender Cycles (CPU, Embree), timed: the comparison of issue 8.

Run from the source folder:
    blender -b --factory-startup -P scripts/cycles_engine.py -- [--res 512] [--spp 16] [--threads 2] [--runs 3]
        [--out cycles.png]
It builds the same view as drt-render scenes/engine.json: the glTF engine, the ground plane, both rectangular
lights, the camera with its lens, the background colour; 16 samples per pixel, a box pixel filter, no denoising or
adaptive sampling, and light paths like drt's (direct light at every hit, glossy reflection up to 5 bounces, no
diffuse bounces). Blender's glTF importer turns glTF's y-up into z-up: (x, y, z) -> (x, -z, y). Light power is set
so that the lights' radiance matches drt's (intensity = radiance x area); brightness is not what is compared.
Prints one line per run: the seconds of bpy.ops.render.render() (the first with scene sync and BVH build, later ones
with persistent data: path tracing only)."""
import json
import math
import os
import sys
import time

import bpy
import numpy
from mathutils import Vector

# Debian 12's Blender 3.4 glTF importer still uses numpy.bool, which Debian's numpy 1.24 no longer has.
if "bool" not in numpy.__dict__:
    numpy.bool = bool

args = sys.argv[sys.argv.index("--") + 1:] if "--" in sys.argv else []


def option(name, default):
    return type(default)(args[args.index(name) + 1]) if name in args else default


res, spp, threads, runs = option("--res", 512), option("--spp", 16), option("--threads", 2), option("--runs", 3)
out = option("--out", "")
scene_file = os.path.join(os.getcwd(), "scenes", "engine.json")
desc = json.load(open(scene_file))


def zup(v):
    return Vector((v[0], -v[2], v[1]))


bpy.ops.wm.read_factory_settings(use_empty=True)
scene = bpy.context.scene
for o in desc["objects"]:
    if o["shape"] == "gltf":
        bpy.ops.import_scene.gltf(filepath=o["file"])
    elif o["shape"] == "plane":
        bpy.ops.mesh.primitive_plane_add(size=o["size"], location=zup(o["center"]))
        plane = bpy.context.active_object
        m = desc["materials"][o["material"]]
        mat = bpy.data.materials.new("ground")
        mat.use_nodes = True
        bsdf = mat.node_tree.nodes["Principled BSDF"]
        bsdf.inputs["Base Color"].default_value = (*m["diffuse"], 1.0)
        # drt's Phong gloss exponent n as a microfacet roughness: Beckmann alpha = sqrt(2 / (n + 2)) = roughness^2.
        bsdf.inputs["Roughness"].default_value = math.sqrt(math.sqrt(2.0 / (m["gloss_exponent"] + 2.0)))
        bsdf.inputs["Specular"].default_value = m["reflect"] / 0.08  # Principled: F0 = 0.08 specular
        plane.data.materials.append(mat)

for i, l in enumerate(desc["lights"]):
    data = bpy.data.lights.new(f"light{i}", type="AREA")
    data.shape = "SQUARE"
    data.size = l["size"]
    intensity = l["intensity"]
    peak = max(intensity)
    data.color = tuple(c / peak for c in intensity)
    # drt: radiance = intensity / area. Cycles: an area light of power P has radiance P / (pi area) (one-sided).
    data.energy = math.pi * peak
    light = bpy.data.objects.new(f"light{i}", data)
    light.location = zup(l["center"])
    light.rotation_euler = zup(l["normal"]).to_track_quat("-Z", "Y").to_euler()
    scene.collection.objects.link(light)

c = desc["camera"]
cam_data = bpy.data.cameras.new("camera")
cam_data.sensor_fit = "VERTICAL"
cam_data.angle = math.radians(c["fov"])
cam_data.clip_end = 1e5
if c.get("aperture", 0) > 0:
    cam_data.dof.use_dof = True
    cam_data.dof.focus_distance = c["focus_distance"]
    # Cycles' lens diameter in scene units is focal length (mm) x 1e-3 / f-stop.
    cam_data.dof.aperture_fstop = cam_data.lens * 1e-3 / c["aperture"]
cam = bpy.data.objects.new("camera", cam_data)
cam.location = zup(c["position"])
cam.rotation_euler = (zup(c["target"]) - zup(c["position"])).to_track_quat("-Z", "Y").to_euler()
scene.collection.objects.link(cam)
scene.camera = cam

world = bpy.data.worlds.new("world")
world.use_nodes = True
world.node_tree.nodes["Background"].inputs["Color"].default_value = (*desc["environment"]["color"], 1.0)
scene.world = world

scene.render.engine = "CYCLES"
scene.cycles.device = "CPU"
scene.cycles.samples = spp
scene.cycles.use_adaptive_sampling = False
scene.cycles.use_denoising = False
scene.cycles.pixel_filter_type = "BOX"
scene.cycles.filter_width = 1.0
scene.cycles.max_bounces = 5
scene.cycles.diffuse_bounces = 0
scene.cycles.glossy_bounces = 5
scene.cycles.transmission_bounces = 0
scene.cycles.volume_bounces = 0
scene.cycles.transparent_max_bounces = 0
scene.render.resolution_x = scene.render.resolution_y = res
scene.render.resolution_percentage = 100
scene.render.threads_mode = "FIXED"
scene.render.threads = threads
scene.render.use_persistent_data = True
scene.render.image_settings.file_format = "PNG"
print(f"cycles_engine: f-stop {cam_data.dof.aperture_fstop:.6g}, {len(bpy.data.objects)} objects, "
      f"{sum(len(o.data.polygons) for o in bpy.data.objects if o.type == 'MESH')} polygons")
if out:
    scene.render.filepath = os.path.abspath(out)
for run in range(runs):
    t0 = time.perf_counter()
    bpy.ops.render.render(write_still=bool(out) and run == runs - 1)
    print(f"cycles_engine: run {run + 1}: {time.perf_counter() - t0:.3f} s{' (with sync and BVH build)' if run == 0 else ''}")
