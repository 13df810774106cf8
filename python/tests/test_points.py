"""Point evaluation: the same bits as `vdbnoise sample` and the C++ API, pbrt's references,
shapes and dtypes."""

import numpy as np
import pytest

import vdbnoise
from conftest import cli_sample, read_reference

FRACTAL_OPTIONS = [
    {},
    {"octaves": 5, "omega": 0.6},
    {"octaves": 12, "omega": 0.75, "octave_bias": 0.5, "seed": 7},
    {"compat": "pbrt", "octaves": 3},
    {"precision": "float", "seed": 99},
]


def cli_options(kwargs):
    """The CLI options of keyword arguments (octave_bias -> --octave-bias)."""
    out = []
    for key, value in kwargs.items():
        out += ["--" + key.replace("_", "-"), value]
    return out


def test_perlin_value_of_the_issue():
    assert vdbnoise.perlin([[3.14, 42, 7]])[0] == 0.13691995878400012
    assert vdbnoise.perlin([3.14, 42, 7]) == 0.13691995878400012


@pytest.mark.parametrize("kwargs", [{}, {"seed": 3}, {"precision": "float"}])
def test_perlin_matches_cli(points, kwargs):
    expected = cli_sample(points, "--noise", "perlin", *cli_options(kwargs))
    assert np.array_equal(vdbnoise.perlin(points, **kwargs), expected)


@pytest.mark.parametrize("name", ["fbm", "turbulence"])
@pytest.mark.parametrize("kwargs", FRACTAL_OPTIONS)
def test_fractals_match_cli(points, footprints, name, kwargs):
    function = getattr(vdbnoise, name)
    options = ["--noise", name] + cli_options(kwargs)
    assert np.array_equal(function(points, **kwargs), cli_sample(points, *options))
    dpdx, dpdy = footprints
    got = function(points, dpdx=dpdx, dpdy=dpdy, **kwargs)
    assert np.array_equal(got, cli_sample(points, *options, dpdx=dpdx, dpdy=dpdy))


@pytest.mark.parametrize("kwargs", [
    {}, {"feature": "F2", "metric": "manhattan"}, {"feature": "F4", "density": 0.05},
    {"feature": "F2-F1", "metric": "chebyshev", "density": 40, "seed": 5},
])
def test_worley_matches_cli(points, kwargs):
    expected = cli_sample(points, "--noise", "worley", *cli_options(kwargs))
    assert np.array_equal(vdbnoise.worley(points, **kwargs), expected)


@pytest.mark.parametrize("kwargs", [{}, {"scale": 3.0, "variation": 1.0, "octaves": 6},
                                    {"omega": 0.7, "seed": 2, "precision": "float"}])
def test_marble_matches_cli(points, footprints, kwargs):
    options = ["--noise", "marble"] + cli_options(kwargs)
    got = vdbnoise.marble(points, **kwargs)
    assert got.shape == (len(points), 3)
    assert np.array_equal(got, cli_sample(points, *options))
    dpdx, dpdy = footprints
    got = vdbnoise.marble(points, dpdx=dpdx, dpdy=dpdy, **kwargs)
    assert np.array_equal(got, cli_sample(points, *options, dpdx=dpdx, dpdy=dpdy))


@pytest.mark.parametrize("noise", ["windy", "wrinkled", "dots", "dots3d"])
def test_other_noises_through_sample_match_cli(points, footprints, noise):
    dpdx, dpdy = footprints
    got = vdbnoise.sample(points, noise, dpdx=dpdx, dpdy=dpdy)
    assert np.array_equal(got, cli_sample(points, "--noise", noise, dpdx=dpdx, dpdy=dpdy))


def test_perlin_reference():
    t = read_reference("noise.csv")
    p = np.column_stack([t["x"], t["y"], t["z"]])
    assert np.array_equal(vdbnoise.perlin(p), t["noise_double"])
    # The float kernel splits the coordinate in double (tests/TestPerlin.cc: within 1e-5).
    assert vdbnoise.perlin(p, precision="float") == pytest.approx(t["noise_double"], abs=1e-5)


def footprint_columns(t):
    return (np.column_stack([t["x"], t["y"], t["z"]]),
            np.column_stack([t["dpdx_x"], t["dpdx_y"], t["dpdx_z"]]),
            np.column_stack([t["dpdy_x"], t["dpdy_y"], t["dpdy_z"]]))


@pytest.mark.parametrize("name", ["fbm", "turbulence"])
def test_fractals_match_pbrt(name):
    # Tolerances of tests/TestFractal.cc (pbrt's own double arithmetic differs in the last bits).
    t = read_reference(name + ".csv")
    p, dpdx, dpdy = footprint_columns(t)
    function = getattr(vdbnoise, name)
    for i in range(len(p)):
        kwargs = dict(omega=t["omega"][i], octaves=int(t["maxOctaves"][i]), compat="pbrt",
                      dpdx=dpdx[i:i + 1], dpdy=dpdy[i:i + 1])
        assert function(p[i:i + 1], **kwargs)[0] == pytest.approx(t["value_double"][i], abs=1e-12)
        got = function(p[i:i + 1], precision="float", **kwargs)[0]
        assert got == pytest.approx(t["value_double"][i], abs=1e-5)


def test_marble_matches_pbrt():
    t = read_reference("marble.csv")
    p, dpdx, dpdy = footprint_columns(t)
    for i in range(len(p)):
        got = vdbnoise.marble(p[i:i + 1], dpdx=dpdx[i:i + 1], dpdy=dpdy[i:i + 1],
                              scale=t["scale"][i], variation=t["variation"][i],
                              octaves=int(t["octaves"][i]), omega=t["omega"][i], compat="pbrt")
        expected = [t["r"][i], t["g"][i], t["b"][i]]
        assert got[0] == pytest.approx(expected, abs=1e-10)


def test_windy_matches_pbrt():
    t = read_reference("windy.csv")
    p, dpdx, dpdy = footprint_columns(t)
    got = vdbnoise.sample(p, "windy", dpdx=dpdx, dpdy=dpdy, compat="pbrt")
    assert got == pytest.approx(t["value_double"], abs=1e-12)


def test_shapes(points):
    assert vdbnoise.fbm(points).shape == (len(points),)
    single = vdbnoise.fbm(points[3])
    assert np.ndim(single) == 0 and single == vdbnoise.fbm(points[3:4])[0]
    grid = points[:24].reshape(2, 4, 3, 3)
    assert vdbnoise.fbm(grid).shape == (2, 4, 3)
    assert np.array_equal(vdbnoise.fbm(grid).ravel(), vdbnoise.fbm(points[:24]))
    assert vdbnoise.fbm(np.zeros((0, 3))).shape == (0,)
    assert vdbnoise.marble(points[0]).shape == (3,)
    assert vdbnoise.curl(points).shape == (len(points), 3)
    assert vdbnoise.curl(points[0]).shape == (3,)
    value, grad = vdbnoise.gradient(points)
    assert value.shape == (len(points),) and grad.shape == (len(points), 3)
    value, grad = vdbnoise.gradient(points[0])
    assert np.ndim(value) == 0 and grad.shape == (3,)
    for result in (vdbnoise.fbm(points), vdbnoise.curl(points), vdbnoise.gradient(points)[1]):
        assert result.dtype == np.float64


def test_dtypes_and_layouts(points):
    expected = vdbnoise.fbm(points)
    as_float32 = points.astype(np.float32)
    assert np.array_equal(vdbnoise.fbm(as_float32), vdbnoise.fbm(as_float32.astype(np.float64)))
    assert np.array_equal(vdbnoise.fbm(points.tolist()), expected)
    assert np.array_equal(vdbnoise.fbm(np.asfortranarray(points)), expected)
    wide = np.zeros((len(points), 5))
    wide[:, 1:4] = points
    assert np.array_equal(vdbnoise.fbm(wide[:, 1:4]), expected)
    assert np.array_equal(vdbnoise.fbm(points[::-1]), expected[::-1])
    integers = np.array([[1, 2, 3], [-4, 5, 600]])
    assert np.array_equal(vdbnoise.fbm(integers), vdbnoise.fbm(integers.astype(float)))


def test_threaded_results_do_not_depend_on_the_split(rng):
    many = rng.uniform(-1000, 1000, size=(100000, 3))
    whole = vdbnoise.fbm(many)
    pieces = np.concatenate([vdbnoise.fbm(many[i:i + 777]) for i in range(0, 7770, 777)])
    assert np.array_equal(whole[:7770], pieces)
    velocity = vdbnoise.curl(many)
    assert np.array_equal(velocity[:300], vdbnoise.curl(many[:300]))


# Curl.h's kCurlPotentialOffsets: curl is the curl of FBm at these offsets.
CURL_OFFSETS = np.array([[0.0, 0.0, 0.0], [101.37, 53.91, 167.29], [-73.63, 139.17, -41.83]])


@pytest.mark.parametrize("kwargs", [{}, {"octaves": 4.5, "omega": 0.4, "seed": 11}])
def test_curl_is_the_curl_of_the_gradients(points, kwargs):
    g = [vdbnoise.gradient(points + offset, **kwargs)[1] for offset in CURL_OFFSETS]
    expected = np.column_stack([g[2][:, 1] - g[1][:, 2], g[0][:, 2] - g[2][:, 0],
                                g[1][:, 0] - g[0][:, 1]])
    assert np.array_equal(vdbnoise.curl(points, **kwargs), expected)


def test_gradient_value_is_fbm_and_gradient_matches_differences(points):
    for octaves in (8, 3):
        value, grad = vdbnoise.gradient(points, octaves=octaves, omega=0.6, seed=4)
        assert np.array_equal(value, vdbnoise.fbm(points, octaves=octaves, omega=0.6, seed=4))
    points = points[5:]  # central differences need coordinates far above their rounding
    value, grad = vdbnoise.gradient(points, octaves=3)
    h = 1e-6
    for axis in range(3):
        step = np.zeros(3)
        step[axis] = h
        difference = (vdbnoise.fbm(points + step, octaves=3) -
                      vdbnoise.fbm(points - step, octaves=3)) / (2 * h)
        assert np.allclose(grad[:, axis], difference, atol=1e-5)


def test_non_finite_points_give_finite_values():
    bad = np.array([[np.nan, 0, 0], [np.inf, 1, 2], [0, -np.inf, 3], [np.nan] * 3])
    footprint = np.full_like(bad, np.nan)
    results = [vdbnoise.perlin(bad), vdbnoise.fbm(bad), vdbnoise.turbulence(bad),
               vdbnoise.worley(bad), vdbnoise.marble(bad), vdbnoise.curl(bad),
               vdbnoise.fbm(bad, dpdx=footprint, dpdy=footprint),
               vdbnoise.fbm(np.ones((4, 3)), dpdx=footprint, dpdy=footprint),
               *vdbnoise.gradient(bad)]
    results += [vdbnoise.sample(bad, noise) for noise in ("windy", "wrinkled", "dots", "dots3d")]
    for result in results:
        assert np.all(np.isfinite(result))
