# Makes tests/models/tangents-blender.glb: Blender's MikkTSpace tangents for Tangents.GeneratedMatch...
# A subdivided Suzanne with smart-UV islands, a UV sphere and a cube with three mirrored faces, each
# normal-mapped (a flat 4x4 map) and triangulated in Blender, so that MikkTSpace sees the triangles
# the file holds (on quads it splits them its own way, which a triangle list cannot show).
# Usage: blender -b --factory-startup --python scripts/blender_tangents.py -- tests/models/tangents-blender.glb
import os
import sys

import bpy

out = os.path.abspath(sys.argv[sys.argv.index('--') + 1])
bpy.ops.wm.read_factory_settings(use_empty=True)
img = bpy.data.images.new('flat_normal', 4, 4)
img.pixels = [0.5, 0.5, 1.0, 1.0] * 16
img.colorspace_settings.name = 'Non-Color'
img.pack()
mat = bpy.data.materials.new('normal_mapped')
mat.use_nodes = True
nt = mat.node_tree
tex = nt.nodes.new('ShaderNodeTexImage')
tex.image = img
nm = nt.nodes.new('ShaderNodeNormalMap')
nt.links.new(tex.outputs['Color'], nm.inputs['Color'])
nt.links.new(nm.outputs['Normal'], nt.nodes['Principled BSDF'].inputs['Normal'])


def finish(ob):
    bpy.context.view_layer.objects.active = ob
    ob.modifiers.new('tri', 'TRIANGULATE')
    bpy.ops.object.modifier_apply(modifier='tri')
    ob.data.materials.append(mat)


bpy.ops.mesh.primitive_monkey_add(location=(0, 0, 0))
ob = bpy.context.active_object
ob.modifiers.new('sub', 'SUBSURF').levels = 1
bpy.ops.object.modifier_apply(modifier='sub')
bpy.ops.object.shade_smooth()
bpy.ops.object.mode_set(mode='EDIT')
bpy.ops.mesh.select_all(action='SELECT')
bpy.ops.uv.smart_project(island_margin=0.02)
bpy.ops.object.mode_set(mode='OBJECT')
finish(ob)
bpy.ops.mesh.primitive_uv_sphere_add(segments=24, ring_count=12, location=(3, 0, 0))
ob = bpy.context.active_object
bpy.ops.object.shade_smooth()
finish(ob)
bpy.ops.mesh.primitive_cube_add(location=(-3, 0, 0))
ob = bpy.context.active_object
uv = ob.data.uv_layers.active.data
for poly in ob.data.polygons[:3]:  # three faces with mirrored texture coordinates
    for li in poly.loop_indices:
        uv[li].uv.x = 1.0 - uv[li].uv.x
finish(ob)
bpy.ops.export_scene.gltf(filepath=out, export_format='GLB', export_tangents=True, export_normals=True,
                          export_texcoords=True, export_materials='EXPORT', export_lights=False,
                          export_cameras=False)
