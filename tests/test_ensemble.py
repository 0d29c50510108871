"""Chunked ensembles: invariant to chunking and workers, resumable, never merging bad shards."""

import os
import shutil
import signal
import subprocess
import sys
import time

import numpy as np
import pytest
import xarray as xr
import yaml

from pipeline.chunking import split_block, taper
from pipeline.ensemble import run_ensemble
from pipeline.errors import SchedulerError, ShardWarning
from pipeline.io.shards import shard_dir_for
from pipeline.point import resolve, scene_key
from pipeline.runs import chunks, run, run_block
from pipeline.scene import apply_overrides, validate

SDE = {
    "name": "ens",
    "model": "janssen-sde",
    "material": {"phi": 30, "delta": 15},
    "effects": {"friction_noise": {"eps": 0.3}},
    "grid": {"depth": 2.0, "dy": 0.01},
    "ensemble": {"realizations": 30, "chunk": 30, "seed": 4},
    "output": {"y_every": 10},
}
EQ = {
    "name": "ens_eq",
    "model": "equilibrium",
    "material": {"phi": 30, "delta": 15},
    "effects": {"internal_friction": {"zeta": 0.1}, "wall_friction": {"zeta": 0.1}},
    "grid": {"dx": 0.05, "depth": 2.0},
    "wall": "paper",
    "ensemble": {"realizations": 12, "chunk": 5, "seed": 2},
    "output": {"fields": ["sigma_yy", "sigma_xy"], "x": [0.0, 0.5], "y_every": 5},
}


def data(path):
    with xr.open_dataset(path) as ds:
        return ds.load()


@pytest.mark.parametrize("raw,var", [(SDE, "sigma_bar"), (EQ, "sigma_yy")])
@pytest.mark.parametrize("chunk", [1, 7])
def test_result_is_identical_whatever_the_chunk_size(tmp_path, raw, var, chunk):
    whole = run_ensemble(
        resolve(validate(apply_overrides(raw, ["ensemble.chunk=100"]))), tmp_path / "a.nc"
    )
    part = run_ensemble(
        resolve(validate(apply_overrides(raw, [f"ensemble.chunk={chunk}"]))), tmp_path / "b.nc"
    )
    xr.testing.assert_identical(data(whole)[var], data(part)[var])
    assert not shard_dir_for(tmp_path / "b.nc").exists()


def test_result_is_identical_on_one_and_two_worker_processes(tmp_path):
    scene = validate(apply_overrides(EQ, ["ensemble.chunk=3"]))
    one = run_ensemble(resolve(scene), tmp_path / "one.nc", workers=1)
    two = run_ensemble(resolve(scene), tmp_path / "two.nc", workers=2)
    threads = run_ensemble(resolve(scene), tmp_path / "threads.nc")
    xr.testing.assert_identical(data(one).sigma_yy, data(two).sigma_yy)
    xr.testing.assert_identical(data(one).sigma_yy, data(threads).sigma_yy)


def test_split_block_covers_the_block_in_near_equal_consecutive_pieces():
    assert split_block(range(10, 17), 2) == [range(10, 14), range(14, 17)]
    assert split_block(range(3), 5) == [range(0, 1), range(1, 2), range(2, 3)]
    assert split_block(range(4, 5), 2) == [range(4, 5)]
    pieces = split_block(range(0, 1001), 7)
    assert [r for p in pieces for r in p] == list(range(1001))
    assert max(map(len, pieces)) - min(map(len, pieces)) <= 1


@pytest.mark.parametrize(
    "length,piece,sizes",
    [
        # halve while four pieces remain (1024, 512 >= 296; 256 < 296), then ceil(256 / 74)
        (1024, 74, [512, 256, 64, 64, 64, 64]),
        (152, 74, [51, 51, 50]),  # under four pieces: near-equal ones of at most 74
        (200, 64, [50, 50, 50, 50]),
        (20, 2, [10, 5, 2, 2, 1]),
        (1, 1, [1]),
    ],
)
def test_taper_halves_a_block_then_cuts_the_rest_in_pieces_of_at_most_piece(length, piece, sizes):
    block = range(10, 10 + length)
    pieces = taper(block, piece)
    assert [r for p in pieces for r in p] == list(block)  # consecutive, covering, in order
    assert [len(p) for p in pieces] == sizes


@pytest.mark.parametrize("raw", [SDE, EQ])
def test_a_windows_last_blocks_run_in_pieces_after_the_whole_ones_same_shards_and_file(
    tmp_path, raw, monkeypatch
):
    # on n = 2 threads the last n blocks of a window are computed in pieces tapering to
    # 1/(4 n^2) of their realizations (MIN_PIECE 1 here, to split small blocks); a run of one
    # block is all pieces; one thread never splits. Shards and file: the same.
    import pipeline.chunking as chunking
    import pipeline.runs as runs

    monkeypatch.setattr(chunking, "MIN_PIECE", 1)
    started = []

    def counted(point, block):
        started.append(block)
        return run_block(point, block)

    monkeypatch.setattr(runs, "run_block", counted)
    for overrides, tail, sizes in (
        # five blocks of 2: the last two in pieces of ceil(4 / 16) = 1
        (["ensemble.realizations=10", "ensemble.chunk=2"], range(6, 10), [1, 1, 1, 1]),
        # one block of 20: halves while four pieces of ceil(20 / 16) = 2 remain, then 2s
        (["ensemble.realizations=20", "ensemble.chunk=100"], range(0, 20), [10, 5, 2, 2, 1]),
    ):
        scene = validate(apply_overrides(raw, overrides))
        started.clear()
        one = run_ensemble(resolve(scene), tmp_path / "one.nc", threads=1, keep_shards=True)
        assert sorted(started, key=lambda b: b.start) == chunks(tail.stop, scene.ensemble.chunk)
        started.clear()
        two = run_ensemble(resolve(scene), tmp_path / "two.nc", threads=2, keep_shards=True)
        split = sorted((b for b in started if b.start >= tail.start), key=lambda b: b.start)
        assert [len(b) for b in split] == sizes and [r for b in split for r in b] == list(tail)
        names = sorted(p.name for p in one.glob("*.nc"))
        assert names == sorted(p.name for p in two.glob("*.nc"))
        for name in names:
            a, b = data(one / name), data(two / name)
            a.attrs.pop("history"), b.attrs.pop("history")
            xr.testing.assert_identical(a, b)  # data_crc32 included
        for folder in (one, two):
            shutil.rmtree(folder)  # its shards and the manifest of the finished run
        a = run_ensemble(resolve(scene), tmp_path / "one.nc", threads=1)
        b = run_ensemble(resolve(scene), tmp_path / "two.nc", threads=2)
        xr.testing.assert_identical(data(a).drop_attrs(), data(b).drop_attrs())


def test_a_run_over_several_windows_is_the_same_file_and_reports_every_block(tmp_path, monkeypatch):
    import pipeline.chunking as chunking
    import pipeline.executors as executors

    scene = validate(apply_overrides(EQ, ["ensemble.realizations=11", "ensemble.chunk=2"]))
    one = data(run_ensemble(resolve(scene), tmp_path / "one.nc", threads=1))
    monkeypatch.setattr(executors, "WINDOW_PER_THREAD", 1)  # windows of two blocks: 2, 2, 2
    monkeypatch.setattr(chunking, "MIN_PIECE", 1)
    reported = []
    two = data(
        run_ensemble(resolve(scene), tmp_path / "two.nc", threads=2, progress=reported.append)
    )
    assert sorted(reported) == [1] + [2] * 5  # once a block, pieces or not
    xr.testing.assert_identical(one.drop_attrs(), two.drop_attrs())


def test_a_windows_whole_blocks_start_first_then_its_pieces_largest_first(tmp_path, monkeypatch):
    # the window's tasks for two threads, started on one: a thread pool starts tasks in
    # the order they are submitted
    import pipeline.chunking as chunking
    from pipeline.executors import Threads

    started = []

    def piece(point, b):
        started.append(b)
        return run_block(point, b)

    def whole(point, b, write, parts):
        if parts is None:
            started.append(b)
        return len(b)

    monkeypatch.setattr(chunking, "MIN_PIECE", 2)
    point = resolve(validate(apply_overrides(EQ, ["ensemble.realizations=13", "ensemble.chunk=5"])))
    tasks = Threads(2).window(point, chunks(13, 5), None, whole, piece)  # 5, 5, 3
    for fn, *args in tasks:
        fn(*args)
    # the last two blocks (5 + 3) in pieces of MIN_PIECE = 2 (8 / 16 is less): 2 + 2 + 1 and
    # 2 + 1, whole block first, then the pieces largest first
    assert started == [range(0, 5), range(5, 7), range(7, 9), range(10, 12), range(9, 10),
                       range(12, 13)]  # fmt: skip


def test_every_attribute_round_trips_and_matches_the_in_memory_run(tmp_path):
    scene = validate(EQ)
    path = run_ensemble(resolve(scene), tmp_path / "r.nc")
    mem = run(resolve(scene))
    ds = data(path)
    for k, v in mem.attrs.items():
        if k == "history":
            continue
        assert ds.attrs[k] == (v if not isinstance(v, np.generic) else v.item()), k
    for name in mem.variables:
        assert ds[name].attrs == mem[name].attrs, name
    np.testing.assert_array_equal(ds.sigma_yy.values, mem.sigma_yy.values)


@pytest.mark.parametrize(
    "raw,stored32,level", [(EQ, False, 0), (SDE, False, 0), (EQ, True, 1), (SDE, True, 0)]
)
def test_the_file_written_block_by_block_is_the_file_combined_from_the_shards(
    tmp_path, raw, stored32, level
):
    # the result file is filled as blocks land, in any order (two threads, seven blocks);
    # it must be what concatenating the shards and writing them gives: values, attributes
    # and encoding, realization only made unlimited
    import netCDF4

    from pipeline.io.netcdf import combine_shards
    from pipeline.store import write_atomic

    scene = validate(apply_overrides(raw, ["ensemble.realizations=13", "ensemble.chunk=2"]))
    kw = {"float32": stored32, "compress": level, "threads": 2}
    blocks_file = run_ensemble(resolve(scene), tmp_path / "blocks.nc", **kw)
    folder = run_ensemble(resolve(scene), tmp_path / "s.nc", keep_shards=True, **kw)
    combined = combine_shards(sorted(folder.glob("r*.nc")), resolve(scene))
    write_atomic(combined, tmp_path / "combined.nc", stored32, 2, level)
    combined.close()
    a, b = data(blocks_file), data(tmp_path / "combined.nc")
    for ds in (a, b):
        ds.attrs.pop("history")
    xr.testing.assert_identical(a, b)
    for name in a.variables:
        ea, eb = a[name].encoding, b[name].encoding
        keys = ["dtype", "zlib", "complevel", "_FillValue"]
        if name in a.data_vars:  # a coordinate along an unlimited dimension must be chunked
            keys += ["chunksizes", "contiguous"]
        for k in keys:
            assert str(ea.get(k)) == str(eb.get(k)), (name, k, ea.get(k), eb.get(k))
    with netCDF4.Dataset(blocks_file) as f, netCDF4.Dataset(tmp_path / "combined.nc") as g:
        assert [d for d in f.dimensions if f.dimensions[d].isunlimited()] == ["realization"]
        assert set(f.ncattrs()) == set(g.ncattrs())


def test_results_are_uncompressed_unless_asked(tmp_path):
    import netCDF4

    scene = validate(EQ)
    plain = run_ensemble(resolve(scene), tmp_path / "plain.nc")
    packed = run_ensemble(resolve(scene), tmp_path / "packed.nc", compress=4)
    with netCDF4.Dataset(plain) as a, netCDF4.Dataset(packed) as b:
        assert not a["sigma_yy"].filters()["zlib"]
        assert b["sigma_yy"].filters()["zlib"] and b["sigma_yy"].filters()["complevel"] == 4
    xr.testing.assert_identical(data(plain).sigma_yy, data(packed).sigma_yy)


def test_truncated_and_foreign_shards_are_recomputed_not_merged(tmp_path):
    scene = validate(EQ)
    clean = data(run_ensemble(resolve(scene), tmp_path / "clean.nc"))
    out = tmp_path / "r.nc"
    folder = shard_dir_for(out)
    folder.mkdir()
    # a truncated shard under an expected name
    (folder / "r000000000-000000005.nc").write_bytes(b"CDF\x01 truncated")
    # a complete, valid NetCDF made by another scene, under the next expected name
    other = validate(apply_overrides(EQ, ["ensemble.seed=99"]))
    foreign = run_block(resolve(other), range(5, 10))
    foreign.attrs.update(shard_key=scene_key(other), shard_start=5, shard_stop=10)
    foreign.to_netcdf(folder / "r000000005-000000010.nc")
    with pytest.warns(ShardWarning) as said:
        result = data(run_ensemble(resolve(scene), out))
    text = " ".join(str(w.message) for w in said)
    assert "made by another scene, seed, precision or code" in text
    assert "unreadable or failing their checksum" in text
    xr.testing.assert_identical(result.sigma_yy, clean.sigma_yy)


def test_shard_folder_opens_as_one_dataset(tmp_path):
    scene = validate(EQ)
    folder = run_ensemble(resolve(scene), tmp_path / "r.nc", keep_shards=True)
    with xr.open_mfdataset(str(folder / "*.nc"), combine="by_coords") as ds:
        assert ds.sizes["realization"] == 12
        np.testing.assert_array_equal(ds.sigma_yy.values, run(resolve(scene)).sigma_yy.values)


def test_a_killed_run_resumes_from_its_finished_shards(tmp_path):
    raw = apply_overrides(EQ, ["ensemble.realizations=40", "ensemble.chunk=2", "grid.depth=6.0"])
    scene_file = tmp_path / "s.yaml"
    scene_file.write_text(yaml.safe_dump(raw))
    out = tmp_path / "r.nc"
    folder = shard_dir_for(out)
    cmd = [sys.executable, "-m", "pipeline.cli", "run", str(scene_file), "-o", str(out)]
    proc = subprocess.Popen(
        cmd, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL, start_new_session=True
    )
    deadline = time.time() + 120
    while time.time() < deadline and len(list(folder.glob("r*.nc"))) < 4:
        time.sleep(0.05)
    os.killpg(proc.pid, signal.SIGKILL)
    proc.wait()
    done = {p.name: p.stat().st_mtime_ns for p in folder.glob("r*.nc")}
    assert 4 <= len(done) < 20, "the run must be killed part-way"
    assert not out.exists()
    # resume in-process, watching which shards get written
    written = []
    import pipeline.runs as runs

    real = runs.compute_block

    def spy(point, block, write, parts=None):
        written.append(f"r{block.start:09d}-{block.stop:09d}.nc")
        return real(point, block, write, parts)

    runs.compute_block = spy
    try:
        result = data(run_ensemble(resolve(validate(raw)), out))
    finally:
        runs.compute_block = real
    assert not set(written) & set(done), "finished shards were recomputed"
    assert len(written) == 20 - len(done)
    uninterrupted = data(run_ensemble(resolve(validate(raw)), tmp_path / "u.nc"))
    xr.testing.assert_identical(result.sigma_yy, uninterrupted.sigma_yy)


def test_a_bad_scheduler_address_fails_fast_and_leaves_nothing(tmp_path):
    t = time.time()
    with pytest.raises(SchedulerError, match=r"--scheduler 'tcp://127\.0\.0\.1:9': no Dask"):
        run_ensemble(resolve(validate(EQ)), tmp_path / "r.nc", scheduler="tcp://127.0.0.1:9")
    assert time.time() - t < 30
    assert list(tmp_path.iterdir()) == []


def test_a_sweep_writes_one_file_per_point_and_one_queryable_dataset(tmp_path):
    from pipeline.ensemble import run_sweep

    # each point has its own depth step (it follows the wall speed): the points line up on
    # the depths the scene asks for (tests/test_sweep_depths.py)
    raw = apply_overrides(
        EQ,
        ["sweep.phi=[25, 30]", "sweep.delta=[5, 15]", "ensemble.realizations=4",
         "output.y=[0.5, 1.0, 1.5]"],
    )  # fmt: skip
    out = run_sweep(validate(raw), tmp_path / "sweep.nc")
    assert len(list((tmp_path / "sweep.nc.points").glob("*.nc"))) == 4
    ds = data(out)
    one = run(
        resolve(
            validate(apply_overrides(raw, ["sweep=null", "material.phi=30", "material.delta=15"]))
        )
    )
    got = ds.sigma_yy.sel(phi=30, delta=15).sel(x=0, method="nearest")
    assert not ds.sigma_yy.isnull().any()
    np.testing.assert_array_equal(got.values, one.sigma_yy.sel(x=0, method="nearest").values)


@pytest.mark.parametrize("raw,var", [(SDE, "sigma_bar"), (EQ, "sigma_yy")])
def test_a_moments_only_scene_reduces_inside_the_tasks(tmp_path, raw, var):
    """Chunks keep only count/mean/m2: the combined mean and std equal the full ensemble's."""
    full = run(resolve(validate(raw)))
    red = data(
        run_ensemble(
            resolve(validate(apply_overrides(raw, ["output.reduce=moments", "ensemble.chunk=7"]))),
            tmp_path / "m.nc",
        )
    )
    assert "realization" not in red[f"{var}_mean"].dims
    np.testing.assert_allclose(
        red[f"{var}_mean"], full[var].mean("realization"), rtol=1e-12, atol=1e-15
    )
    np.testing.assert_allclose(
        red[f"{var}_std"], full[var].std("realization", ddof=1), rtol=1e-9, atol=1e-14
    )
    assert red.attrs["realizations"] == full.sizes["realization"]


def test_below_the_command_only_a_resolved_point_is_taken(tmp_path):
    """A scene is resolved once (pipeline.point.resolve); the controllers refuse a scene
    with a TypeError that names the way to a point, before any work."""
    scene = validate(SDE)
    out = tmp_path / "r.nc"
    for call in (lambda: run(scene), lambda: run_block(scene, range(2)),
                 lambda: run_ensemble(scene, out)):  # fmt: skip
        with pytest.raises(TypeError, match=r"takes a RunPoint, not \w+Scene: .*resolve\(scene\)"):
            call()
    assert list(tmp_path.iterdir()) == []
