"""Renders the add-on's cloud as docs/images/blender_addon.png shows it: Add > Volume >
vdbnoise Cloud with its defaults but res 128, under a sun and a blue sky, Cycles without
denoising (Debian's Blender has no OpenImageDenoise).

BLENDER_USER_SCRIPTS=... blender -b --factory-startup --python-exit-code 1 \\
    -P render_screenshot.py -- vdbnoise_blender.zip OUT.png
"""

import math
import sys

import bpy


def main():
    zip_path, out = sys.argv[sys.argv.index("--") + 1:][:2]
    bpy.ops.wm.read_factory_settings(use_empty=True)
    bpy.ops.preferences.addon_install(filepath=zip_path, overwrite=True)
    bpy.ops.preferences.addon_enable(module="vdbnoise_blender")
    bpy.ops.object.vdbnoise_cloud_add(res=128, seed=7)

    scene = bpy.context.scene
    camera = bpy.data.objects.new("camera", bpy.data.cameras.new("camera"))
    scene.collection.objects.link(camera)
    camera.location = (1.0, -2.3, 0.75)
    camera.rotation_euler = (math.radians(94), 0.0, 0.0)
    camera.data.lens = 32
    scene.camera = camera
    sun = bpy.data.objects.new("sun", bpy.data.lights.new("sun", "SUN"))
    sun.data.energy = 5.0
    sun.rotation_euler = (math.radians(50), math.radians(20), math.radians(30))
    scene.collection.objects.link(sun)
    world = bpy.data.worlds.new("sky")
    world.use_nodes = True
    world.node_tree.nodes["Background"].inputs["Color"].default_value = (0.12, 0.3, 0.8, 1)
    world.node_tree.nodes["Background"].inputs["Strength"].default_value = 1.0
    scene.world = world

    scene.render.engine = "CYCLES"
    scene.cycles.samples = 64
    scene.cycles.use_denoising = False
    scene.cycles.volume_bounces = 2
    scene.render.resolution_x, scene.render.resolution_y = 640, 360
    scene.view_settings.view_transform = "Filmic"
    scene.view_settings.look = "Medium High Contrast"
    scene.render.image_settings.file_format = "PNG"
    scene.render.image_settings.compression = 100
    scene.render.filepath = out
    bpy.ops.render.render(write_still=True)


main()
