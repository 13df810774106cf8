"""Bad input: a Python exception with the library's message, never a crash."""

import numpy as np
import pytest

import vdbnoise

GOOD = np.array([[1.0, 2.0, 3.0]])


@pytest.mark.parametrize("points", [
    [[1, 2]], [1, 2, 3, 4], np.zeros((5, 2)), np.zeros((2, 3, 4)), 5.0, [], np.zeros((3, 0)),
])
@pytest.mark.parametrize("function", [vdbnoise.fbm, vdbnoise.perlin, vdbnoise.marble,
                                      vdbnoise.curl, vdbnoise.gradient])
def test_wrong_shapes_raise_value_error(function, points):
    with pytest.raises(ValueError, match="shape"):
        function(points)


@pytest.mark.parametrize("points", [
    [["a", "b", "c"]], np.array([[1, 2, 3]], dtype=complex), np.array([[True, False, True]]),
    np.array([[1, 2, None]], dtype=object), "xyz",
])
def test_wrong_dtypes_raise_type_error(points):
    with pytest.raises(TypeError, match="dtype"):
        vdbnoise.fbm(points)
    with pytest.raises(TypeError, match="dtype"):
        vdbnoise.curl(points)


def test_ragged_lists_raise():
    with pytest.raises((TypeError, ValueError)):
        vdbnoise.fbm([[1, 2, 3], [4, 5]])


@pytest.mark.parametrize("call, message", [
    (lambda: vdbnoise.fbm(GOOD, omega=1.5), "omega must be in \\[0, 1\\], got 1.5"),
    (lambda: vdbnoise.fbm(GOOD, omega=float("nan")), "omega"),
    (lambda: vdbnoise.fbm(GOOD, octaves=-1), "octaves must be >= 0"),
    (lambda: vdbnoise.fbm(GOOD, octaves=65), "octaves must be at most 64"),
    (lambda: vdbnoise.fbm(GOOD, octave_bias=float("inf")), "octave bias must be finite"),
    (lambda: vdbnoise.fbm(GOOD, seed=-1), "seed"),
    (lambda: vdbnoise.fbm(GOOD, seed=2 ** 32), "seed"),
    (lambda: vdbnoise.fbm(GOOD, compat="pbrt4"), "compat"),
    (lambda: vdbnoise.fbm(GOOD, precision="half"), "precision"),
    (lambda: vdbnoise.worley(GOOD, density=100), "density must be in \\[0.01, 64\\]"),
    (lambda: vdbnoise.worley(GOOD, density=float("nan")), "density"),
    (lambda: vdbnoise.worley(GOOD, feature="F5"), "F2-F1"),
    (lambda: vdbnoise.worley(GOOD, metric="taxicab"), "chebyshev"),
    (lambda: vdbnoise.marble(GOOD, scale=0), "scale must be finite and > 0"),
    (lambda: vdbnoise.marble(GOOD, variation=float("inf")), "variation"),
    (lambda: vdbnoise.sample(GOOD, "simplex"), "perlin"),
    (lambda: vdbnoise.curl(GOOD, octaves=float("nan")), "octave count must be >= 0"),
    (lambda: vdbnoise.curl(GOOD, octaves=100), "octaves must be at most 64"),
    (lambda: vdbnoise.gradient(GOOD, omega=-0.1), "omega"),
    (lambda: vdbnoise.fbm(GOOD, dpdx=GOOD), "both footprints"),
    (lambda: vdbnoise.fbm(GOOD, dpdx=np.zeros((2, 3)), dpdy=np.zeros((2, 3))), "shape of points"),
    (lambda: vdbnoise.fbm(GOOD, dpdx=[[1, 2]], dpdy=[[1, 2]]), "dpdx must have shape"),
])
def test_bad_parameters_raise_value_error(call, message):
    with pytest.raises(ValueError, match=message):
        call()


def test_unknown_keywords_raise_type_error():
    with pytest.raises(TypeError):
        vdbnoise.fbm(GOOD, octave=3)
    with pytest.raises(TypeError, match="frequency"):
        vdbnoise.marble(GOOD, frequency=3)


@pytest.mark.parametrize("call, message", [
    (lambda: vdbnoise.cloud(res=8, coverage=2), "coverage"),
    (lambda: vdbnoise.cloud(res=0), "res"),
    (lambda: vdbnoise.cloud(res=8, shape="torus"), "shape"),
    (lambda: vdbnoise.cloud(res=8, colour=1), "'cloud.colour' is not a known key"),
    (lambda: vdbnoise.cloud(res=8.5), "'res' must be an integer"),
    (lambda: vdbnoise.cloud(res=8, octaves=65), "octaves"),
    (lambda: vdbnoise.field("simplex", res=8), "noise"),
    (lambda: vdbnoise.field("fbm", res=8, amplitude=2), "amplitude"),
    (lambda: vdbnoise.field("fbm", res=8, frequency=float("nan")),
     "'field.frequency' must be finite"),
    (lambda: vdbnoise.cloud(res=8, max_memory_gib=float("inf")),
     "'max_memory_gib' must be finite"),
    (lambda: vdbnoise.marble(res=8, omega=3), "omega"),
    (lambda: vdbnoise.run({"command": "smoke"}), "command"),
    (lambda: vdbnoise.run("{not json"), "not valid JSON"),
    (lambda: vdbnoise.run({"command": "cloud", "compression": "lz4"}), "compression"),
    (lambda: vdbnoise.cloud(res=8, lod=[2, 0]), "'lod' must be"),
    (lambda: vdbnoise.cloud(res=8, nano_type="fp16"),
     "nvdb outputs only, and there is no output"),
    (lambda: vdbnoise.cloud(res=8, nano_type="fp3", output="c.nvdb"),
     "unknown NanoVDB type .fp3."),
])
def test_bad_scenes_raise_value_error(call, message):
    with pytest.raises(ValueError, match=message):
        call()


def test_unwritable_output_raises_os_error(tmp_path):
    with pytest.raises(OSError):
        vdbnoise.cloud(res=8, output=str(tmp_path / "missing" / "cloud.vdb"))
    with pytest.raises(OSError, match="directory"):
        vdbnoise.cloud(res=8, output=str(tmp_path))
