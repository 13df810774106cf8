"""vdbnoise for Blender: Add > Volume > vdbnoise Cloud makes a cloud volume with vdbnoise (the
Python module bundled in this add-on) and a material that renders it right away."""

bl_info = {
    "name": "vdbnoise",
    "author": "vdbnoise",
    "version": (0, 1, 0),
    "blender": (3, 4, 0),
    "location": "View3D > Add > Volume > vdbnoise Cloud",
    "description": "Procedural cloud volumes (OpenVDB) from vdbnoise",
    "category": "Add Mesh",
}

import json
import os
import tempfile
import zlib

import bpy
from bpy.props import EnumProperty, FloatProperty, IntProperty


def output_folder():
    """Where generated files go: a vdbnoise folder beside the .blend, or a temporary folder for an
    unsaved file."""
    if bpy.data.filepath:
        folder = os.path.join(os.path.dirname(bpy.path.abspath(bpy.data.filepath)), "vdbnoise")
    else:
        folder = os.path.join(tempfile.gettempdir(), "vdbnoise_blender")
    os.makedirs(folder, exist_ok=True)
    return folder


def cloud_material(density_scale):
    """A Principled Volume reading the `density` grid, scaled by density_scale."""
    material = bpy.data.materials.new("vdbnoise Cloud")
    material.use_nodes = True
    nodes = material.node_tree.nodes
    nodes.clear()
    output = nodes.new("ShaderNodeOutputMaterial")
    volume = nodes.new("ShaderNodeVolumePrincipled")
    volume.inputs["Density"].default_value = density_scale
    volume.inputs["Density Attribute"].default_value = "density"
    volume.location = (-300, 0)
    material.node_tree.links.new(volume.outputs["Volume"], output.inputs["Volume"])
    return material


class OBJECT_OT_vdbnoise_cloud_add(bpy.types.Operator):
    """Add a vdbnoise cloud volume"""

    bl_idname = "object.vdbnoise_cloud_add"
    bl_label = "vdbnoise Cloud"
    bl_options = {"REGISTER", "UNDO"}

    res: IntProperty(name="Resolution", description="Voxels per axis", default=64, min=1,
                     soft_max=512)
    seed: IntProperty(name="Seed", default=0, min=0)
    shape: EnumProperty(name="Shape", default="cumulus", items=[
        ("cumulus", "Cumulus", "a few spheres on a flat base"),
        ("sphere", "Sphere", "one sphere"),
        ("box", "Box", "the unit cube")])
    coverage: FloatProperty(name="Coverage", description="Filled fraction of the shape",
                            default=0.8, min=0.0, max=1.0)
    erosion: FloatProperty(name="Erosion", description="Worley erosion of the edges, below 1",
                           default=0.45, min=0.0, max=1.0)
    frequency: FloatProperty(name="Frequency", description="Noise cells per unit", default=4.0,
                             min=0.001)
    size: FloatProperty(name="Size", description="Edge of the cloud's cube in metres",
                        default=2.0, min=0.001, unit="LENGTH")
    density_scale: FloatProperty(name="Density Scale", description="Material density",
                                 default=10.0, min=0.0)

    def parameters(self):
        return {"res": self.res, "seed": self.seed, "shape": self.shape,
                "coverage": self.coverage, "erosion": self.erosion,
                "frequency": self.frequency}

    def execute(self, context):
        from . import vdbnoise  # the bundled module

        params = self.parameters()
        key = zlib.crc32(json.dumps(params, sort_keys=True).encode())
        path = os.path.join(output_folder(), "cloud_%08x.vdb" % key)
        try:
            vdbnoise.cloud(output=path, **params)
        except Exception as error:  # the library's message, the scene left as it was
            self.report({"ERROR"}, "vdbnoise: %s" % error)
            return {"CANCELLED"}

        volume = bpy.data.volumes.new("vdbnoise Cloud")
        volume.filepath = path
        volume.materials.append(cloud_material(self.density_scale))
        obj = bpy.data.objects.new("vdbnoise Cloud", volume)
        obj.location = context.scene.cursor.location
        obj.scale = (self.size,) * 3
        context.collection.objects.link(obj)
        for other in context.selected_objects:
            other.select_set(False)
        obj.select_set(True)
        context.view_layer.objects.active = obj
        return {"FINISHED"}


def menu_entry(self, context):
    self.layout.operator(OBJECT_OT_vdbnoise_cloud_add.bl_idname, icon="OUTLINER_DATA_VOLUME")


def register():
    bpy.utils.register_class(OBJECT_OT_vdbnoise_cloud_add)
    bpy.types.VIEW3D_MT_volume_add.append(menu_entry)


def unregister():
    bpy.types.VIEW3D_MT_volume_add.remove(menu_entry)
    bpy.utils.unregister_class(OBJECT_OT_vdbnoise_cloud_add)
