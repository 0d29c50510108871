"""Disks that fill and folders that cannot be written: the free-space check before a run,
one line when it happens anyway, finished shards kept."""

import errno

import numpy as np
import pytest
import xarray as xr
from support.cli_cases import (
    EQ_FILES,
    EQ_SMALL,
    SDE,
    cli,
    cli_err,
    one_line,
    write,
)

import pipeline.io.shards as shards
import pipeline.limits as limits
import pipeline.store as store
from pipeline.io.shards import shard_dir_for
from pipeline.scene import validate


def test_a_full_disk_is_one_line_and_finished_shards_are_kept(tmp_path, capsys, monkeypatch):
    import errno

    scene = write(tmp_path / "s.yaml", EQ_FILES)
    out = tmp_path / "r.nc"
    real = store.write_atomic
    calls = []

    def full(ds, path, **kw):
        calls.append(path)
        if len(calls) > 2:
            raise OSError(errno.ENOSPC, "No space left on device", str(path))
        return real(ds, path, **kw)

    monkeypatch.setattr(shards, "write_atomic", full)
    status, err = cli_err(capsys, "run", str(scene), "--threads", "1", "-o", str(out))
    assert status == 1 and err.count("\n") == 1 and "no space left on device" in err
    assert len(list(shard_dir_for(out).glob("r*.nc"))) == 2


def test_the_disk_check_counts_the_shards_and_the_files_overhead(tmp_path, monkeypatch):
    from pipeline.point import resolve_points

    points = resolve_points(validate(EQ_SMALL))
    e = limits.estimate(points)
    combined = limits.disk_needed(points, e.output_bytes)
    kept = limits.disk_needed(points, e.output_bytes, keep_shards=True)
    # shards and the result at once, and a file's headers each
    assert combined == 2 * e.output_bytes + 3 * limits.FILE_OVERHEAD_BYTES
    assert kept == e.output_bytes + 3 * limits.FILE_OVERHEAD_BYTES
    monkeypatch.setattr(limits, "_free_disk", lambda out: combined - 1)
    with pytest.raises(limits.SceneError, match=r"would hold .* on disk"):
        limits.check(points, tmp_path / "r.nc")
    limits.check(points, tmp_path / "r.nc", keep_shards=True)  # fits: shards once


def test_the_disk_check_counts_what_the_output_already_holds_as_free(tmp_path, monkeypatch):
    """A resume after a full disk: the blocks a store (or the shards of a file) already
    holds are reused, not written again, so they do not count as still to write."""
    from pipeline.point import resolve_points

    points = resolve_points(validate(EQ_SMALL))
    e = limits.estimate(points)
    store_need = limits.disk_needed(points, e.output_bytes, keep_shards=True)
    out = tmp_path / "r.zarr"
    (out / "sigma_yy").mkdir(parents=True)
    (out / "sigma_yy" / "c0").write_bytes(b"\0" * (store_need // 2))  # half of it written
    monkeypatch.setattr(limits, "_free_disk", lambda o: store_need - store_need // 4)
    limits.check(points, out)  # fits: what is left to write, not all of it
    monkeypatch.setattr(limits, "_free_disk", lambda o: store_need // 4)
    with pytest.raises(limits.SceneError, match=r"would hold .* on disk"):
        limits.check(points, out)


def test_reduce_on_a_full_disk_is_one_line(tmp_path, capsys, monkeypatch):
    result = tmp_path / "a.nc"
    assert cli(capsys, "run", write(tmp_path / "s.yaml", SDE), "-o", result)[0] == 0

    class Full:
        free = 1000

    monkeypatch.setattr(store.shutil, "disk_usage", lambda p: Full)
    status, _, err = cli(capsys, "reduce", "moments", result, "-o", tmp_path / "m.nc")
    assert status == 1 and one_line(err) and "no space left on device" in err, err
    assert not (tmp_path / "m.nc").exists()


def test_a_folder_made_unwritable_mid_run_is_one_line_and_a_rerun_is_identical(
    tmp_path, capsys, monkeypatch
):
    scene = write(tmp_path / "s.yaml", SDE)
    out = tmp_path / "r.nc"
    real, done = store.write_atomic, []

    def refused(ds, path, **kw):  # what an immutable folder (chattr +i) does to a write
        done.append(path)
        if len(done) == 2:
            raise PermissionError(errno.EPERM, "Operation not permitted", str(path))
        return real(ds, path, **kw)

    monkeypatch.setattr(shards, "write_atomic", refused)
    status, _, err = cli(capsys, "run", scene, "--threads", 1, "-o", out)
    assert status == 1 and one_line(err) and "cannot write" in err, err
    monkeypatch.setattr(shards, "write_atomic", real)
    assert cli(capsys, "run", scene, "-o", out)[0] == 0
    clean = tmp_path / "clean.nc"
    assert cli(capsys, "run", scene, "-o", clean)[0] == 0
    with xr.open_dataset(out) as a, xr.open_dataset(clean) as b:
        np.testing.assert_array_equal(a.sigma_bar.values, b.sigma_bar.values)
