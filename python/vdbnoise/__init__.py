"""vdbnoise: procedural noise (Perlin, FBm, turbulence, Worley, pbrt textures, curl) at points
and as OpenVDB volumes.

Point functions take an array-like of shape (N, 3) (float64, float32 or integers; nested lists;
a single point of shape (3,), or any shape (..., 3)) and return float64 numpy arrays with the
values of the C++ API and of ``vdbnoise sample``, bit for bit in double precision. The work is
threaded and runs without the GIL.

Volume functions (``cloud``, ``field``, ``marble`` without points, ``run``) take the parameters
of the matching CLI command (and the keys of a scene file) as keyword arguments. With
``output="x.vdb"`` they write that file and return its path; without, they return the grids as a
dict of ``pyopenvdb`` grids by name. ``progress=callable`` is called as ``progress(percent)``
while they run (from worker threads, with the GIL held, at most once per percent and once at the
end); returning False cancels the run: it raises ``Cancelled`` and writes no file.

Bad input raises ``ValueError`` with the library's message (``TypeError`` for an array that is not
real numbers, ``OSError`` for files), never crashes. NaN coordinates give finite values.
"""

import json as _json
import math as _math
import os as _os
import tempfile as _tempfile

from . import _vdbnoise

__version__ = _vdbnoise.__version__

#: Raised when a progress callback stops a volume run (a KeyboardInterrupt); no file is left.
Cancelled = _vdbnoise.Cancelled

__all__ = [
    "perlin", "fbm", "turbulence", "worley", "marble", "sample", "curl", "gradient",
    "cloud", "cloudscape", "field", "run", "Cancelled",
]

#: Scene keys that belong to the volume (grid and file settings), not to the command.
_VOLUME_KEYS = ("output", "res", "voxel_size", "size", "threads", "max_memory_gib", "compression", "half",
                "brick", "lod", "nano_type")


def _single(points, values):
    """Values for one point of shape (3,) as a scalar (or a (channels,) array)."""
    return values[()] if values.ndim == 0 else values


def sample(points, noise="fbm", *, octaves=8, omega=0.5, octave_bias=0.0, seed=0,
           compat="default", scale=1.0, variation=0.2, feature="F1", metric="euclidean",
           density=1.0, precision="double", dpdx=None, dpdy=None):
    """Any noise at points, as ``vdbnoise sample --noise NOISE``.

    noise: "perlin", "fbm", "turbulence", "windy", "wrinkled", "dots", "dots3d", "marble" or
    "worley". points: (..., 3); dots use x and y as pbrt's (s, t). dpdx, dpdy: optional footprint
    differentials shaped as points (both or neither; absent: point samples, so ``octaves``
    octaves). Returns float64 values of shape (...), marble (..., 3).
    """
    return _single(points, _vdbnoise.sample(
        points, noise, octaves, omega, octave_bias, seed, compat, scale, variation, feature,
        metric, density, precision, dpdx, dpdy))


def perlin(points, *, seed=0, precision="double"):
    """Perlin noise (pbrt's; seed 0 is pbrt's lattice) at points (..., 3): values (...).

    ``vdbnoise.perlin([[3.14, 42, 7]])`` is ``array([0.13691995878400012])``.
    precision: "double" or "float" (the float kernel's result, widened).
    """
    return sample(points, "perlin", seed=seed, precision=precision)


def fbm(points, *, octaves=8, omega=0.5, octave_bias=0.0, seed=0, compat="default",
        precision="double", dpdx=None, dpdy=None):
    """Fractional Brownian motion (pbrt's FBm) at points (..., 3): values (...).

    octaves: most octaves, 0..64 (a footprint may allow fewer); omega: weight ratio in [0, 1];
    octave_bias: octaves added to pbrt's count -1 - log2(footprint); compat: "default" or "pbrt"
    (pbrt-v3's arithmetic to the bit); dpdx, dpdy: optional footprints shaped as points.
    """
    return sample(points, "fbm", octaves=octaves, omega=omega, octave_bias=octave_bias,
                  seed=seed, compat=compat, precision=precision, dpdx=dpdx, dpdy=dpdy)


def turbulence(points, *, octaves=8, omega=0.5, octave_bias=0.0, seed=0, compat="default",
               precision="double", dpdx=None, dpdy=None):
    """Turbulence (sum of |noise| octaves, pbrt's) at points (..., 3): values (...).

    Parameters as for ``fbm``.
    """
    return sample(points, "turbulence", octaves=octaves, omega=omega, octave_bias=octave_bias,
                  seed=seed, compat=compat, precision=precision, dpdx=dpdx, dpdy=dpdy)


def worley(points, *, feature="F1", metric="euclidean", density=1.0, seed=0):
    """Worley cellular noise at points (..., 3): values (...).

    feature: "F1", "F2", "F3", "F4" or "F2-F1"; metric: "euclidean", "manhattan" or
    "chebyshev"; density: mean feature points per unit cube, in [0.01, 64]. Exact in double.
    """
    return sample(points, "worley", feature=feature, metric=metric, density=density, seed=seed)


def marble(points=None, **kwargs):
    """pbrt's marble: RGB at points, or a marble volume without points.

    ``marble(points, *, scale=1.0, variation=0.2, octaves=8, omega=0.5, octave_bias=0.0, seed=0,
    compat="default", precision="double", dpdx=None, dpdy=None)`` returns colours (..., 3).

    ``marble(**kw)`` makes the volume of ``vdbnoise marble`` (a density block and a Vec3 ``color``
    grid): keywords scale, variation, octaves, omega, frequency, seed and the volume keys of
    ``cloud`` (output, res, size, voxel_size, threads, max_memory_gib, compression, half, lod,
    nano_type, brick). See ``cloud`` for what it returns.
    """
    if points is None:
        return _volume("marble", kwargs)
    allowed = {"scale", "variation", "octaves", "omega", "octave_bias", "seed", "compat",
               "precision", "dpdx", "dpdy"}
    unknown = sorted(set(kwargs) - allowed)
    if unknown:
        raise TypeError("marble() got unexpected keyword arguments: " + ", ".join(unknown))
    return sample(points, "marble", **kwargs)


def curl(points, *, octaves=8.0, omega=0.5, seed=0, compat="default", precision="double"):
    """Curl-noise velocity (Bridson et al. 2007) at points (..., 3): velocities (..., 3).

    The curl of a potential of three FBm fields with ``octaves`` (continuous, 0..64) octaves and
    weight ratio ``omega`` (the C++ API's default 0.5; curl grids use 0.4). Divergence-free.
    """
    return _vdbnoise.curl(points, octaves, omega, seed, compat, precision)


def gradient(points, *, octaves=8.0, omega=0.5, seed=0, compat="default", precision="double"):
    """FBm value and analytic gradient at points (..., 3): a tuple (values (...), grads (..., 3)).

    octaves: continuous octave count, 0..64; the value equals ``fbm`` with the same octaves.
    """
    value, grad = _vdbnoise.gradient(points, octaves, omega, seed, compat, precision)
    return (value[()] if value.ndim == 0 else value), grad


def _json_value(value):
    """JSON form of numpy scalars and arrays (json.dumps knows only Python numbers and lists)."""
    if hasattr(value, "tolist"):
        return value.tolist()
    raise TypeError("%r is not a JSON value" % (value,))


def _read_grids(path):
    """The grids of a temporary .vdb file as a dict name -> pyopenvdb grid; their stored scene
    names no output (the file is gone), so that ``vdbnoise run`` asks for one."""
    import pyopenvdb  # Debian's python3-openvdb (OpenVDB 10, the library's own)
    grids, _ = pyopenvdb.readAll(path)
    written = '"output":' + _json.dumps(path, ensure_ascii=False)  # as the library spells it
    for grid in grids:
        if "vdbnoise_parameters" in grid:
            grid["vdbnoise_parameters"] = grid["vdbnoise_parameters"].replace(written,
                                                                              '"output":""')
    return {grid.name: grid for grid in grids}


def run(scene, output=None, progress=None):
    """Writes the volume a scene describes and returns it.

    scene: a dict (or JSON text) with the keys ``vdbnoise run`` reads: command ("cloud",
    "cloudscape", "marble" or "field"), the volume keys (output, res, voxel_size, threads, max_memory_gib, compression,
    half, lod, nano_type, brick) and an object named after the command with its parameters (as stored in a file's
    ``vdbnoise_parameters`` metadata). output overrides the scene's. With an output the file is
    written and its path returned; without, the grids are returned as a dict of pyopenvdb grids
    by name (a temporary file is written and removed). progress: None or a callable
    progress(percent) -> bool; a false result other than None cancels (``Cancelled``), an
    exception it raises stops the run and propagates.
    """
    text = scene if isinstance(scene, str) else _json.dumps(scene, default=_json_value)
    parsed = None
    if not output:
        try:
            parsed = _json.loads(text)
        except ValueError:
            parsed = None  # the library's parser reports it
        if output is None and isinstance(parsed, dict):
            output = parsed.get("output")
    if output:
        return _vdbnoise.run_scene_json(text, _os.fspath(output), progress)
    if isinstance(parsed, dict) and "nano_type" in parsed and not parsed.get("brick"):
        # The grids come back from a temporary .vdb: a NanoVDB type has nothing to apply to
        # (a brick's keeps it for merge, as the library does).
        raise ValueError("scene: 'nano_type' is invalid: applies to .nvdb outputs only, and there "
                         "is no output (give output='NAME.nvdb')")
    with _tempfile.TemporaryDirectory(prefix="vdbnoise-") as folder:
        path = _vdbnoise.run_scene_json(text, _os.path.join(folder, "volume.vdb"), progress)
        return _read_grids(path)


def _volume(command, kwargs):
    """The scene of one command from flat keywords, run."""
    scene = {"command": command}
    params = {}
    progress = kwargs.pop("progress", None)
    for key, value in kwargs.items():
        inside = scene if key in _VOLUME_KEYS else params
        if isinstance(value, float) and not _math.isfinite(value):
            if key in ("low", "high") and _math.isnan(value):
                continue  # NaN: the noise's natural end, as when not given
            where = key if inside is scene else command + "." + key
            raise ValueError("scene: '%s' must be finite, got %r" % (where, value))
        inside[key] = value
    scene[command] = params
    output = scene.pop("output", None)
    return run(scene, output, progress)


def cloud(**kwargs):
    """A cloud density volume, as ``vdbnoise cloud``.

    Keywords: shape ("cumulus", "sphere", "box", or "file" with shape_file: a mesh .obj, .ply,
    .stl, .gltf/.glb or a .vdb level set, placed in its own coordinates; shape_grid, up "z"|"y"),
    seed, octaves, frequency, omega, octave_bias, coverage, erosion, detail_frequency, density,
    time and wind (animation); and the volume keys output (a .vdb path), res (voxels along the
    longest side, default 128), size (world extent in metres), voxel_size, threads, max_memory_gib,
    compression ("blosc", "zip", "none"), half, lod ([first, last]: a pyramid of grids
    density_level_K, each sampled at 2^K times the voxel size), nano_type ("float", "fp16", "fp8",
    "fp4", "fpn"; with an output ending in .nvdb, which writes NanoVDB), brick ("K/N"); progress
    (a callable, see ``run``). With output: writes it and returns the path; without: returns
    {"density": pyopenvdb.FloatGrid} (or the levels' grids).
    """
    return _volume("cloud", kwargs)


def cloudscape(**kwargs):
    """Many cumulus over an area, as ``vdbnoise cloudscape``.

    Keywords: extent ([X, Y, Z] metres, Z up), cloud_size (metres), coverage (0..1), coverage_map
    (a .png or .exr of where clouds are), base (altitude of the flat bases, metres), and the cloud
    recipe's keywords of ``cloud`` (seed, billow, erosion, density, ...; no shape, coverage or
    size: the extent gives the world size); the volume keys as for ``cloud``, with res (voxels
    along the longest side) 512 by default, as on the command line.
    """
    kwargs.setdefault("res", 512)
    return _volume("cloudscape", kwargs)


def field(noise="fbm", **kwargs):
    """One noise over the unit cube mapped to density [0, 1], as ``vdbnoise field``.

    noise: any noise of ``sample`` or "curl" (a ``velocity`` Vec3 grid and density |v|/max|v|).
    Keywords: octaves, omega, octave_bias (default: the grid bias of the noise), seed, compat,
    scale, variation, feature, metric, density (Worley's), frequency, low, high, amplitude (curl)
    and the volume keys of ``cloud``. Returns the path written or a dict of pyopenvdb grids.
    """
    return _volume("field", dict(kwargs, noise=noise))
