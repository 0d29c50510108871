"""The Zarr working store (run -o OUT.zarr): the NetCDF result's data and attributes, each
block written once by the task that made it, a resume from the verified blocks after any
kill, a flipped byte caught, foreign stores not mixed in, one line for a disk or folder that
refuses, and the same bytes from a cluster of separate worker processes."""

import os
import random
import shutil
import signal
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import pytest
import xarray as xr
import yaml

import pipeline.io.zarrstore as zs
import pipeline.point as point_module
from pipeline.cli import main
from pipeline.errors import ShardWarning

ROOT = Path(__file__).resolve().parents[1]
EQ = {
    "name": "zeq",
    "model": "equilibrium",
    "material": {"phi": 30, "delta": 15},
    "wall": "paper",  # no return map (a Coulomb wall caps 1 %): these tests are about stores
    "effects": {"internal_friction": {"zeta": 0.1}, "wall_friction": {"zeta": 0.1}},
    "grid": {"dx": 0.05, "depth": 2.0},
    "ensemble": {"realizations": 40, "chunk": 10, "seed": 3},
    "output": {"fields": ["sigma_yy", "sigma_xy"], "y_every": 5},
}


def write(path: Path, raw) -> Path:
    path.write_text(yaml.safe_dump(raw))
    return path


def cli(capsys, *argv) -> tuple[int, str, str]:
    status = main([str(a) for a in argv])
    c = capsys.readouterr()
    return status, c.out, c.err


def same_data(a: xr.Dataset, b: xr.Dataset) -> None:
    assert set(a.variables) == set(b.variables)
    for name in b.variables:
        np.testing.assert_array_equal(a[name].values, b[name].values, err_msg=name)
        assert a[name].dtype == b[name].dtype, name


def same_attrs(a: xr.Dataset, b: xr.Dataset) -> None:
    skip = {"history"}
    assert set(a.attrs) == set(b.attrs)
    for k in set(b.attrs) - skip:
        assert str(a.attrs[k]) == str(b.attrs[k]), k
    for name in b.variables:
        assert a[name].attrs == b[name].attrs, name


@pytest.fixture(scope="module")
def reference(tmp_path_factory):
    """The scene's NetCDF result, float64 and float32 storage."""
    d = tmp_path_factory.mktemp("ref")
    scene = write(d / "s.yaml", EQ)
    out = {}
    for f32 in (False, True):
        path = d / f"ref{'32' if f32 else ''}.nc"
        assert main(["run", str(scene), "-o", str(path), *(["--float32"] if f32 else [])]) == 0
        out[f32] = path
    return out


@pytest.mark.parametrize("float32", [False, True])
def test_a_store_holds_the_netcdf_results_data_and_attributes(tmp_path, capsys, reference, float32):
    scene = write(tmp_path / "s.yaml", EQ)
    store = tmp_path / "r.zarr"
    flags = ["--float32"] if float32 else []
    assert cli(capsys, "run", scene, "-o", store, *flags)[0] == 0
    with xr.open_zarr(store) as a, xr.open_dataset(reference[float32]) as b:
        same_data(a, b)
        same_attrs(a, b)
        assert a.sigma_yy.encoding["chunks"][0] == EQ["ensemble"]["chunk"]
        assert "binstress" not in a.variables  # the store's own group stays out of sight
    # no shard folder, no temporary: the store is the only thing written
    assert sorted(p.name for p in tmp_path.iterdir()) == ["r.zarr", "s.yaml"]
    # the archive file of the store is the NetCDF result
    nc = tmp_path / "r.nc"
    assert cli(capsys, "export", store, "-o", nc)[0] == 0
    with xr.open_dataset(nc) as a, xr.open_dataset(reference[float32]) as b:
        same_data(a, b)
        same_attrs(a, b)


@pytest.mark.parametrize("float32", [False, True])
def test_chunks_written_directly_are_zarrs_own_bytes(tmp_path, capsys, reference, float32):
    """A block that is one chunk is written as its chunk file directly, from the block's
    own memory: the bytes zarr's own encoder writes for the same array, the run's last
    chunk padded as zarr pads it; and the data those of the NetCDF run."""
    import zarr

    raw = {**EQ, "ensemble": {**EQ["ensemble"], "realizations": 35}}  # an edge chunk of 5
    scene = write(tmp_path / "s.yaml", raw)
    flags = ["--float32"] if float32 else []
    nc = tmp_path / "r.nc"
    assert cli(capsys, "run", scene, "-o", nc, *flags)[0] == 0
    store = tmp_path / "r.zarr"
    assert cli(capsys, "run", scene, "-o", store, *flags)[0] == 0
    with xr.open_zarr(store) as a, xr.open_dataset(nc) as b:
        same_data(a, b)
    for name in ("sigma_yy", "sigma_xy"):
        ours = zarr.open_array(store / name, mode="r")
        ref = zarr.open_group(tmp_path / f"ref{name}.zarr", mode="w")
        theirs = ref.create_array(name, shape=ours.shape, chunks=ours.chunks,
                                  dtype=ours.dtype, compressors=ours.compressors,
                                  fill_value=ours.fill_value)  # fmt: skip
        theirs[:] = ours[:]
        files = sorted((store / name / "c").rglob("*"))
        chunks = [f for f in files if f.is_file()]
        assert len(chunks) == 4
        for f in chunks:
            twin = tmp_path / f"ref{name}.zarr" / name / f.relative_to(store / name)
            assert f.read_bytes() == twin.read_bytes(), f


def test_a_chunk_file_that_fails_to_write_leaves_no_file(tmp_path, monkeypatch):
    """A chunk file is whole or absent: a full disk half way leaves nothing behind."""
    import builtins

    from pipeline.io import zarrstore

    real_open = builtins.open

    class Full:
        def __init__(self, f):
            self.f, self.n = f, 0

        def __enter__(self):
            return self

        def __exit__(self, *exc):
            self.f.close()

        def write(self, b):
            self.n += 1
            if self.n > 1:
                raise OSError(28, "No space left on device")
            return self.f.write(b)

    # the module's own name open, where it looks first: nobody else's open is touched
    full = lambda p, m="r", *a, **k: Full(real_open(p, m, *a, **k))  # noqa: E731
    monkeypatch.setattr(zarrstore, "open", full, raising=False)
    with pytest.raises(OSError, match="No space"):
        zarrstore._write_chunk_file(tmp_path / "c" / "0", np.arange(10.0), b"tail")
    assert list((tmp_path / "c").iterdir()) == []


def test_show_and_reduce_read_a_store_as_a_file(tmp_path, capsys, reference):
    scene = write(tmp_path / "s.yaml", EQ)
    store = tmp_path / "r.zarr"
    assert cli(capsys, "run", scene, "-o", store)[0] == 0
    status, out, _ = cli(capsys, "show", store)
    assert status == 0 and "realization=40" in out and "sigma_yy" in out
    for path, name in ((store, "a"), (reference[False], "b")):
        assert cli(capsys, "reduce", "profiles", path, "-o", tmp_path / f"{name}.nc")[0] == 0
    with xr.open_dataset(tmp_path / "a.nc") as a, xr.open_dataset(tmp_path / "b.nc") as b:
        for v in b.data_vars:
            np.testing.assert_allclose(a[v].values, b[v].values, rtol=1e-15, atol=0)


def _killed_after(n_blocks: int, monkeypatch):
    real, done = zs.ZarrSink.write, []

    def write(self, block, ds):
        if len(done) == n_blocks:
            raise KeyboardInterrupt
        done.append(block)
        return real(self, block, ds)

    monkeypatch.setattr(zs.ZarrSink, "write", write)
    return real


@pytest.mark.parametrize("kept", [0, 1, 3])
def test_a_killed_run_resumes_from_its_verified_blocks_to_the_same_data(
    tmp_path, capsys, monkeypatch, reference, kept
):
    scene = write(tmp_path / "s.yaml", EQ)
    store = tmp_path / "r.zarr"
    real = _killed_after(kept, monkeypatch)
    status, _, err = cli(capsys, "run", scene, "--threads", 1, "-o", store)
    assert status == 130 and err.count("\n") == 1
    assert zs.store_state(store)["blocks_recorded"] == kept
    status, _, err = cli(capsys, "show", store)
    assert status == 2 and "did not finish" in err
    monkeypatch.setattr(zs.ZarrSink, "write", real)
    written = []
    monkeypatch.setattr(
        zs.ZarrSink, "write", lambda self, b, ds: (written.append(b), real(self, b, ds))
    )
    assert cli(capsys, "run", scene, "-o", store)[0] == 0
    assert len(written) == 4 - kept  # only the blocks that were not finished
    with xr.open_zarr(store) as a, xr.open_dataset(reference[False]) as b:
        same_data(a, b)


def test_a_block_half_written_when_the_kill_came_is_written_again(tmp_path, capsys, reference):
    """The region is written before its record: a kill between them leaves chunks with no
    record, which the rerun writes again. Here the chunk is truncated too."""
    scene = write(tmp_path / "s.yaml", EQ)
    store = tmp_path / "r.zarr"
    assert cli(capsys, "run", scene, "-o", store)[0] == 0
    g = zs._group(store, "r+")
    g["crc32"][2] = 0  # its record never made it
    g.attrs["complete"] = False
    chunk = next((store / "sigma_yy" / "c").glob("2/*/*"))
    chunk.write_bytes(chunk.read_bytes()[:100])
    assert cli(capsys, "run", scene, "-o", store)[0] == 0
    with xr.open_zarr(store) as a, xr.open_dataset(reference[False]) as b:
        same_data(a, b)


def test_a_flipped_byte_in_a_chunk_is_caught_and_the_block_written_again(
    tmp_path, capsys, reference
):
    scene = write(tmp_path / "s.yaml", EQ)
    store = tmp_path / "r.zarr"
    assert cli(capsys, "run", scene, "-o", store)[0] == 0
    zs._group(store, "r+").attrs["complete"] = False  # as an interrupted run leaves it
    chunk = next((store / "sigma_xy" / "c").glob("1/*/*"))
    data = bytearray(chunk.read_bytes())
    data[len(data) // 2] ^= 0x10
    chunk.write_bytes(bytes(data))
    with pytest.warns(ShardWarning, match=r"1 block\(s\) failing their checksum"):
        assert cli(capsys, "run", scene, "-o", store)[0] == 0
    with xr.open_zarr(store) as a, xr.open_dataset(reference[False]) as b:
        same_data(a, b)


def test_a_store_of_another_scene_or_code_is_emptied_not_mixed_in(
    tmp_path, capsys, monkeypatch, reference
):
    store = tmp_path / "r.zarr"
    other = write(tmp_path / "t.yaml", {**EQ, "ensemble": {**EQ["ensemble"], "seed": 4}})
    _killed_after(2, monkeypatch)
    assert cli(capsys, "run", other, "--threads", 1, "-o", store)[0] == 130
    monkeypatch.undo()
    scene = write(tmp_path / "s.yaml", EQ)
    with pytest.warns(
        ShardWarning, match="emptied the store, which held .* block.s. of another run"
    ):
        assert cli(capsys, "run", scene, "-o", store)[0] == 0
    with xr.open_zarr(store) as a, xr.open_dataset(reference[False]) as b:
        same_data(a, b)
    # edited code is another computation, as for shards
    monkeypatch.setattr(point_module, "source_hash", lambda: "edited")
    zs._group(store, "r+").attrs["complete"] = False
    with pytest.warns(ShardWarning, match="emptied the store"):
        assert cli(capsys, "run", scene, "-o", store)[0] == 0


def test_two_runs_into_one_store_are_refused(tmp_path, capsys):
    from pipeline.store import output_lock

    scene = write(tmp_path / "s.yaml", EQ)
    store = tmp_path / "r.zarr"
    with output_lock(store):
        status, _, err = cli(capsys, "run", scene, "-o", store)
    assert status == 1 and "another binstress command is writing or reading it" in err
    assert not store.exists()


def test_a_folder_that_is_not_a_store_is_not_replaced_without_force(tmp_path, capsys):
    scene = write(tmp_path / "s.yaml", EQ)
    folder = tmp_path / "r.zarr"
    folder.mkdir()
    (folder / "notes.txt").write_text("mine")
    status, _, err = cli(capsys, "run", scene, "-o", folder)
    assert status == 2 and err.count("\n") == 1 and "not a binstress store" in err
    assert (folder / "notes.txt").read_text() == "mine"
    status, _, err = cli(capsys, "run", scene, "-o", folder, "--shards")
    assert status == 2  # the folder is checked first
    assert cli(capsys, "run", scene, "-o", folder, "--force")[0] == 0
    assert zs.is_binstress_store(folder) and not (folder / "notes.txt").exists()


def test_a_full_disk_and_a_read_only_folder_are_one_line(tmp_path, capsys, monkeypatch):
    import errno

    scene = write(tmp_path / "s.yaml", EQ)
    real = zs.ZarrSink.write
    calls = []

    def full(self, block, ds):
        calls.append(block)
        if len(calls) > 1:
            raise OSError(errno.ENOSPC, "No space left on device", str(self.path))
        return real(self, block, ds)

    monkeypatch.setattr(zs.ZarrSink, "write", full)
    status, _, err = cli(capsys, "run", scene, "--threads", 1, "-o", tmp_path / "r.zarr")
    assert status == 1 and err.count("\n") == 1 and "no space left on device" in err
    monkeypatch.undo()
    before = sorted(p.name for p in tmp_path.iterdir())
    # a folder that cannot be written in (/proc: even root cannot make a file there)
    status, _, err = cli(capsys, "run", scene, "-o", "/proc/r.zarr")
    assert status == 2 and err.count("\n") == 1 and "cannot write in '/proc'" in err
    assert sorted(p.name for p in tmp_path.iterdir()) == before


def test_a_sweep_into_a_store_has_the_swept_axes_as_dimensions(tmp_path, capsys):
    raw = {**EQ, "sweep": {"phi": [25, 35]}, "output": {"fields": ["sigma_yy"], "x": [0.0],
                                                      "y": [0.5, 1.0]}}  # fmt: skip
    scene = write(tmp_path / "s.yaml", raw)
    assert cli(capsys, "run", scene, "-o", tmp_path / "sw.zarr")[0] == 0
    assert cli(capsys, "run", scene, "-o", tmp_path / "sw.nc")[0] == 0
    with xr.open_zarr(tmp_path / "sw.zarr") as a, xr.open_dataset(tmp_path / "sw.nc") as b:
        assert a.sigma_yy.dims == ("phi", "realization", "y", "x")
        same_data(a, b)


def test_kills_at_random_points_resume_to_a_clean_runs_data(tmp_path, reference):
    """SIGKILL of the whole process at random moments, then the same command: the store
    ends as the clean run's, whatever was half written."""
    scene = write(tmp_path / "s.yaml", EQ)
    store = tmp_path / "r.zarr"
    cmd = [sys.executable, "-m", "pipeline.cli", "run", str(scene), "--threads", "1", "-o",
           str(store)]  # fmt: skip
    env = {**os.environ, "PYTHONPATH": str(ROOT)}
    rng = random.Random(7)
    for _ in range(3):
        proc = subprocess.Popen(cmd, env=env, stderr=subprocess.DEVNULL, start_new_session=True)
        time.sleep(rng.uniform(1.5, 4.0))
        if proc.poll() is None:
            os.killpg(proc.pid, signal.SIGKILL)
        proc.wait()
    last = subprocess.run(cmd, env=env, capture_output=True, text=True)
    assert last.returncode == 0, last.stderr
    with xr.open_zarr(store) as a, xr.open_dataset(reference[False]) as b:
        same_data(a, b)
    assert not list(store.rglob("*.partial"))  # no interrupted chunk file left behind


def _free_port() -> int:
    import socket

    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


def test_a_cluster_of_separate_worker_processes_writes_the_threads_bytes(tmp_path, capsys):
    """`dask scheduler` and two `dask worker` processes, as on a cluster (a shared folder):
    each worker writes its blocks itself; every variable is the threads run's, byte for
    byte."""
    scene = write(tmp_path / "s.yaml", EQ)
    port = _free_port()
    address = f"tcp://127.0.0.1:{port}"
    env = {**os.environ, "PYTHONPATH": str(ROOT)}
    quiet = {"env": env, "stdout": subprocess.DEVNULL, "stderr": subprocess.DEVNULL}
    scheduler = [sys.executable, "-m", "distributed.cli.dask_scheduler", "--host", "127.0.0.1",
                 "--port", str(port), "--no-dashboard"]  # fmt: skip
    procs = [subprocess.Popen(scheduler, **quiet)]
    try:
        time.sleep(2.0)
        for _ in range(2):
            procs.append(subprocess.Popen(
                [sys.executable, "-m", "distributed.cli.dask_worker", address, "--nthreads",
                 "1", "--no-dashboard"], cwd=tmp_path, **quiet))  # fmt: skip
        from distributed import Client

        with Client(address, timeout="30s") as c:
            c.wait_for_workers(2, timeout=60)
        # the same run twice into one path on the same workers, the store removed between:
        # what a worker kept open of the first run must not stand in for the second's
        for _ in range(2):
            shutil.rmtree(tmp_path / "c.zarr", ignore_errors=True)
            run = cli(capsys, "run", scene, "--scheduler", address, "-o", tmp_path / "c.zarr")
            assert run[0] == 0, run[2]
    finally:
        for p in reversed(procs):
            p.terminate()
        for p in procs:
            p.wait(timeout=30)
    assert cli(capsys, "run", scene, "--threads", 2, "-o", tmp_path / "t.zarr")[0] == 0
    with xr.open_zarr(tmp_path / "c.zarr") as a, xr.open_zarr(tmp_path / "t.zarr") as b:
        same_data(a, b)
    for name in ("sigma_yy", "sigma_xy", "cap_events"):
        ca = sorted((tmp_path / "c.zarr" / name).rglob("*"))
        cb = sorted((tmp_path / "t.zarr" / name).rglob("*"))
        assert [p.relative_to(tmp_path / "c.zarr") for p in ca] == [
            p.relative_to(tmp_path / "t.zarr") for p in cb
        ]
        for p, q in zip(ca, cb, strict=True):
            if p.is_file() and p.name != "zarr.json":
                assert p.read_bytes() == q.read_bytes(), p
    shutil.rmtree(tmp_path / "c.zarr")
