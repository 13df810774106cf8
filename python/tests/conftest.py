"""Shared helpers of the vdbnoise Python tests: the CLI (VDBNOISE_CLI), the pbrt references
(VDBNOISE_TEST_DATA) and random points. ctest sets both variables and PYTHONPATH=build/python."""

import csv
import io
import os
import pathlib
import subprocess

import numpy as np
import pytest

ROOT = pathlib.Path(__file__).resolve().parents[2]


def cli_path():
    return os.environ.get("VDBNOISE_CLI", str(ROOT / "build" / "cli" / "vdbnoise"))


def data_path(name):
    return pathlib.Path(os.environ.get("VDBNOISE_TEST_DATA", str(ROOT / "tests" / "data"))) / name


def run_cli(*args):
    """Runs the CLI; returns its standard output (raises on a non-zero exit)."""
    result = subprocess.run([cli_path(), *map(str, args)], capture_output=True, text=True)
    if result.returncode != 0:
        raise AssertionError("vdbnoise %s failed: %s" % (" ".join(map(str, args)), result.stderr))
    return result.stdout


def cli_sample(points, *options, dpdx=None, dpdy=None):
    """`vdbnoise sample OPTIONS` at points (N, 3), footprints optional: (N,) or (N, channels)."""
    header = ["x", "y", "z"]
    columns = [points]
    if dpdx is not None:
        header += ["dpdx_x", "dpdx_y", "dpdx_z", "dpdy_x", "dpdy_y", "dpdy_z"]
        columns += [dpdx, dpdy]
    table = np.hstack(columns)
    lines = [",".join(header)] + [",".join("%.17g" % v for v in row) for row in table]
    result = subprocess.run([cli_path(), "sample", *map(str, options)], capture_output=True,
                            text=True, input="\n".join(lines) + "\n")
    assert result.returncode == 0, result.stderr
    rows = list(csv.reader(io.StringIO(result.stdout)))[1:]
    values = np.array([[float(v) for v in row] for row in rows])
    return values[:, 0] if values.shape[1] == 1 else values


def read_reference(name):
    """A tests/data CSV as a dict column -> float64 array."""
    with open(data_path(name)) as f:
        rows = list(csv.DictReader(f))
    return {key: np.array([float(r[key]) for r in rows]) for key in rows[0]}


@pytest.fixture
def rng():
    return np.random.default_rng(16)


@pytest.fixture
def points(rng):
    """500 points in [-50, 50)³ and a few special ones (lattice points, huge, negative)."""
    p = rng.uniform(-50, 50, size=(500, 3))
    special = np.array([[0, 0, 0], [0.5, 0.5, 0.5], [3.14, 42, 7], [1e9, -1e9, 3.5],
                        [-0.25, 255.75, 256.0]])
    return np.vstack([special, p])


@pytest.fixture
def footprints(rng, points):
    """Footprint differentials spanning 1e-6 to 1 noise units (every octave count)."""
    length = 10.0 ** rng.uniform(-6, 0, size=(len(points), 1))
    return (rng.normal(size=points.shape) * length, rng.normal(size=points.shape) * length)
