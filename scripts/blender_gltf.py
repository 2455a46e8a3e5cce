# Blender side of scripts/blender_compare.sh (run inside Blender: blender -b --factory-startup -P this -- ...).
#   --make DIR [--res N] [--spp N] [--bounces N]: builds a small scene (grey floor, cube, sphere, a 1000 W point light, a camera;
#       the factory world), exports it with Blender's glTF exporter to DIR/scene.gltf and renders it with Cycles
#       (CPU, its default light paths, no denoising, linear) to DIR/cycles.exr.
#   --compare A.exr B.exr: prints the mean luminance of each, their ratio B / A and the pixels' correlation.
import sys

import bpy
import numpy as np


def args():
    a = sys.argv[sys.argv.index("--") + 1:] if "--" in sys.argv else []
    opts = {"res": 256, "spp": 1024, "bounces": 4}
    i = 0
    while i < len(a):
        if a[i] == "--make":
            opts["make"] = a[i + 1]
            i += 2
        elif a[i] == "--compare":
            opts["compare"] = (a[i + 1], a[i + 2])
            i += 3
        elif a[i] in ("--res", "--spp", "--bounces"):
            opts[a[i][2:]] = int(a[i + 1])
            i += 2
        else:
            raise SystemExit("blender_gltf: unknown argument " + a[i])
    return opts


def material(name, color, roughness):
    m = bpy.data.materials.new(name)
    m.use_nodes = True
    p = m.node_tree.nodes["Principled BSDF"]
    p.inputs["Base Color"].default_value = (*color, 1.0)
    p.inputs["Roughness"].default_value = roughness
    return m


def make(out, res, spp, bounces):
    bpy.ops.wm.read_factory_settings(use_empty=True)
    scene = bpy.context.scene
    scene.world = bpy.data.worlds.new("World")  # Blender's default world colour, linear 0.0509
    scene.world.color = (0.050876, 0.050876, 0.050876)
    bpy.ops.mesh.primitive_plane_add(size=10, location=(0, 0, 0))
    bpy.context.object.data.materials.append(material("floor", (0.5, 0.5, 0.5), 0.8))
    bpy.ops.mesh.primitive_cube_add(size=1.2, location=(-0.9, 0.2, 0.6))
    bpy.context.object.data.materials.append(material("cube", (0.7, 0.25, 0.15), 0.6))
    bpy.ops.mesh.primitive_uv_sphere_add(radius=0.6, location=(0.9, -0.3, 0.6), segments=64, ring_count=32)
    bpy.ops.object.shade_smooth()
    bpy.context.object.data.materials.append(material("sphere", (0.2, 0.35, 0.7), 0.4))
    bpy.ops.object.light_add(type="POINT", location=(1.5, -1.5, 3.0))
    bpy.context.object.data.energy = 1000.0
    bpy.context.object.data.shadow_soft_size = 0.0
    bpy.ops.object.camera_add(location=(0.0, -6.0, 3.2), rotation=(1.15, 0.0, 0.0))
    scene.camera = bpy.context.object
    scene.camera.data.sensor_fit = "VERTICAL"
    scene.camera.data.angle = 0.8
    scene.render.resolution_x = scene.render.resolution_y = res
    scene.render.resolution_percentage = 100
    scene.render.engine = "CYCLES"
    scene.cycles.device = "CPU"
    scene.cycles.samples = spp
    scene.cycles.use_denoising = False
    scene.cycles.use_adaptive_sampling = False
    scene.cycles.diffuse_bounces = bounces  # (Cycles' default: 4)
    scene.view_settings.view_transform = "Standard"
    scene.render.image_settings.file_format = "OPEN_EXR"
    scene.render.filepath = out + "/cycles.exr"
    bpy.ops.export_scene.gltf(filepath=out + "/scene.gltf", export_format="GLTF_SEPARATE", export_cameras=True,
                              export_lights=True, export_yup=True)
    bpy.ops.render.render(write_still=True)
    print("blender_gltf: wrote", out + "/scene.gltf", out + "/cycles.exr")


def luminance(path):
    img = bpy.data.images.load(path)
    px = np.array(img.pixels[:], dtype=np.float64).reshape(-1, 4)
    return 0.2126 * px[:, 0] + 0.7152 * px[:, 1] + 0.0722 * px[:, 2]


def compare(a, b):
    la, lb = luminance(a), luminance(b)
    print("blender_gltf: mean %s %.5f, %s %.5f, ratio %.4f, correlation %.4f"
          % (a, la.mean(), b, lb.mean(), lb.mean() / la.mean(), np.corrcoef(la, lb)[0, 1]))


o = args()
if "make" in o:
    make(o["make"], o["res"], o["spp"], o["bounces"])
if "compare" in o:
    compare(*o["compare"])
