"""Cycles as the Blender tests render with it (render_default.py, render_check.py): CPU, no
denoising (Debian's Blender has no OpenImageDenoise), a transparent film, an RGBA PNG."""
import bpy


def render_alpha(scene, output, width, height, samples, bounces=None):
    """Renders scene to output and returns the alpha of every pixel (bottom row first);
    bounces sets Cycles' volume bounces when given."""
    scene.render.engine = "CYCLES"
    scene.cycles.device = "CPU"
    scene.cycles.samples = samples
    scene.cycles.use_denoising = False
    if bounces is not None:
        scene.cycles.volume_bounces = bounces
    scene.render.film_transparent = True
    scene.render.resolution_x = width
    scene.render.resolution_y = height
    scene.render.resolution_percentage = 100
    scene.render.image_settings.file_format = "PNG"
    scene.render.image_settings.color_mode = "RGBA"
    scene.render.filepath = output
    bpy.ops.render.render(write_still=True)
    return list(bpy.data.images.load(output).pixels)[3::4]
