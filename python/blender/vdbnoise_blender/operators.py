"""The Add > Volume operators: each writes a .vdb with the bundled vdbnoise module (in a thread,
with Blender's progress, Esc cancels) and adds a Volume object reading it with its material. A
redo with other parameters writes the new file, deletes the old one and makes the datablock read
the new file. A failure or a cancel reports in the UI and leaves the scene as it was."""

import os
import tempfile

import bpy
from bpy.props import EnumProperty, FloatProperty, IntProperty, StringProperty

from . import files, materials
from .generation import Generation

#: The cloud's scene key for a shape file (a mesh) -- the one place that names it.
SHAPE_FILE_KEY = "shape_file"

#: The message when the bundled module predates mesh shapes.
NO_MESH_SUPPORT = "mesh shapes need vdbnoise with mesh support"

NOISES = [
    ("perlin", "Perlin", "Perlin noise"),
    ("fbm", "FBm", "fractional Brownian motion"),
    ("turbulence", "Turbulence", "sum of |noise| octaves"),
    ("windy", "Windy", "pbrt's windy waves"),
    ("wrinkled", "Wrinkled", "pbrt's wrinkled"),
    ("worley", "Worley", "cellular noise"),
    ("curl", "Curl", "curl-noise velocity (a velocity grid; density is the normalised speed)"),
]


def _module():
    from . import vdbnoise  # the bundled module
    return vdbnoise


class VolumeOperator:
    """What the operators share; a subclass gives kind, label, call() and material()."""

    bl_options = {"REGISTER", "UNDO"}

    #: File prefix and datablock name.
    kind = "volume"
    label = "vdbnoise"

    res: IntProperty(name="Resolution", description="Voxels per axis", default=64, min=1,
                     soft_max=512)
    seed: IntProperty(name="Seed", default=0, min=0)
    size: FloatProperty(name="Size", description="Edge of the volume's cube in metres",
                        default=2.0, min=0.001, unit="LENGTH")
    density_scale: FloatProperty(name="Density Scale", description="Material density",
                                 default=10.0, min=0.0)
    # One name for the files of this call, kept by its redos (not by the next call).
    file_token: StringProperty(options={"HIDDEN", "SKIP_SAVE"})

    # -- what a subclass gives ----------------------------------------------------------------

    def call(self, context):
        """(function, keyword arguments without output and progress); may raise ValueError."""
        raise NotImplementedError

    def material(self):
        raise NotImplementedError

    def place(self, obj, context):
        """Puts the new object in the world: the unit cube at the cursor, scaled by size."""
        obj.location = context.scene.cursor.location
        obj.scale = (self.size,) * 3

    def key_parameters(self, kwargs):
        """What names the file: the parameters that change it."""
        return kwargs

    def cleanup(self):
        """Removes what call() left for the run (temporary files)."""

    def error_message(self, error):
        return "vdbnoise: %s" % error

    # -- the run ------------------------------------------------------------------------------

    def start(self, context):
        """Starts the generation; None (reported) when it cannot start. A file the same
        parameters wrote before is used again."""
        if not self.file_token:
            self.file_token = files.new_token()
        try:
            function, kwargs = self.call(context)
            self._path = files.volume_path(self.kind, self.file_token,
                                           self.key_parameters(kwargs))
        except (ValueError, OSError, RuntimeError) as error:
            self.cleanup()
            self.report({"ERROR"}, self.error_message(error))
            return None
        self._reused = os.path.isfile(self._path)
        if self._reused:
            function = lambda progress, **kw: self._path  # noqa: E731 (nothing to write)
        return Generation(function, dict(kwargs, output=self._path)).start()

    def finish(self, context, job):
        """The object from a finished generation, or the report of its failure."""
        self.cleanup()
        if job.cancelled():
            self.report({"WARNING"}, "vdbnoise: cancelled")
            return {"CANCELLED"}
        if job.error is not None:
            self.report({"ERROR"}, self.error_message(job.error))
            return {"CANCELLED"}
        try:
            self.add_object(context, self._path)
        except Exception as error:
            if not self._reused:
                os.remove(self._path)
            self.report({"ERROR"}, self.error_message(error))
            return {"CANCELLED"}
        files.remove_others(self._path)
        return {"FINISHED"}

    def add_object(self, context, path):
        """The Volume datablock reading path, its material and object, made active; on a
        failure whatever was made is removed again."""
        made = []
        try:
            volume = bpy.data.volumes.new(self.label)
            made.append((bpy.data.volumes, volume))
            volume.filepath = files.blend_path(path)
            if not volume.grids.load():
                raise RuntimeError("Blender cannot read %s: %s"
                                   % (path, volume.grids.error_message))
            material = self.material()
            made.append((bpy.data.materials, material))
            volume.materials.append(material)
            obj = bpy.data.objects.new(self.label, volume)
            made.append((bpy.data.objects, obj))
            self.place(obj, context)
            context.collection.objects.link(obj)
        except Exception:
            for collection, block in reversed(made):
                collection.remove(block)
            raise
        for other in context.selected_objects:
            other.select_set(False)
        obj.select_set(True)
        context.view_layer.objects.active = obj

    def execute(self, context):
        # Scripts and the redo panel: the generation runs while Blender shows its progress.
        job = self.start(context)
        if job is None:
            return {"CANCELLED"}
        wm = context.window_manager
        wm.progress_begin(0, 100)
        try:
            while job.running():
                job.wait(0.1)
                wm.progress_update(job.percent)
        finally:
            wm.progress_end()
        return self.finish(context, job)

    def invoke(self, context, event):
        # The menu: modal, so that Esc cancels; the object appears when the file is written.
        if context.window is None:
            return self.execute(context)
        self._job = self.start(context)
        if self._job is None:
            return {"CANCELLED"}
        wm = context.window_manager
        self._timer = wm.event_timer_add(0.1, window=context.window)
        wm.progress_begin(0, 100)
        wm.modal_handler_add(self)
        self.report({"INFO"}, "vdbnoise: generating (Esc cancels)")
        return {"RUNNING_MODAL"}

    def modal(self, context, event):
        if event.type == "ESC" and event.value == "PRESS":
            self._job.cancel()
        if event.type == "TIMER":
            context.window_manager.progress_update(self._job.percent)
            if not self._job.running():
                context.window_manager.event_timer_remove(self._timer)
                context.window_manager.progress_end()
                return self.finish(context, self._job)
        return {"RUNNING_MODAL"}


class OBJECT_OT_vdbnoise_cloud_add(VolumeOperator, bpy.types.Operator):
    """Add a vdbnoise cloud volume"""

    bl_idname = "object.vdbnoise_cloud_add"
    bl_label = "vdbnoise Cloud"
    kind = "cloud"
    label = "vdbnoise Cloud"

    shape: EnumProperty(name="Shape", default="cumulus", items=[
        ("cumulus", "Cumulus", "a few spheres on a flat base"),
        ("sphere", "Sphere", "one sphere"),
        ("box", "Box", "the unit cube")])
    coverage: FloatProperty(name="Coverage", description="Filled fraction of the shape",
                            default=0.8, min=0.0, max=1.0)
    # The recipe's defaults (vdbnoise cloud --help): the README's renders use them.
    erosion: FloatProperty(name="Erosion", description="Worley erosion of the edges, below 1",
                           default=0.15, min=0.0, max=1.0)
    frequency: FloatProperty(name="Frequency", description="Noise cells per unit", default=3.0,
                             min=0.001)
    octaves: IntProperty(name="Octaves", description="Most FBm octaves", default=8, min=0,
                         max=64)

    def parameters(self):
        return {"res": self.res, "seed": self.seed, "shape": self.shape,
                "coverage": self.coverage, "erosion": self.erosion,
                "frequency": self.frequency, "octaves": self.octaves}

    def call(self, context):
        return _module().cloud, self.parameters()

    def material(self):
        return materials.cloud_material(self.density_scale)


class OBJECT_OT_vdbnoise_marble_add(VolumeOperator, bpy.types.Operator):
    """Add a vdbnoise marble block (density and a colour grid)"""

    bl_idname = "object.vdbnoise_marble_add"
    bl_label = "vdbnoise Marble"
    kind = "marble"
    label = "vdbnoise Marble"

    scale: FloatProperty(name="Scale", description="Marble's scale", default=1.0, min=0.001)
    variation: FloatProperty(name="Variation", description="Marble's variation", default=0.2,
                             min=0.0)
    octaves: IntProperty(name="Octaves", description="Most FBm octaves", default=8, min=0,
                         max=64)
    omega: FloatProperty(name="Omega", description="FBm weight ratio", default=0.5, min=0.0,
                         max=1.0)
    frequency: FloatProperty(name="Frequency", description="Noise cells per unit",
                             default=10.0, min=0.001)

    def call(self, context):
        return _module().marble, {
            "res": self.res, "seed": self.seed, "scale": self.scale,
            "variation": self.variation, "octaves": self.octaves, "omega": self.omega,
            "frequency": self.frequency}

    def material(self):
        return materials.marble_material(self.density_scale)


class OBJECT_OT_vdbnoise_field_add(VolumeOperator, bpy.types.Operator):
    """Add a vdbnoise noise field (one noise mapped to density; curl: a velocity grid)"""

    bl_idname = "object.vdbnoise_field_add"
    bl_label = "vdbnoise Noise Field"
    kind = "field"
    label = "vdbnoise Noise Field"

    noise: EnumProperty(name="Noise", items=NOISES, default="fbm")
    octaves: IntProperty(name="Octaves", description="Most octaves", default=8, min=0, max=64)
    omega: FloatProperty(name="Omega", description="Octave weight ratio", default=0.5, min=0.0,
                         max=1.0)
    frequency: FloatProperty(name="Frequency", description="Noise cells per unit", default=4.0,
                             min=0.001)
    feature: EnumProperty(name="Feature", default="F1", items=[
        (f, f, "Worley feature " + f) for f in ("F1", "F2", "F3", "F4", "F2-F1")])
    metric: EnumProperty(name="Metric", default="euclidean", items=[
        ("euclidean", "Euclidean", ""), ("manhattan", "Manhattan", ""),
        ("chebyshev", "Chebyshev", "")])
    worley_density: FloatProperty(name="Points per Cell", description="Worley feature points "
                                  "per unit cube", default=1.0, min=0.01, max=64.0)
    amplitude: FloatProperty(name="Amplitude", description="Curl: scale of the potential",
                             default=1.0, min=0.0)

    def call(self, context):
        kwargs = {"res": self.res, "seed": self.seed, "frequency": self.frequency}
        if self.noise == "worley":
            kwargs.update(feature=self.feature, metric=self.metric,
                          density=self.worley_density)
        elif self.noise != "perlin":
            kwargs.update(octaves=self.octaves)
            if self.noise != "curl" or self.omega != 0.5:
                kwargs.update(omega=self.omega)  # curl's potential has its own default
        if self.noise == "curl":
            kwargs.update(amplitude=self.amplitude)
        return _module().field, dict(kwargs, noise=self.noise)

    def material(self):
        return materials.field_material(self.density_scale, self.noise == "curl")

    def draw(self, context):
        layout = self.layout
        layout.prop(self, "noise")
        for name in ("res", "seed", "size", "frequency"):
            layout.prop(self, name)
        if self.noise == "worley":
            for name in ("feature", "metric", "worley_density"):
                layout.prop(self, name)
        elif self.noise != "perlin":
            layout.prop(self, "octaves")
            layout.prop(self, "omega")
        if self.noise == "curl":
            layout.prop(self, "amplitude")
        layout.prop(self, "density_scale")


class OBJECT_OT_vdbnoise_mesh_cloud_add(VolumeOperator, bpy.types.Operator):
    """Add a vdbnoise cloud filling the active mesh (its world-space shape)"""

    bl_idname = "object.vdbnoise_mesh_cloud_add"
    bl_label = "vdbnoise Cloud from Selected Mesh"
    kind = "meshcloud"
    label = "vdbnoise Mesh Cloud"

    coverage: FloatProperty(name="Coverage", description="Filled fraction of the shape",
                            default=0.8, min=0.0, max=1.0)
    erosion: FloatProperty(name="Erosion", description="Worley erosion of the edges, below 1",
                           default=0.15, min=0.0, max=1.0)
    frequency: FloatProperty(name="Frequency", description="Noise cells per metre",
                             default=4.0, min=0.001)

    @classmethod
    def poll(cls, context):
        obj = context.active_object
        return obj is not None and obj.type == "MESH"

    def call(self, context):
        obj = context.active_object
        self._mesh_folder = tempfile.mkdtemp(prefix="vdbnoise-mesh-")
        mesh_path = os.path.join(self._mesh_folder, "shape.obj")
        if files.write_mesh_obj(obj, context.evaluated_depsgraph_get(), mesh_path) == 0:
            raise ValueError("the mesh '%s' has no faces" % obj.name)
        kwargs = {"res": self.res, "seed": self.seed, "coverage": self.coverage,
                  "erosion": self.erosion, "frequency": self.frequency,
                  "shape": "file", SHAPE_FILE_KEY: mesh_path,
                  "size": 0.0}  # the mesh gives the world size and place
        return _module().cloud, kwargs

    def key_parameters(self, kwargs):
        # The mesh's content, not the temporary file's name.
        return dict(kwargs, **{SHAPE_FILE_KEY: files.file_crc(kwargs[SHAPE_FILE_KEY])})

    def start(self, context):
        self._mesh_folder = None
        return super().start(context)

    def cleanup(self):
        folder = getattr(self, "_mesh_folder", None)
        if folder:
            for name in os.listdir(folder):
                os.remove(os.path.join(folder, name))
            os.rmdir(folder)
            self._mesh_folder = None

    def place(self, obj, context):
        pass  # the grids are in world space, where the mesh is

    def material(self):
        return materials.cloud_material(self.density_scale)

    def error_message(self, error):
        text = str(error)
        if "'cloud.%s' is not a known key" % SHAPE_FILE_KEY in text:
            return "vdbnoise: %s (the bundled module does not know '%s')" % (
                NO_MESH_SUPPORT, SHAPE_FILE_KEY)
        return "vdbnoise: %s" % text


CLASSES = (OBJECT_OT_vdbnoise_cloud_add, OBJECT_OT_vdbnoise_marble_add,
           OBJECT_OT_vdbnoise_field_add, OBJECT_OT_vdbnoise_mesh_cloud_add)
