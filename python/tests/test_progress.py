"""Volume runs with a progress callback: percentages reported, the same file, cancel and errors
leave no file."""

import os
import threading

import pyopenvdb
import pytest

import vdbnoise


def voxels(path):
    """Every active value of the file's density grid (the file's header has a random UUID)."""
    grid = pyopenvdb.read(path, "density")
    return sorted((tuple(item["min"]), tuple(item["max"]), item["value"])
                  for item in grid.iterOnValues())


def test_progress_reports_percent_and_changes_nothing(tmp_path):
    seen = []
    lock = threading.Lock()

    def progress(percent):
        with lock:
            seen.append(percent)
        return True

    plain = vdbnoise.cloud(output=str(tmp_path / "plain.vdb"), res=48, seed=3)
    watched = vdbnoise.cloud(output=str(tmp_path / "watched.vdb"), res=48, seed=3,
                             progress=progress)
    assert seen and all(0 <= p <= 100 for p in seen)
    assert seen[-1] == 100
    # Rising percentages, then the final check once sampling is over (again 100).
    assert seen[:-1] == sorted(set(seen[:-1])) and seen[-1] == 100
    assert voxels(plain) == voxels(watched)


def test_none_result_continues(tmp_path):
    path = vdbnoise.field("perlin", output=str(tmp_path / "f.vdb"), res=16,
                          progress=lambda percent: None)
    assert os.path.isfile(path)


@pytest.mark.parametrize("res", [8, 64])
def test_false_cancels_and_writes_nothing(tmp_path, res):
    calls = []

    def progress(percent):
        calls.append(percent)
        return False

    path = tmp_path / "cancelled.vdb"
    with pytest.raises(vdbnoise.Cancelled):
        vdbnoise.marble(output=str(path), res=res, progress=progress)
    assert calls
    assert not path.exists() and os.listdir(tmp_path) == []
    assert issubclass(vdbnoise.Cancelled, KeyboardInterrupt)


def test_callback_error_propagates(tmp_path):
    def progress(percent):
        raise ZeroDivisionError("from the callback")

    with pytest.raises(ZeroDivisionError, match="from the callback"):
        vdbnoise.cloud(output=str(tmp_path / "c.vdb"), res=32, progress=progress)
    assert os.listdir(tmp_path) == []


def test_grids_with_progress():
    seen = []
    grids = vdbnoise.field("curl", res=16, progress=seen.append)
    assert sorted(grids) == ["density", "velocity"] and seen


def test_progress_must_be_callable(tmp_path):
    with pytest.raises(TypeError, match="callable"):
        vdbnoise.cloud(output=str(tmp_path / "c.vdb"), res=8, progress=3)
