"""Where the add-on's files go and how one operator's files replace each other."""

import glob
import os
import tempfile
import uuid
import zlib
import json

import bpy


def output_folder():
    """Generated files go in a vdbnoise folder beside the .blend (//vdbnoise/), or a temporary
    folder for an unsaved file."""
    if bpy.data.filepath:
        folder = os.path.join(os.path.dirname(bpy.path.abspath(bpy.data.filepath)), "vdbnoise")
    else:
        folder = os.path.join(tempfile.gettempdir(), "vdbnoise_blender")
    os.makedirs(folder, exist_ok=True)
    return folder


def new_token():
    """A name for the files of one operator call (kept across its redos)."""
    return uuid.uuid4().hex[:8]


def volume_path(kind, token, parameters):
    """kind_token_key.vdb in the output folder: token names the operator call, key the
    parameters (a redo with other parameters writes another file, so Blender never serves a
    cached grid of the old one; the same parameters find their file again)."""
    key = zlib.crc32(json.dumps(parameters, sort_keys=True).encode())
    return os.path.join(output_folder(), "%s_%s_%08x.vdb" % (kind, token, key))


def remove_others(path):
    """Deletes the other files of the same operator call (kind_token_*.vdb): what its earlier
    runs wrote before a redo changed the parameters."""
    folder, name = os.path.split(path)
    stem = name.rsplit("_", 1)[0]
    for other in glob.glob(os.path.join(glob.escape(folder), glob.escape(stem) + "_*.vdb")):
        if os.path.abspath(other) != os.path.abspath(path):
            try:
                os.remove(other)
            except OSError:
                pass  # in use elsewhere or already gone: harmless


def blend_path(path):
    """The path as the Volume datablock stores it: //vdbnoise/... for a saved .blend."""
    if bpy.data.filepath:
        return bpy.path.relpath(path)
    return path


def write_mesh_obj(obj, depsgraph, path):
    """Writes the evaluated mesh of obj (modifiers applied) as a triangle .obj in world space
    (Blender's Z-up coordinates), without touching the selection or the scene."""
    evaluated = obj.evaluated_get(depsgraph)
    mesh = evaluated.to_mesh()
    try:
        mesh.calc_loop_triangles()
        matrix = obj.matrix_world
        with open(path, "w") as f:
            f.write("# vdbnoise_blender: %s in world space, Z up\n" % obj.name)
            for vertex in mesh.vertices:
                x, y, z = matrix @ vertex.co
                f.write("v %.9g %.9g %.9g\n" % (x, y, z))
            for triangle in mesh.loop_triangles:
                a, b, c = triangle.vertices
                f.write("f %d %d %d\n" % (a + 1, b + 1, c + 1))
        return len(mesh.loop_triangles)
    finally:
        evaluated.to_mesh_clear()


def file_crc(path):
    """CRC-32 of a file's bytes (a mesh's content in the parameters key)."""
    with open(path, "rb") as f:
        return zlib.crc32(f.read())
