"""Volumes: the grids of cloud/field/marble/run equal the CLI's files voxel for voxel."""

import json
import os
import tempfile

import numpy as np
import pyopenvdb
import pytest

import vdbnoise
from conftest import run_cli


def voxels(grid):
    """Every active value of a grid (voxels and tiles) as a sorted list."""
    return sorted((tuple(item["min"]), tuple(item["max"]),
                   tuple(np.atleast_1d(item["value"]).tolist()))
                  for item in grid.iterOnValues())


def cli_grids(tmp_path, command, *options):
    path = tmp_path / ("cli-%s.vdb" % command)
    run_cli(command, "--quiet", "-o", path, *options)
    grids, _ = pyopenvdb.readAll(str(path))
    return {g.name: g for g in grids}


def assert_same_grids(got, expected):
    assert sorted(got) == sorted(expected)
    for name in expected:
        assert got[name].activeVoxelCount() == expected[name].activeVoxelCount() > 0
        assert got[name].transform.voxelSize() == expected[name].transform.voxelSize()
        assert voxels(got[name]) == voxels(expected[name]), name


@pytest.fixture
def private_tempdir(tmp_path, monkeypatch):
    """tempfile's folder for the call, to check the temporary file is removed."""
    folder = tmp_path / "tmp"
    folder.mkdir()
    monkeypatch.setattr(tempfile, "tempdir", str(folder))
    return folder


def test_cloud_equals_cli_file(tmp_path, private_tempdir):
    grids = vdbnoise.cloud(res=24, seed=3, coverage=0.7)
    assert isinstance(grids["density"], pyopenvdb.FloatGrid)
    assert_same_grids(grids, cli_grids(tmp_path, "cloud", "--res", 24, "--seed", 3,
                                       "--coverage", 0.7))
    assert os.listdir(private_tempdir) == []


def test_cloud_shapes_and_detail(tmp_path):
    kwargs = dict(res=20, shape="sphere", erosion=0.3, detail_frequency=8, frequency=3,
                  octaves=5, omega=0.6, octave_bias=1.0, density=3)
    options = ["--res", 20, "--shape", "sphere", "--erosion", 0.3, "--detail-frequency", 8,
               "--frequency", 3, "--octaves", 5, "--omega", 0.6, "--octave-bias", 1.0,
               "--density", 3]
    assert_same_grids(vdbnoise.cloud(**kwargs), cli_grids(tmp_path, "cloud", *options))


def test_cloudscape_equals_cli_file(tmp_path):
    kwargs = dict(res=96, extent=[1200, 900, 300], cloud_size=220, coverage=0.6, seed=4, base=50)
    options = ["--res", 96, "--extent", "1200,900,300", "--cloud-size", 220, "--coverage", 0.6,
               "--seed", 4, "--base", 50]
    grids = vdbnoise.cloudscape(**kwargs)
    assert grids["density"].activeVoxelCount() > 0
    assert_same_grids(grids, cli_grids(tmp_path, "cloudscape", *options))


@pytest.mark.parametrize("noise, kwargs, options", [
    ("fbm", {}, []),
    ("worley", {"feature": "F2-F1", "density": 4, "seed": 9},
     ["--feature", "F2-F1", "--density", 4, "--seed", 9]),
    ("turbulence", {"omega": 0.6, "low": 0.2, "high": 1.0},
     ["--omega", 0.6, "--low", 0.2, "--high", 1.0]),
    ("curl", {"amplitude": 2.0, "frequency": 2}, ["--amplitude", 2.0, "--frequency", 2]),
])
def test_field_equals_cli_file(tmp_path, noise, kwargs, options):
    got = vdbnoise.field(noise, res=16, **kwargs)
    assert_same_grids(got, cli_grids(tmp_path, "field", "--res", 16, "--noise", noise, *options))
    if noise == "curl":
        assert isinstance(got["velocity"], pyopenvdb.Vec3SGrid)


def test_marble_equals_cli_file(tmp_path):
    got = vdbnoise.marble(res=12, scale=2, variation=0.5, seed=1)
    expected = cli_grids(tmp_path, "marble", "--res", 12, "--scale", 2, "--variation", 0.5,
                         "--seed", 1)
    assert_same_grids(got, expected)
    assert isinstance(got["color"], pyopenvdb.Vec3SGrid)


def test_output_writes_the_file_and_returns_its_path(tmp_path):
    path = tmp_path / "cloud.vdb"
    assert vdbnoise.cloud(res=16, output=path) == str(path)
    grids, _ = pyopenvdb.readAll(str(path))
    parameters = json.loads(grids[0]["vdbnoise_parameters"])
    assert parameters["command"] == "cloud" and parameters["res"] == 16
    assert_same_grids({g.name: g for g in grids}, cli_grids(tmp_path, "cloud", "--res", 16))


def nvdb_info(path):
    """`vdbnoise info --json` of a .nvdb file, its grids only (the file's name differs)."""
    return json.loads(run_cli("info", path, "--json"))["grids"]


def test_nano_type_and_lod_write_the_cli_file(tmp_path):
    # The output comes as a keyword after the scene is parsed: the nano type is checked against
    # it, not against the scene's own (absent) output.
    path = tmp_path / "cloud.nvdb"
    assert vdbnoise.cloud(res=16, lod=[0, 1], nano_type="fp16", output=path) == str(path)
    run_cli("cloud", "--res", 16, "--lod", "0-1", "--nano-type", "fp16", "-o",
            tmp_path / "cli.nvdb", "--quiet")
    ours, theirs = nvdb_info(path), nvdb_info(tmp_path / "cli.nvdb")
    # A brick keeps the nano type for merge, with an output or without one.
    assert sorted(vdbnoise.cloud(res=16, nano_type="fp16", brick="0/2")) == ["density"]
    assert [g["name"] for g in ours] == ["density_level_0", "density_level_1"]
    assert all(g["type"] == "fp16" for g in ours)
    assert ours == theirs


def test_returned_grids_store_a_scene_without_the_temporary_file(tmp_path, monkeypatch):
    # The grids come from a temporary file that is gone: their stored scene names no output,
    # even where the temporary folder's name is not ASCII.
    folder = tmp_path / "tmp café"
    folder.mkdir()
    monkeypatch.setattr(tempfile, "tempdir", str(folder))
    grids = vdbnoise.cloud(res=16, lod=np.array([0, 1]))
    for grid in grids.values():
        scene = json.loads(grid["vdbnoise_parameters"])
        assert scene["output"] == "" and scene["lod"] == [0, 1]
    scene["output"] = str(tmp_path / "again.vdb")
    assert vdbnoise.run(scene) == scene["output"]
    again, _ = pyopenvdb.readAll(scene["output"])
    assert_same_grids(grids, {g.name: g for g in again})


def test_run_reads_the_parameters_a_file_stores(tmp_path):
    # A file's vdbnoise_parameters is a scene: run() of it gives the same grids.
    path = tmp_path / "field.vdb"
    vdbnoise.field("worley", res=12, metric="manhattan", output=str(path))
    grids, _ = pyopenvdb.readAll(str(path))
    scene = json.loads(grids[0]["vdbnoise_parameters"])
    again = vdbnoise.run({k: v for k, v in scene.items() if k != "output"})
    assert_same_grids(again, {g.name: g for g in grids})
    second = tmp_path / "again.vdb"
    assert vdbnoise.run(scene, output=second) == str(second)
    assert vdbnoise.run(json.dumps(dict(scene, output=str(second)))) == str(second)


def test_nan_low_and_high_mean_the_natural_range(tmp_path):
    got = vdbnoise.field("fbm", res=12, low=float("nan"), high=float("nan"))
    assert_same_grids(got, cli_grids(tmp_path, "field", "--res", 12))


def test_numpy_scalars_and_threads_are_accepted(tmp_path):
    grids = vdbnoise.cloud(res=np.int64(16), seed=np.uint32(2), coverage=np.float32(0.5),
                           threads=1)
    assert_same_grids(grids, cli_grids(tmp_path, "cloud", "--res", 16, "--seed", 2,
                                       "--coverage", 0.5))
