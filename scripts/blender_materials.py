# Blender side of scripts/blender_materials.sh (run inside Blender: blender -b --factory-startup -P this -- ...).
#   --make DIR SCENE [--res N] [--spp N]: builds SCENE (spheres: a 5 x 5 grid of Principled spheres, metallic 0..1
#       across, roughness 0..1 deep, on a grey floor; metal-ground: coloured spheres and a cube on a glossy metal
#       ground; glass: a smooth and a rough (0.3) glass sphere before a checker backdrop), a point light and a sun, a camera and Blender's default world; exports it with Blender's glTF
#       exporter to DIR/scene.gltf and renders it with Cycles (CPU, no diffuse bounce, its default glossy bounces,
#       no denoising, linear, Standard view) to DIR/cycles.exr with each object's index (pass index k + 1) in the
#       IndexOB pass. Object names go to DIR/objects.txt, one per line, index k + 1 on line k + 1.
#   --compare DIR: reads DIR/cycles_rgb.exr, DIR/index.exr (oiiotool's splits of Cycles' layers) and DIR/drt.exr, prints
#       per object, its pixels' mean luminance in Cycles and in drt, the ratio drt / Cycles and the correlation of
#       its pixels; then the whole image's.
import sys

import bpy
import numpy as np


def args():
    a = sys.argv[sys.argv.index("--") + 1:] if "--" in sys.argv else []
    opts = {"res": 320, "spp": 512}
    i = 0
    while i < len(a):
        if a[i] == "--make":
            opts["make"], opts["scene"] = a[i + 1], a[i + 2]
            i += 3
        elif a[i] == "--compare":
            opts["compare"] = a[i + 1]
            i += 2
        elif a[i] in ("--res", "--spp"):
            opts[a[i][2:]] = int(a[i + 1])
            i += 2
        else:
            raise SystemExit("blender_materials: unknown argument " + a[i])
    return opts


def principled(name, color, metallic, roughness):
    m = bpy.data.materials.new(name)
    m.use_nodes = True
    p = m.node_tree.nodes["Principled BSDF"]
    p.inputs["Base Color"].default_value = (*color, 1.0)
    p.inputs["Metallic"].default_value = metallic
    p.inputs["Roughness"].default_value = roughness
    return m


def add(obj_op, name, material, objects, **kw):
    obj_op(**kw)
    o = bpy.context.object
    o.name = name
    o.data.materials.append(material)
    objects.append(o)
    o.pass_index = len(objects)
    return o


def sphere(name, material, location, radius, objects):
    o = add(bpy.ops.mesh.primitive_uv_sphere_add, name, material, objects, radius=radius, location=location,
            segments=64, ring_count=32)
    bpy.ops.object.shade_smooth()
    return o


def build(scene_name):
    objects = []
    floor = principled("floor", (0.5, 0.5, 0.5), 0.0, 0.8)
    if scene_name == "spheres":
        add(bpy.ops.mesh.primitive_plane_add, "floor", floor, objects, size=30, location=(0, 0, 0))
        for i, metallic in enumerate((0.0, 0.25, 0.5, 0.75, 1.0)):
            for j, roughness in enumerate((0.05, 0.25, 0.5, 0.75, 1.0)):
                m = principled("m%d_r%d" % (i, j), (0.9, 0.45, 0.1), metallic, roughness)
                sphere("metal%.2f_rough%.2f" % (metallic, roughness), m, ((i - 2) * 1.25, (j - 2) * 1.25, 0.5),
                       0.5, objects)
        camera = ((0.0, -8.5, 6.5), (0.92, 0.0, 0.0))
    elif scene_name == "metal-ground":
        ground = principled("ground", (0.85, 0.85, 0.88), 1.0, 0.3)
        add(bpy.ops.mesh.primitive_plane_add, "ground", ground, objects, size=30, location=(0, 0, 0))
        sphere("red", principled("red", (0.8, 0.1, 0.08), 0.0, 0.5), (-1.3, 0.4, 0.7), 0.7, objects)
        sphere("green", principled("green", (0.1, 0.6, 0.15), 0.0, 0.2), (0.3, 1.2, 0.7), 0.7, objects)
        add(bpy.ops.mesh.primitive_cube_add, "blue", principled("blue", (0.1, 0.2, 0.8), 0.0, 0.6), objects,
            size=1.2, location=(1.4, -0.2, 0.6))
        camera = ((0.0, -6.5, 3.0), (1.2, 0.0, 0.0))
    elif scene_name == "glass":
        # A checker backdrop (Blender's generated colour grid, exported as a PNG) behind a smooth and a rough
        # glass sphere and a smooth glass cube.
        backdrop = principled("backdrop", (1, 1, 1), 0.0, 0.8)
        grid = bpy.data.images.new("grid", 512, 512)
        grid.generated_type = "COLOR_GRID"
        tex = backdrop.node_tree.nodes.new("ShaderNodeTexImage")
        tex.image = grid
        p = backdrop.node_tree.nodes["Principled BSDF"]
        backdrop.node_tree.links.new(tex.outputs["Color"], p.inputs["Base Color"])
        add(bpy.ops.mesh.primitive_plane_add, "floor", floor, objects, size=30, location=(0, 0, 0))
        wall = add(bpy.ops.mesh.primitive_plane_add, "backdrop", backdrop, objects, size=6, location=(0, 2.5, 3),
                   rotation=(1.5708, 0, 0))
        bpy.ops.object.select_all(action="DESELECT")
        wall.select_set(True)
        bpy.context.view_layer.objects.active = wall
        for name, rough, loc in (("smooth-glass", 0.0, (-1.4, 0, 0.8)), ("rough-glass", 0.3, (1.4, 0, 0.8))):
            m = principled(name, (1, 1, 1), 0.0, rough)
            m.node_tree.nodes["Principled BSDF"].inputs["Transmission"].default_value = 1.0
            m.node_tree.nodes["Principled BSDF"].inputs["IOR"].default_value = 1.5
            sphere(name, m, loc, 0.8, objects)
        camera = ((0.0, -6.5, 2.2), (1.4, 0.0, 0.0))
    else:
        raise SystemExit("blender_materials: unknown scene " + scene_name)
    bpy.ops.object.light_add(type="POINT", location=(2.5, -3.0, 4.5))
    bpy.context.object.data.energy = 1500.0
    bpy.context.object.data.shadow_soft_size = 0.0
    bpy.ops.object.light_add(type="SUN", location=(0, 0, 10), rotation=(0.6, 0.2, 0.4))
    bpy.context.object.data.energy = 1.5
    bpy.context.object.data.angle = 0.00925  # (0.53 degrees: what drt gives a glTF sun)
    bpy.ops.object.camera_add(location=camera[0], rotation=camera[1])
    return objects


def make(out, scene_name, res, spp):
    bpy.ops.wm.read_factory_settings(use_empty=True)
    scene = bpy.context.scene
    scene.world = bpy.data.worlds.new("World")  # Blender's default world colour, linear 0.0509
    scene.world.color = (0.050876, 0.050876, 0.050876)
    objects = build(scene_name)
    scene.camera = bpy.context.object
    scene.camera.data.sensor_fit = "VERTICAL"
    scene.camera.data.angle = 0.75
    scene.render.resolution_x = scene.render.resolution_y = res
    scene.render.resolution_percentage = 100
    scene.render.engine = "CYCLES"
    scene.cycles.device = "CPU"
    scene.cycles.samples = spp
    scene.cycles.use_denoising = False
    scene.cycles.use_adaptive_sampling = False
    scene.cycles.diffuse_bounces = 0
    # Unbiased, as drt: no clamp of indirect samples (Cycles' default: 10) and no blur of sharp glossy lobes
    # after rough ones (its "filter glossy", default 1).
    scene.cycles.sample_clamp_indirect = 0.0
    scene.cycles.blur_glossy = 0.0
    scene.cycles.pixel_filter_type = "BOX"
    scene.view_layers[0].use_pass_object_index = True
    scene.view_settings.view_transform = "Standard"
    scene.render.image_settings.file_format = "OPEN_EXR_MULTILAYER"
    scene.render.image_settings.color_depth = "32"
    scene.render.filepath = out + "/cycles.exr"
    with open(out + "/objects.txt", "w") as f:
        f.write("".join(o.name + "\n" for o in objects))
    bpy.ops.export_scene.gltf(filepath=out + "/scene.gltf", export_format="GLTF_SEPARATE", export_cameras=True,
                              export_lights=True, export_yup=True)
    bpy.ops.render.render(write_still=True)
    print("blender_materials: wrote", out + "/scene.gltf", out + "/cycles.exr")


def read_exr(path):
    img = bpy.data.images.load(path)
    img.colorspace_settings.name = "Linear"  # (the values as stored; EXRs are linear)
    w, h = img.size
    return np.array(img.pixels[:], dtype=np.float64).reshape(h, w, 4)[..., :3]


def luminance(img):
    return 0.2126 * img[..., 0] + 0.7152 * img[..., 1] + 0.0722 * img[..., 2]


def compare(out):
    cyc, drt = luminance(read_exr(out + "/cycles_rgb.exr")), luminance(read_exr(out + "/drt.exr"))
    index = np.rint(read_exr(out + "/index.exr")[..., 0]).astype(int)
    names = open(out + "/objects.txt").read().split("\n")
    print("blender_materials: object,pixels,cycles,drt,ratio,correlation")
    for k, name in enumerate(n for n in names if n):
        mask = index == k + 1
        if mask.sum() < 20:
            continue
        a, b = cyc[mask], drt[mask]
        corr = np.corrcoef(a, b)[0, 1] if a.std() > 0 and b.std() > 0 else 1.0
        print("blender_materials: %s,%d,%.5f,%.5f,%.4f,%.4f" % (name, mask.sum(), a.mean(), b.mean(),
                                                                b.mean() / a.mean(), corr))
    print("blender_materials: image,%d,%.5f,%.5f,%.4f,%.4f" % (cyc.size, cyc.mean(), drt.mean(),
                                                               drt.mean() / cyc.mean(),
                                                               np.corrcoef(cyc.ravel(), drt.ravel())[0, 1]))


o = args()
if "make" in o:
    make(o["make"], o["scene"], o["res"], o["spp"])
if "compare" in o:
    compare(o["compare"])
