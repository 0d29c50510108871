"""Runs stopped from outside: Ctrl-C, SIGTERM, a kill at any point of writing, a second run
into the same output; one line, what was kept, and a rerun that resumes to the same data."""

import os
import signal
import subprocess
import sys
import threading
import time

import numpy as np
import xarray as xr
from support.cli_cases import (
    EQ_FILES,
    JANSSEN,
    SDE,
    cli,
    cli_err,
    one_line,
    write,
)

import pipeline.runs as runs
import pipeline.store as store
from pipeline.ensemble import run_ensemble
from pipeline.io.shards import shard_dir_for
from pipeline.point import resolve
from pipeline.scene import apply_overrides, validate


def test_a_second_run_into_the_same_output_refuses_while_the_first_holds_it(tmp_path, capsys):
    scene = write(tmp_path / "s.yaml", EQ_FILES)
    out = tmp_path / "r.nc"
    with store.output_lock(out):
        status, err = cli_err(capsys, "run", str(scene), "-o", str(out))
    assert status == 1 and "another binstress command is writing or reading it" in err
    assert err.count("\n") == 1 and not out.exists()
    status, _ = cli_err(capsys, "run", str(scene), "-o", str(out))  # the lock is gone with it
    assert status == 0 and out.exists()


def test_a_temporary_file_of_a_killed_run_is_cleaned_by_the_next(tmp_path, capsys):
    scene = write(tmp_path / "s.yaml", JANSSEN)
    out = tmp_path / "r.nc"
    stale = tmp_path / ".r.nc.999999999.tmp"  # no such process
    stale.write_bytes(b"half a file")
    assert cli_err(capsys, "run", str(scene), "-o", str(out))[0] == 0
    assert not stale.exists() and out.exists()
    assert not list(tmp_path.glob(".r.nc*"))


def test_ctrl_c_says_in_one_line_what_was_kept_and_a_rerun_resumes(tmp_path, capsys, monkeypatch):
    scene = write(tmp_path / "s.yaml", EQ_FILES)
    out = tmp_path / "r.nc"
    real = runs.compute_block
    done = []

    def interrupted(*a, **k):
        if len(done) == 2:
            raise KeyboardInterrupt
        done.append(1)
        return real(*a, **k)

    monkeypatch.setattr(runs, "compute_block", interrupted)
    status, err = cli_err(capsys, "run", str(scene), "--threads", "1", "-o", str(out))
    assert status == 130 and err.count("\n") == 1
    assert "2 finished chunk(s) kept" in err and "resume" in err
    monkeypatch.setattr(runs, "compute_block", real)
    assert cli_err(capsys, "run", str(scene), "-o", str(out))[0] == 0
    clean = run_ensemble(resolve(validate(EQ_FILES)), tmp_path / "clean.nc")
    with xr.open_dataset(out) as a, xr.open_dataset(clean) as b:
        np.testing.assert_array_equal(a.sigma_yy.values, b.sigma_yy.values)


def test_kills_at_random_points_of_shard_writing_and_combine_lose_nothing(tmp_path, capsys):
    """SIGKILL a real run three times, at random points (while shards are written, and once
    in the final combine); the fourth run finishes, equals an uninterrupted run, and leaves
    no temporary file."""
    import signal
    import time

    raw = apply_overrides(
        EQ_FILES, ["ensemble.realizations=40", "ensemble.chunk=4", "grid.depth=4.0"]
    )
    scene = write(tmp_path / "s.yaml", raw)
    out = tmp_path / "r.nc"
    folder = shard_dir_for(out)
    cmd = [
        sys.executable,
        "-m",
        "pipeline.cli",
        "run",
        str(scene),
        "--threads",
        "1",
        "-o",
        str(out),
    ]
    clean = run_ensemble(resolve(validate(raw)), tmp_path / "clean.nc")
    with xr.open_dataset(clean) as c:
        expected = c.sigma_yy.load()
    rng = np.random.default_rng(1)
    for target in (int(rng.integers(1, 5)), int(rng.integers(5, 9)), 10):
        proc = subprocess.Popen(
            cmd, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL, start_new_session=True
        )
        deadline = time.time() + 120
        while time.time() < deadline and len(list(folder.glob("r*.nc"))) < target:
            time.sleep(0.01)
        if target == 10:  # all shards are there: the run is combining
            time.sleep(float(rng.uniform(0.0, 0.3)))
        os.killpg(proc.pid, signal.SIGKILL)
        proc.wait()
        if out.exists():  # killed after the rename: a file that exists is complete
            with xr.open_dataset(out) as a:
                xr.testing.assert_identical(a.sigma_yy, expected)
    assert cli_err(capsys, "run", str(scene), "-o", str(out))[0] == 0
    with xr.open_dataset(out) as a, xr.open_dataset(clean) as b:
        xr.testing.assert_identical(a.sigma_yy, b.sigma_yy)
        assert a.attrs["cap_events_total"] == b.attrs["cap_events_total"]
    assert not list(tmp_path.glob(".r.nc*")) and not folder.exists()


def test_sigterm_is_one_line_cleans_up_and_the_run_resumes(tmp_path, capsys, monkeypatch):
    scene = write(tmp_path / "s.yaml", SDE)
    out = tmp_path / "r.nc"
    real, done = runs.compute_block, []

    def terminated(*a, **k):
        if len(done) == 2:
            # to the main thread, where the handler runs: a signal to the process may land
            # on this thread instead, and the main thread, blocked in its wait for the
            # tasks, then runs the handler only after this task ends
            signal.pthread_kill(threading.main_thread().ident, signal.SIGTERM)
            time.sleep(5)  # the main thread's handler ends the run meanwhile
        done.append(1)
        return real(*a, **k)

    monkeypatch.setattr(runs, "compute_block", terminated)
    before = signal.getsignal(signal.SIGTERM)
    status, _, err = cli(capsys, "run", scene, "--threads", 1, "-o", out)
    assert status == 143 and one_line(err), err
    assert "terminated (SIGTERM): 2 finished chunk(s) kept" in err
    assert signal.getsignal(signal.SIGTERM) is before  # restored for whoever called main
    assert not list(tmp_path.glob(".r.nc*")), "the temporary file and the lock are removed"
    monkeypatch.setattr(runs, "compute_block", real)
    assert cli(capsys, "run", scene, "-o", out)[0] == 0
    clean = tmp_path / "clean.nc"
    assert cli(capsys, "run", scene, "-o", clean)[0] == 0
    with xr.open_dataset(out) as a, xr.open_dataset(clean) as b:
        np.testing.assert_array_equal(a.sigma_bar.values, b.sigma_bar.values)
