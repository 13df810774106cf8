"""Headless test of the vdbnoise_blender add-on: installs the zip into the user scripts folder
(BLENDER_USER_SCRIPTS, a temporary folder the test sets), enables it, runs the operator and checks
the object, its grids, its material, a failing call and a small Cycles render.

blender -b --factory-startup --python-exit-code 1 -P test_addon.py -- vdbnoise_blender.zip
"""

import os
import sys
import tempfile

import bpy


def fail(message):
    print("test_addon: FAIL: " + message, flush=True)
    sys.exit(1)


def check(condition, message):
    if not condition:
        fail(message)


def main():
    zip_path = sys.argv[sys.argv.index("--") + 1]
    bpy.ops.wm.read_factory_settings(use_empty=True)
    bpy.ops.preferences.addon_install(filepath=zip_path, overwrite=True)
    bpy.ops.preferences.addon_enable(module="vdbnoise_blender")
    check(hasattr(bpy.ops.object, "vdbnoise_cloud_add"), "operator not registered")
    installed = bpy.utils.user_resource("SCRIPTS", path="addons")
    check(os.path.isdir(os.path.join(installed, "vdbnoise_blender", "vdbnoise")),
          "the bundled module is not in " + installed)

    # The operator makes a volume object reading a density grid, with its material.
    check(bpy.ops.object.vdbnoise_cloud_add(res=24, seed=4) == {"FINISHED"}, "operator failed")
    obj = bpy.context.active_object
    check(obj is not None and obj.type == "VOLUME", "no active volume object")
    volume = obj.data
    check(os.path.isfile(bpy.path.abspath(volume.filepath)), "no file " + volume.filepath)
    check(volume.grids.load(), "grids do not load: " + str(volume.grids.error_message))
    names = [g.name for g in volume.grids]
    check(names == ["density"], "grids %s" % (names,))
    check(tuple(obj.scale) == (2.0, 2.0, 2.0), "scale %s" % (tuple(obj.scale),))
    material = volume.materials[0]
    nodes = {n.bl_idname: n for n in material.node_tree.nodes}
    principled = nodes.get("ShaderNodeVolumePrincipled")
    check(principled is not None, "no Principled Volume")
    check(principled.inputs["Density Attribute"].default_value == "density", "attribute")
    links = [(l.from_node.bl_idname, l.to_socket.name) for l in material.node_tree.links]
    check(("ShaderNodeVolumePrincipled", "Volume") in links, "volume not wired: %s" % links)

    # A failing call (erosion must be below 1) reports the library's message and adds nothing.
    before = len(bpy.data.objects)
    try:
        bpy.ops.object.vdbnoise_cloud_add(res=8, erosion=1.0)
        fail("erosion 1 was accepted")
    except RuntimeError as error:
        check("erosion" in str(error), "message: %s" % error)
    check(len(bpy.data.objects) == before, "a failing call added an object")

    # A small Cycles render sees the cloud (Debian's Blender has no OpenImageDenoise).
    scene = bpy.context.scene
    camera = bpy.data.objects.new("camera", bpy.data.cameras.new("camera"))
    scene.collection.objects.link(camera)
    camera.location = (1.0, -4.0, 1.0)
    camera.rotation_euler = (1.5708, 0.0, 0.0)
    scene.camera = camera
    scene.render.engine = "CYCLES"
    scene.cycles.samples = 4
    scene.cycles.use_denoising = False
    scene.render.resolution_x = scene.render.resolution_y = 32
    world = bpy.data.worlds.new("world")
    world.color = (1.0, 1.0, 1.0)
    scene.world = world
    out = os.path.join(tempfile.mkdtemp(prefix="vdbnoise-addon-"), "render.png")
    scene.render.filepath = out
    bpy.ops.render.render(write_still=True)
    image = bpy.data.images.load(out)
    pixels = list(image.pixels)
    luminance = [sum(pixels[i:i + 3]) / 3 for i in range(0, len(pixels), 4)]
    spread = max(luminance) - min(luminance)
    print("test_addon: render luminance %.3f..%.3f" % (min(luminance), max(luminance)))
    check(spread > 0.05, "the render shows no cloud (luminance spread %.3f)" % spread)
    print("test_addon: OK", flush=True)


main()
