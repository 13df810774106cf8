"""Renders a vdbnoise volume the way an artist first sees it: File > Import > OpenVDB, Blender's
own defaults (no material: Blender's default volume shader reads the `density` grid at density
1; a marble's `color` is wired through a Principled Volume only when --color is given), a sun
and a sky, Cycles. Prints the alpha statistics of the silhouette and checks them.

blender -b --factory-startup --python-exit-code 1 -P render_default.py -- IN.vdb OUT.png \
    [--res 160] [--width W] [--samples 16] [--bounces 0] [--color] [--view iso|side|top|low]
    [--distance 1.45]
    [--min-opaque F] [--max-opaque F] [--sequence N]

--min-opaque F: fail unless at least F of the silhouette (alpha > 0.02) has alpha >= 0.9.
--max-opaque F: fail if more than F of it does (the edges must stay translucent).
--sequence N: import IN.vdb as an image sequence and check that Blender sees N frames.
--clear-centre: fail unless the middle of the image is clear (a ring's hole, seen from above).
"""
import argparse
import math
import sys

import os

import bpy
from mathutils import Vector

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from cycles_render import render_alpha  # noqa: E402


def fail(message):
    print("render_default: FAIL: " + message, flush=True)
    sys.exit(1)


def import_volume(path, sequence):
    if sequence:
        import os
        directory, name = os.path.split(os.path.abspath(path))
        files = sorted(f for f in os.listdir(directory)
                       if f.endswith(".vdb") and f[:len(name) - 8] == name[:len(name) - 8])
        bpy.ops.object.volume_import(filepath=path, directory=directory,
                                     files=[{"name": f} for f in files], use_sequence_detection=True,
                                     align="WORLD", location=(0, 0, 0))
    else:
        bpy.ops.object.volume_import(filepath=path, align="WORLD", location=(0, 0, 0))
    obj = bpy.context.active_object
    if obj is None or obj.type != "VOLUME":
        fail("no volume object after import")
    if not obj.data.grids.load():
        fail("Blender could not load the grids: " + str(obj.data.grids.error_message))
    return obj


def wire_color(obj):
    mat = bpy.data.materials.new("vdbnoise_color")
    mat.use_nodes = True
    nodes = mat.node_tree.nodes
    nodes.clear()
    out = nodes.new("ShaderNodeOutputMaterial")
    pv = nodes.new("ShaderNodeVolumePrincipled")  # defaults: density 1, attribute "density"
    pv.inputs["Color Attribute"].default_value = "color"
    pv.inputs["Color"].default_value = (1.0, 1.0, 1.0, 1.0)
    mat.node_tree.links.new(pv.outputs["Volume"], out.inputs["Volume"])
    obj.data.materials.append(mat)


def frame(scene, obj, view, distance):
    corners = [obj.matrix_world @ Vector(c) for c in obj.bound_box]
    lo = Vector([min(c[i] for c in corners) for i in range(3)])
    hi = Vector([max(c[i] for c in corners) for i in range(3)])
    centre, extent = (lo + hi) / 2, (hi - lo).length
    direction = {"iso": Vector((1.0, -1.4, 0.55)), "side": Vector((0.0, -1.0, 0.12)),
                 "top": Vector((0.05, -0.1, 1.0)),
                 "low": Vector((0.35, -1.0, 0.3))}[view].normalized()
    cam_data = bpy.data.cameras.new("camera")
    cam_data.lens = 50
    cam_data.clip_end = extent * 4  # a cloudscape is kilometres across (the default is 100 m)
    cam = bpy.data.objects.new("camera", cam_data)
    cam.location = centre + direction * extent * distance
    cam.rotation_euler = (centre - cam.location).to_track_quat("-Z", "Y").to_euler()
    scene.collection.objects.link(cam)
    scene.camera = cam
    sun_data = bpy.data.lights.new("sun", "SUN")
    sun_data.energy = 8.0
    sun = bpy.data.objects.new("sun", sun_data)
    # Sunlight from above, to the right of and a little behind the camera (light leaves along -Z).
    towards_sun = Vector((direction.x + 0.9, direction.y + 0.3, 1.6)).normalized()
    sun.rotation_euler = (-towards_sun).to_track_quat("-Z", "Y").to_euler()
    scene.collection.objects.link(sun)
    world = bpy.data.worlds.new("sky")
    world.use_nodes = True
    bg = world.node_tree.nodes["Background"]
    bg.inputs["Color"].default_value = (0.35, 0.5, 0.8, 1.0)
    bg.inputs["Strength"].default_value = 0.4
    scene.world = world


def main():
    argv = sys.argv[sys.argv.index("--") + 1:] if "--" in sys.argv else []
    p = argparse.ArgumentParser()
    p.add_argument("input")
    p.add_argument("output")
    p.add_argument("--res", type=int, default=160)
    p.add_argument("--samples", type=int, default=16)
    p.add_argument("--bounces", type=int, default=0)
    p.add_argument("--color", action="store_true")
    p.add_argument("--view", default="iso")
    p.add_argument("--distance", type=float, default=1.45)  # camera distance / bounding box size
    p.add_argument("--width", type=int, default=0)  # image width (default: --res, square)
    p.add_argument("--min-opaque", type=float, default=None)
    p.add_argument("--max-opaque", type=float, default=None)
    p.add_argument("--sequence", type=int, default=0)
    p.add_argument("--clear-centre", action="store_true")  # a ring seen from above: a clear hole
    a = p.parse_args(argv)

    bpy.ops.wm.read_factory_settings(use_empty=True)
    scene = bpy.context.scene
    obj = import_volume(a.input, a.sequence)
    names = sorted(g.name for g in obj.data.grids)
    print("render_default: grids %s, materials %d" % (names, len(obj.data.materials)), flush=True)
    if a.sequence:
        frames = obj.data.frame_duration
        print("render_default: sequence of %d frames (is_sequence=%s)"
              % (frames, obj.data.is_sequence), flush=True)
        if not obj.data.is_sequence or frames != a.sequence:
            fail("Blender sees %d frames, expected a sequence of %d" % (frames, a.sequence))
    if a.color:
        wire_color(obj)
    frame(scene, obj, a.view, a.distance)

    alpha = render_alpha(scene, a.output, a.width or a.res, a.res, a.samples, a.bounces)
    silhouette = [v for v in alpha if v > 0.02]
    if not silhouette:
        fail("the volume is invisible")
    opaque = sum(1 for v in silhouette if v >= 0.9) / len(silhouette)
    print("render_default: silhouette %d px (%.3f of the image), alpha >= 0.9 over %.3f of it, "
          "max alpha %.3f" % (len(silhouette), len(silhouette) / len(alpha), opaque, max(alpha)),
          flush=True)
    if a.min_opaque is not None and opaque < a.min_opaque:
        fail("alpha >= 0.9 over %.3f of the silhouette, below %.3f" % (opaque, a.min_opaque))
    if a.max_opaque is not None and opaque > a.max_opaque:
        fail("alpha >= 0.9 over %.3f of the silhouette, above %.3f: no translucent edge"
             % (opaque, a.max_opaque))
    if a.clear_centre:
        # The pixels within 5% of the image's width of its centre (the hole of a ring seen from
        # --view top) must be clear, while the silhouette around them is not.
        w, h = scene.render.resolution_x, scene.render.resolution_y
        r = max(1, int(0.05 * w))
        centre = [alpha[y * w + x] for y in range(h // 2 - r, h // 2 + r + 1)
                  for x in range(w // 2 - r, w // 2 + r + 1)]
        print("render_default: centre max alpha %.3f" % max(centre), flush=True)
        if max(centre) > 0.05:
            fail("the centre is not clear (max alpha %.3f)" % max(centre))
    print("render_default: OK", flush=True)


main()
