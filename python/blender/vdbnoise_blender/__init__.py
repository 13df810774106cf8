"""vdbnoise for Blender: Add > Volume > vdbnoise Cloud, Marble, Noise Field and Cloud from
Selected Mesh make volumes with vdbnoise (the Python module bundled in this add-on), each with a
material that renders it right away. Files go to //vdbnoise/ beside the .blend (a temporary
folder for an unsaved file); the redo panel regenerates them."""

bl_info = {
    "name": "vdbnoise",
    "author": "vdbnoise",
    "version": (0, 2, 0),
    "blender": (3, 4, 0),
    "location": "View3D > Add > Volume > vdbnoise ...",
    "description": "Procedural cloud, marble and noise volumes (OpenVDB) from vdbnoise",
    "category": "Add Mesh",
}

import bpy

from . import operators
from .operators import (OBJECT_OT_vdbnoise_cloud_add, OBJECT_OT_vdbnoise_field_add,
                        OBJECT_OT_vdbnoise_marble_add, OBJECT_OT_vdbnoise_mesh_cloud_add)


def menu_entry(self, context):
    layout = self.layout
    layout.separator()
    layout.operator(OBJECT_OT_vdbnoise_cloud_add.bl_idname, icon="OUTLINER_DATA_VOLUME")
    layout.operator(OBJECT_OT_vdbnoise_marble_add.bl_idname, icon="OUTLINER_DATA_VOLUME")
    layout.operator(OBJECT_OT_vdbnoise_field_add.bl_idname, icon="OUTLINER_DATA_VOLUME")
    layout.operator(OBJECT_OT_vdbnoise_mesh_cloud_add.bl_idname, icon="MESH_DATA")


def register():
    for cls in operators.CLASSES:
        bpy.utils.register_class(cls)
    bpy.types.VIEW3D_MT_volume_add.append(menu_entry)


def unregister():
    bpy.types.VIEW3D_MT_volume_add.remove(menu_entry)
    for cls in reversed(operators.CLASSES):
        bpy.utils.unregister_class(cls)
