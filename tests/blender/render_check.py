"""Imports a vdbnoise .vdb into Blender the way a user does, checks that its grids load, and
renders a small Cycles image that must not be empty.

blender -b --factory-startup --python-exit-code 1 -P render_check.py -- IN.vdb OUT.png \
        [--require GRID ...] [--res 64] [--samples 8] [--density-scale 10]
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
    print("render_check: FAIL: " + message, flush=True)
    sys.exit(1)


def main():
    argv = sys.argv[sys.argv.index("--") + 1:] if "--" in sys.argv else []
    p = argparse.ArgumentParser()
    p.add_argument("input")
    p.add_argument("output")
    p.add_argument("--require", nargs="*", default=["density"])
    p.add_argument("--res", type=int, default=64)
    p.add_argument("--samples", type=int, default=8)
    p.add_argument("--density-scale", type=float, default=10.0)
    p.add_argument("--min-coverage", type=float, default=0.02)
    a = p.parse_args(argv)

    bpy.ops.wm.read_factory_settings(use_empty=True)
    scene = bpy.context.scene

    # Import as File > Import > OpenVDB does.
    bpy.ops.object.volume_import(filepath=a.input, align="WORLD", location=(0, 0, 0))
    obj = bpy.context.active_object
    if obj is None or obj.type != "VOLUME":
        fail("no volume object after import")
    volume = obj.data
    if not volume.grids.load():
        fail("Blender could not load the grids: " + str(volume.grids.error_message))
    names = {g.name: g for g in volume.grids}
    print("render_check: grids " + ", ".join(
        "%s(%s, loaded=%s)" % (n, g.data_type, g.is_loaded) for n, g in names.items()), flush=True)
    for want in a.require:
        if want not in names:
            fail("grid '%s' missing (have %s)" % (want, sorted(names)))
        if not names[want].is_loaded:
            names[want].load()
        if not names[want].is_loaded:
            fail("grid '%s' did not load" % want)

    # A Principled Volume reading density (and color when present).
    mat = bpy.data.materials.new("vdbnoise")
    mat.use_nodes = True
    nodes = mat.node_tree.nodes
    nodes.clear()
    out = nodes.new("ShaderNodeOutputMaterial")
    pv = nodes.new("ShaderNodeVolumePrincipled")
    pv.inputs["Density"].default_value = a.density_scale
    pv.inputs["Density Attribute"].default_value = "density"
    if "color" in names:
        pv.inputs["Color Attribute"].default_value = "color"
        pv.inputs["Color"].default_value = (1.0, 1.0, 1.0, 1.0)  # colour = Color × attribute
    else:
        pv.inputs["Color"].default_value = (0.9, 0.9, 0.9, 1.0)
    mat.node_tree.links.new(pv.outputs["Volume"], out.inputs["Volume"])
    obj.data.materials.append(mat)

    # Camera framing the bounding box, a sun, a grey sky.
    corners = [obj.matrix_world @ Vector(c) for c in obj.bound_box]
    lo = Vector([min(c[i] for c in corners) for i in range(3)])
    hi = Vector([max(c[i] for c in corners) for i in range(3)])
    centre, radius = (lo + hi) / 2, max((hi - lo).length / 2, 1e-3)
    cam_data = bpy.data.cameras.new("cam")
    cam = bpy.data.objects.new("cam", cam_data)
    scene.collection.objects.link(cam)
    direction = Vector((1.0, -1.2, 0.6)).normalized()
    cam.location = centre + direction * radius / math.sin(cam_data.angle / 2) * 1.05
    cam.rotation_euler = (centre - cam.location).to_track_quat("-Z", "Y").to_euler()
    scene.camera = cam
    sun_data = bpy.data.lights.new("sun", "SUN")
    sun_data.energy = 4.0
    sun = bpy.data.objects.new("sun", sun_data)
    sun.rotation_euler = (math.radians(40), 0, math.radians(30))
    scene.collection.objects.link(sun)
    world = bpy.data.worlds.new("world")
    world.use_nodes = True
    world.node_tree.nodes["Background"].inputs["Color"].default_value = (0.4, 0.5, 0.7, 1.0)
    scene.world = world

    alpha = render_alpha(scene, a.output, a.res, a.res, a.samples)
    coverage = sum(1 for v in alpha if v > 0.05) / max(len(alpha), 1)
    print("render_check: %s rendered %dx%d, alpha coverage %.3f" % (a.input, a.res, a.res, coverage), flush=True)
    if coverage < a.min_coverage:
        fail("the volume is not visible (coverage %.4f)" % coverage)
    print("render_check: OK", flush=True)


main()
