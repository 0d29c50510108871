"""A run's shard folder: it holds exactly its run and says whether that is complete; damaged,
foreign or stale shards are recomputed, never merged; a crash at the end leaves a resumable
run and no partial file."""

import json
import warnings

import netCDF4
import numpy as np
import pytest
import xarray as xr
from support.cli_cases import (
    EQ_FILES,
    SDE,
    cli,
    shard_names,
    write,
)

import pipeline.point as point_module
import pipeline.runs as runs
from pipeline.ensemble import run_ensemble
from pipeline.errors import ShardWarning
from pipeline.io.shards import MANIFEST, shard_dir_for, shard_status
from pipeline.point import resolve, scene_key
from pipeline.scene import validate


def _shards(tmp_path, raw=EQ_FILES, **kw):
    scene = validate(raw)
    clean = run_ensemble(resolve(scene), tmp_path / "clean.nc", **kw)
    folder = run_ensemble(resolve(scene), tmp_path / "r.nc", keep_shards=True, **kw)
    with xr.open_dataset(clean) as ds:
        return scene, folder, ds.load()


def test_a_shard_run_leaves_exactly_its_own_plan_in_the_folder(tmp_path, capsys):
    out = tmp_path / "r.nc"
    scene = write(tmp_path / "s.yaml", SDE)
    assert cli(capsys, "run", scene, "--shards", "-o", out)[0] == 0
    assert len(shard_names(shard_dir_for(out))) == 3
    # fewer realizations, another seed: the old r200-300 shard must not stay to be merged
    other = write(tmp_path / "t.yaml", {**SDE, "ensemble": {**SDE["ensemble"],
                  "realizations": 200, "seed": 4}})  # fmt: skip
    with pytest.warns(UserWarning):
        assert cli(capsys, "run", other, "--shards", "-o", out)[0] == 0
    folder = shard_dir_for(out)
    assert shard_names(folder) == ["r000000000-000000100.nc", "r000000100-000000200.nc"]
    with xr.open_mfdataset(str(folder / "r*.nc"), engine="netcdf4") as ds:
        assert ds.sizes["realization"] == 200 and ds.attrs["seed"] == "4"
    # another chunk: no overlapping shards
    third = write(tmp_path / "u.yaml", {**SDE, "ensemble": {**SDE["ensemble"], "chunk": 60}})
    with pytest.warns(UserWarning):
        assert cli(capsys, "run", third, "--shards", "-o", out)[0] == 0
    assert len(shard_names(folder)) == 5
    with xr.open_mfdataset(str(folder / "r*.nc"), engine="netcdf4") as ds:
        assert ds.sizes["realization"] == 300


def test_a_killed_shard_run_is_reported_incomplete_and_a_finished_one_complete(
    tmp_path, capsys, monkeypatch
):
    out = tmp_path / "r.nc"
    scene = write(tmp_path / "s.yaml", SDE)
    real, done = runs.compute_block, []

    def killed(*a, **k):
        if len(done) == 2:
            raise KeyboardInterrupt
        done.append(1)
        return real(*a, **k)

    monkeypatch.setattr(runs, "compute_block", killed)
    status = cli(capsys, "run", scene, "--shards", "--threads", 1, "-o", out)[0]
    assert status == 130
    folder = shard_dir_for(out)
    assert not (folder / MANIFEST).exists()
    status, text, _ = cli(capsys, "show", folder)
    assert status == 1 and "INCOMPLETE" in text and "2 shard file(s)" in text
    monkeypatch.setattr(runs, "compute_block", real)
    assert cli(capsys, "run", scene, "--shards", "-o", out)[0] == 0
    status, text, _ = cli(capsys, "show", folder)
    assert status == 0 and "complete shard folder" in text and "300 realizations" in text
    record = json.loads((folder / MANIFEST).read_text())
    assert record["complete"] is True and record["seed"] == "3" and "git_commit" in record


def test_a_shard_run_removes_the_result_file_of_an_earlier_run_under_its_name(tmp_path, capsys):
    out = tmp_path / "mix.nc"
    scene = write(tmp_path / "s.yaml", SDE)
    assert cli(capsys, "run", scene, "-o", out)[0] == 0 and out.exists()
    other = write(tmp_path / "t.yaml", {**SDE, "ensemble": {**SDE["ensemble"], "seed": 9}})
    assert cli(capsys, "run", other, "--shards", "-o", out)[0] == 0
    assert not out.exists() and (shard_dir_for(out) / MANIFEST).exists()


def test_byte_flipped_shards_are_recomputed_never_merged(tmp_path):
    scene, folder, clean = _shards(tmp_path)
    rng = np.random.default_rng(0)
    shard = sorted(folder.glob("r*.nc"))[1]
    original = shard.read_bytes()
    noticed = 0
    for pos in rng.choice(len(original), size=12, replace=False):
        damaged = bytearray(original)
        damaged[pos] ^= 0xFF
        shard.write_bytes(bytes(damaged))
        with warnings.catch_warnings(record=True) as caught:
            warnings.simplefilter("always")
            out = run_ensemble(resolve(scene), tmp_path / "r.nc")
        with xr.open_dataset(out) as ds:
            np.testing.assert_array_equal(ds.sigma_yy.values, clean.sigma_yy.values)
        # a flip that was noticed was noticed in this shard (one in unused header bytes may
        # not be, and must not matter: the result above is the clean one either way)
        hits = [w for w in caught if issubclass(w.category, ShardWarning)]
        assert all(shard.name in str(w.message) for w in hits)
        noticed += bool(hits)
        folder = run_ensemble(resolve(scene), tmp_path / "r.nc", keep_shards=True)
        shard.write_bytes(original)
    # flips in the data or the structure are seen (5 of these 12); the rest fell in bytes no
    # reader uses, and the result is the clean one for all of them
    assert noticed >= 1


def test_a_flip_in_the_data_is_caught_by_the_checksum(tmp_path):
    scene, folder, clean = _shards(tmp_path)
    shard = sorted(folder.glob("r*.nc"))[0]
    with netCDF4.Dataset(shard, "a") as nc:  # a well-formed file whose numbers changed
        nc["sigma_yy"][0, 0, 0] = nc["sigma_yy"][0, 0, 0] + 1e-3
    assert shard_status(shard, scene_key(scene), range(0, 6)) == "damaged"
    with pytest.warns(ShardWarning, match="failing their checksum"):
        out = run_ensemble(resolve(scene), tmp_path / "r.nc")
    with xr.open_dataset(out) as ds:
        np.testing.assert_array_equal(ds.sigma_yy.values, clean.sigma_yy.values)


def test_shards_of_edited_code_are_recomputed(tmp_path, monkeypatch):
    scene = validate(EQ_FILES)
    monkeypatch.setattr(point_module, "source_hash", lambda: "another checkout, same version")
    run_ensemble(resolve(scene), tmp_path / "r.nc", keep_shards=True)
    monkeypatch.undo()
    with pytest.warns(ShardWarning, match="4 shard.*another scene, seed, precision or code"):
        out = run_ensemble(resolve(scene), tmp_path / "r.nc")
    clean = run_ensemble(resolve(scene), tmp_path / "clean.nc")
    with xr.open_dataset(out) as a, xr.open_dataset(clean) as b:
        xr.testing.assert_identical(a.sigma_yy, b.sigma_yy)
        assert a.attrs["source_sha256"] == b.attrs["source_sha256"]


def test_float32_shards_are_not_merged_into_a_float64_result(tmp_path):
    scene = validate(EQ_FILES)
    run_ensemble(resolve(scene), tmp_path / "r.nc", keep_shards=True, float32=True)
    with pytest.warns(ShardWarning, match="4 shard"):
        out = run_ensemble(resolve(scene), tmp_path / "r.nc")
    with xr.open_dataset(out) as ds:
        assert ds.sigma_yy.dtype == np.float64
        clean = run_ensemble(resolve(scene), tmp_path / "clean.nc")
        with xr.open_dataset(clean) as c:
            np.testing.assert_array_equal(ds.sigma_yy.values, c.sigma_yy.values)


def test_a_crash_in_the_final_step_leaves_a_resumable_run_and_no_partial_file(
    tmp_path, monkeypatch
):
    from pipeline.io.netcdf import BlockFile

    scene = validate(EQ_FILES)
    real = BlockFile.close

    def crash(*a, **k):
        raise RuntimeError("killed while finishing the result file")

    monkeypatch.setattr(BlockFile, "close", crash)
    with pytest.raises(RuntimeError):
        run_ensemble(resolve(scene), tmp_path / "r.nc")
    assert not (tmp_path / "r.nc").exists() and not list(tmp_path.glob(".r.nc*"))
    assert len(list(shard_dir_for(tmp_path / "r.nc").iterdir())) == 4
    monkeypatch.setattr(BlockFile, "close", real)
    with warnings.catch_warnings():
        warnings.simplefilter("error", ShardWarning)  # all four are reused, none recomputed
        out = run_ensemble(resolve(scene), tmp_path / "r.nc")
    clean = run_ensemble(resolve(scene), tmp_path / "clean.nc")
    with xr.open_dataset(out) as a, xr.open_dataset(clean) as b:
        xr.testing.assert_identical(a.sigma_yy, b.sigma_yy)
