"""Headless test of the vdbnoise_blender add-on: installs the zip into the user scripts folder
(BLENDER_USER_SCRIPTS, a temporary folder the test sets), enables it and runs each operator
(Cloud, Marble, Noise Field fbm and curl, Cloud from Selected Mesh), checking object, grids,
material and a small Cycles render of each (visible alpha); a redo with other parameters (the
redo panel's path: ed.undo_redo) replaces the file; failing calls and a cancel through the
progress callback leave the scene and the output folder unchanged; a saved .blend gets its
files in //vdbnoise/.

blender -b --factory-startup --python-exit-code 1 -P test_addon.py -- vdbnoise_blender.zip
"""

import os
import shutil
import sys
import tempfile

import bpy


def fail(message):
    print("test_addon: FAIL: " + message, flush=True)
    sys.exit(1)


def check(condition, message):
    if not condition:
        fail(message)


def state():
    """What an operator may change: objects, volumes, materials and the output folder."""
    folder = os.path.join(tempfile.gettempdir(), "vdbnoise_blender")
    names = sorted(os.listdir(folder)) if os.path.isdir(folder) else []
    return (len(bpy.data.objects), len(bpy.data.volumes), len(bpy.data.materials),
            len(bpy.data.meshes), names)


def install(zip_path):
    bpy.ops.wm.read_factory_settings(use_empty=True)
    bpy.ops.preferences.addon_install(filepath=zip_path, overwrite=True)
    bpy.ops.preferences.addon_enable(module="vdbnoise_blender")
    for name in ("vdbnoise_cloud_add", "vdbnoise_marble_add", "vdbnoise_field_add",
                 "vdbnoise_mesh_cloud_add"):
        check(hasattr(bpy.ops.object, name), name + " not registered")
    installed = bpy.utils.user_resource("SCRIPTS", path="addons")
    check(os.path.isdir(os.path.join(installed, "vdbnoise_blender", "vdbnoise")),
          "the bundled module is not in " + installed)


def check_volume(grids, attributes):
    """The active object is a volume reading grids, with a Principled Volume reading each
    attribute (socket name -> grid name); returns the object."""
    obj = bpy.context.active_object
    check(obj is not None and obj.type == "VOLUME", "no active volume object")
    volume = obj.data
    path = bpy.path.abspath(volume.filepath)
    check(os.path.isfile(path), "no file " + volume.filepath)
    check(os.path.dirname(path) == os.path.join(tempfile.gettempdir(), "vdbnoise_blender"),
          "unsaved file: not in the temporary folder: " + path)
    check(volume.grids.load(), "grids do not load: " + str(volume.grids.error_message))
    names = sorted(g.name for g in volume.grids)
    check(names == sorted(grids), "grids %s, expected %s" % (names, sorted(grids)))
    material = volume.materials[0]
    nodes = {n.bl_idname: n for n in material.node_tree.nodes}
    principled = nodes.get("ShaderNodeVolumePrincipled")
    check(principled is not None, "no Principled Volume")
    for socket, grid in attributes.items():
        check(principled.inputs[socket].default_value == grid, "%s: %s" % (socket, grid))
    links = [(l.from_node.bl_idname, l.to_socket.name) for l in material.node_tree.links]
    check(("ShaderNodeVolumePrincipled", "Volume") in links, "volume not wired: %s" % links)
    return obj


def setup_render():
    scene = bpy.context.scene
    camera = bpy.data.objects.new("camera", bpy.data.cameras.new("camera"))
    scene.collection.objects.link(camera)
    camera.location = (1.0, -4.0, 1.0)
    camera.rotation_euler = (1.5708, 0.0, 0.0)
    scene.camera = camera
    sun = bpy.data.objects.new("sun", bpy.data.lights.new("sun", "SUN"))
    sun.rotation_euler = (0.6, 0.2, 0.4)
    scene.collection.objects.link(sun)
    scene.render.engine = "CYCLES"
    scene.cycles.samples = 4
    scene.cycles.use_denoising = False  # Debian's Blender has no OpenImageDenoise
    scene.render.resolution_x = scene.render.resolution_y = 32
    scene.render.film_transparent = True
    world = bpy.data.worlds.new("world")
    world.color = (0.5, 0.5, 0.5)
    scene.world = world


def check_render(obj):
    """Renders obj alone; the volume must cover part of the frame (alpha)."""
    scene = bpy.context.scene
    volumes = [o for o in scene.objects if o.type == "VOLUME"]
    for other in volumes:
        other.hide_render = other is not obj
    out = os.path.join(tempfile.mkdtemp(prefix="vdbnoise-addon-"), "render.png")
    scene.render.filepath = out
    bpy.ops.render.render(write_still=True)
    image = bpy.data.images.load(out)
    alpha = list(image.pixels)[3::4]
    bpy.data.images.remove(image)
    covered = sum(a > 0.2 for a in alpha) / len(alpha)
    print("test_addon: %s: alpha max %.3f, %.0f%% covered"
          % (obj.name, max(alpha), 100 * covered), flush=True)
    check(max(alpha) > 0.5 and covered > 0.05, "the render shows no %s" % obj.name)
    for other in volumes:
        other.hide_render = False


def test_operators():
    """Each operator adds its object with grids and material, and renders."""
    check(bpy.ops.object.vdbnoise_cloud_add(res=24, seed=4) == {"FINISHED"}, "cloud failed")
    cloud = check_volume(["density"], {"Density Attribute": "density"})
    check(tuple(cloud.scale) == (2.0, 2.0, 2.0), "scale %s" % (tuple(cloud.scale),))

    check(bpy.ops.object.vdbnoise_marble_add(res=16) == {"FINISHED"}, "marble failed")
    marble = check_volume(["color", "density"], {"Density Attribute": "density",
                                                 "Color Attribute": "color"})
    check(tuple(marble.data.materials[0].node_tree.nodes["Principled Volume"]
                .inputs["Color"].default_value) == (1, 1, 1, 1), "marble colour not white")

    check(bpy.ops.object.vdbnoise_field_add(noise="worley", res=16, feature="F2-F1")
          == {"FINISHED"}, "worley field failed")
    worley = check_volume(["density"], {"Density Attribute": "density"})

    check(bpy.ops.object.vdbnoise_field_add(noise="curl", res=16) == {"FINISHED"},
          "curl field failed")
    curl = check_volume(["density", "velocity"], {"Density Attribute": "density"})
    tree = curl.data.materials[0].node_tree
    attributes = [n for n in tree.nodes if n.bl_idname == "ShaderNodeAttribute"]
    check(len(attributes) == 1 and attributes[0].attribute_name == "velocity"
          and attributes[0].outputs["Vector"].is_linked, "curl: velocity not wired")

    from vdbnoise_blender import operators
    for noise, _, _ in operators.NOISES:
        check(bpy.ops.object.vdbnoise_field_add(noise=noise, res=8) == {"FINISHED"},
              "field %s failed" % noise)
        check_volume(["density", "velocity"] if noise == "curl" else ["density"], {})
        bpy.data.objects.remove(bpy.context.active_object)

    setup_render()
    for obj in (cloud, marble, worley, curl):
        check_render(obj)


def test_errors():
    """A failing call reports the library's message in the UI and changes nothing."""
    before = state()
    try:
        bpy.ops.object.vdbnoise_cloud_add(res=8, erosion=1.0)
        fail("erosion 1 was accepted")
    except RuntimeError as error:
        check("erosion" in str(error), "message: %s" % error)
    check(state() == before, "a failing call changed %s into %s" % (before, state()))


def test_mesh_cloud():
    """Cloud from Selected Mesh: with mesh support a cloud in the mesh's place; without, the
    error names the missing support and the scene stays as it was."""
    from vdbnoise_blender import operators
    mesh = bpy.data.meshes.new("shape")
    mesh.from_pydata([(x, y, z) for x in (0, 1) for y in (0, 1) for z in (0, 1)], [],
                     [(0, 1, 3, 2), (4, 6, 7, 5), (0, 4, 5, 1), (2, 3, 7, 6), (0, 2, 6, 4),
                      (1, 5, 7, 3)])
    shape = bpy.data.objects.new("shape", mesh)
    bpy.context.scene.collection.objects.link(shape)
    shape.location = (0.5, 0.5, 0.5)
    bpy.context.view_layer.objects.active = shape
    before = state()
    try:
        result = bpy.ops.object.vdbnoise_mesh_cloud_add(res=32)
    except RuntimeError as error:
        print("test_addon: mesh cloud: %s" % error, flush=True)
        check(operators.NO_MESH_SUPPORT in str(error), "message: %s" % error)
        check(state() == before, "a failing mesh cloud changed %s into %s" % (before, state()))
        leftovers = [n for n in os.listdir(tempfile.gettempdir()) if n.startswith("vdbnoise-mesh")]
        check(not leftovers, "temporary mesh files left: %s" % leftovers)
    else:
        check(result == {"FINISHED"}, "mesh cloud: %s" % result)
        obj = check_volume(["density"], {"Density Attribute": "density"})
        check_in_mesh_box(obj, (0.5, 0.5, 0.5), (1.5, 1.5, 1.5))
    test_mesh_export(shape)
    bpy.data.objects.remove(shape)
    bpy.data.meshes.remove(mesh)


def check_in_mesh_box(obj, lo, hi):
    """The volume's active voxels (world space, read back with pyopenvdb) lie around the mesh's
    box lo..hi (within a third of its size: billows and warp reach out that far on a shape of
    one metre) and fill most of it."""
    import pyopenvdb
    grid = pyopenvdb.read(bpy.path.abspath(obj.data.filepath), "density")
    box = grid.evalActiveVoxelBoundingBox()
    world = [grid.transform.indexToWorld(c) for c in box]
    print("test_addon: mesh cloud's active box %s..%s" % (world[0], world[1]), flush=True)
    size = [h - l for l, h in zip(lo, hi)]
    for axis in range(3):
        check(world[0][axis] >= lo[axis] - size[axis] / 3 and
              world[1][axis] <= hi[axis] + size[axis] / 3,
              "active voxels %s..%s outside the mesh box" % (world[0], world[1]))
        check(world[1][axis] - world[0][axis] >= 0.5 * size[axis],
              "active voxels %s..%s fill too little of the mesh box" % (world[0], world[1]))


def test_mesh_export(shape):
    """What the mesh cloud hands the module, whether or not it knows mesh shapes: the module's
    cloud() stands in a wrapper that reads the shape file before calling the real one."""
    from vdbnoise_blender import operators, vdbnoise
    real, seen = vdbnoise.cloud, {}

    def cloud(**kwargs):
        with open(kwargs[operators.SHAPE_FILE_KEY]) as f:
            seen["lines"] = f.read().splitlines()
        return real(**kwargs)

    bpy.context.view_layer.objects.active = shape
    vdbnoise.cloud = cloud
    try:
        result = bpy.ops.object.vdbnoise_mesh_cloud_add(res=32, seed=5)
    finally:
        vdbnoise.cloud = real
    check(result == {"FINISHED"}, "mesh cloud with the wrapper: %s" % result)
    obj = check_volume(["density"], {"Density Attribute": "density"})
    check(tuple(obj.location) == (0, 0, 0) and tuple(obj.scale) == (1, 1, 1),
          "a mesh cloud is placed by its grids' world transform")
    points = [tuple(float(x) for x in line.split()[1:]) for line in seen["lines"]
              if line.startswith("v ")]
    faces = [line for line in seen["lines"] if line.startswith("f ")]
    check(len(points) == 8 and len(faces) == 12, "obj: %d vertices, %d triangles"
          % (len(points), len(faces)))
    check(min(points) == (0.5, 0.5, 0.5) and max(points) == (1.5, 1.5, 1.5),
          "obj not in world space: %s" % (points,))
    leftovers = [n for n in os.listdir(tempfile.gettempdir()) if n.startswith("vdbnoise-mesh")]
    check(not leftovers, "temporary mesh files left: %s" % leftovers)
    bpy.data.objects.remove(obj)


def test_cancel():
    """The progress callback sees the run; returning False cancels it: nothing is added and no
    file is written."""
    from vdbnoise_blender import generation
    seen = []
    generation.progress_hook = lambda percent: seen.append(percent) or True
    check(bpy.ops.object.vdbnoise_cloud_add(res=64, seed=9) == {"FINISHED"}, "watched run")
    check(seen and seen[-1] == 100, "progress seen: %s" % seen)
    before = state()
    seen.clear()

    def stop(percent):
        seen.append(percent)
        return False

    generation.progress_hook = stop
    try:
        result = bpy.ops.object.vdbnoise_cloud_add(res=64, seed=10)
    finally:
        generation.progress_hook = None
    check(result == {"CANCELLED"}, "cancel: %s" % result)
    check(seen, "the progress callback was not called")
    check(state() == before, "a cancelled call changed %s into %s" % (before, state()))


def test_redo():
    """The redo panel's path (ed.undo_redo re-runs the last operator with changed properties
    after undoing it): the new file replaces the old one and the datablock reads it."""
    bpy.ops.ed.undo_push(message="before redo test")  # undo is off in background until pushed
    check(bpy.ops.object.vdbnoise_cloud_add("EXEC_DEFAULT", True, res=16, seed=1)
          == {"FINISHED"}, "cloud for redo failed")
    first = bpy.path.abspath(bpy.context.active_object.data.filepath)
    count = len(bpy.data.objects)
    operator = bpy.context.window_manager.operators[-1]
    check(operator.bl_idname == "OBJECT_OT_vdbnoise_cloud_add", operator.bl_idname)
    operator.properties.seed = 2
    check(bpy.ops.ed.undo_redo() == {"FINISHED"}, "redo failed")
    obj = check_volume(["density"], {"Density Attribute": "density"})
    second = bpy.path.abspath(obj.data.filepath)
    check(second != first and os.path.isfile(second), "redo: %s after %s" % (second, first))
    check(not os.path.exists(first), "redo left the old file " + first)
    check(len(bpy.data.objects) == count, "redo added an object")
    seed = [g for g in obj.data.grids if g.name == "density"]
    check(seed, "no density grid after redo")
    # Only a material change: the same file is used again, not rewritten.
    stamp = os.stat(second).st_mtime_ns
    operator = bpy.context.window_manager.operators[-1]
    operator.properties.density_scale = 3.0
    check(bpy.ops.ed.undo_redo() == {"FINISHED"}, "second redo failed")
    obj = bpy.context.active_object
    check(bpy.path.abspath(obj.data.filepath) == second, "material-only redo changed the file")
    check(os.stat(second).st_mtime_ns == stamp, "material-only redo rewrote the file")
    principled = obj.data.materials[0].node_tree.nodes["Principled Volume"]
    check(principled.inputs["Density"].default_value == 3.0, "density scale not applied")


def test_saved_blend():
    """A saved .blend keeps its files in //vdbnoise/ beside it, as relative paths."""
    folder = tempfile.mkdtemp(prefix="vdbnoise-addon-blend-")
    bpy.ops.wm.save_as_mainfile(filepath=os.path.join(folder, "scene.blend"))
    check(bpy.ops.object.vdbnoise_marble_add(res=8) == {"FINISHED"}, "marble in saved file")
    volume = bpy.context.active_object.data
    check(volume.filepath.startswith("//vdbnoise/"), "path " + volume.filepath)
    path = bpy.path.abspath(volume.filepath)
    check(os.path.dirname(path) == os.path.join(folder, "vdbnoise") and os.path.isfile(path),
          "file " + path)


def main():
    zip_path = sys.argv[sys.argv.index("--") + 1]
    tempfile.tempdir = tempfile.mkdtemp(prefix="vdbnoise-addon-tmp-")  # files of unsaved .blend
    install(zip_path)
    test_operators()
    test_errors()
    test_mesh_cloud()
    test_cancel()
    test_redo()
    test_saved_blend()
    shutil.rmtree(tempfile.tempdir, ignore_errors=True)
    print("test_addon: OK", flush=True)


main()
