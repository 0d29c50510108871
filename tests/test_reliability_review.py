"""The second hostile review, as a user sees it: no mixed data, no silently wrong numbers,
no traceback. Each test asserts the outcome a user meets: one line and the exit status with
nothing left behind, or data identical to a clean run's."""

import errno
import json
import os
import signal
import socket
import subprocess
import sys
import threading
import time
from pathlib import Path

import numpy as np
import pytest
import xarray as xr
import yaml

import pipeline.ensemble as ens
import pipeline.store as store
from pipeline.cli import main
from pipeline.ensemble import MANIFEST, shard_dir_for

ROOT = Path(__file__).resolve().parents[1]
SDE = {
    "name": "rev_sde",
    "model": "janssen-sde",
    "material": {"phi": 30, "delta": 15},
    "effects": {"friction_noise": {"eps": 0.3}},
    "grid": {"depth": 1.0, "dy": 0.01},
    "ensemble": {"realizations": 300, "chunk": 100, "seed": 3},
}
EQ = {
    "name": "rev_eq",
    "model": "equilibrium",
    "material": {"phi": 30, "delta": 15},
    "effects": {"internal_friction": {"zeta": 0.1}},
    "grid": {"dx": 0.05, "depth": 1.0},
    "ensemble": {"realizations": 8, "chunk": 4, "seed": 5},
    "output": {"fields": ["sigma_yy"], "x": [0.0], "y_every": 5},
}


def write(path: Path, raw) -> Path:
    path.write_text(raw if isinstance(raw, str) else yaml.safe_dump(raw))
    return path


def cli(capsys, *argv) -> tuple[int, str, str]:
    status = main([str(a) for a in argv])
    captured = capsys.readouterr()
    return status, captured.out, captured.err


def one_line(err: str) -> bool:
    return err.count("\n") == 1 and err.startswith("binstress: error: ")


def listing(folder: Path) -> set[str]:
    return {str(p.relative_to(folder)) for p in folder.rglob("*")}


def shard_names(folder: Path) -> list[str]:
    return sorted(p.name for p in folder.glob("r*.nc"))


# --- 1, 3, 5: a shard folder holds exactly its run, and says whether it is complete --------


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
    real, done = ens._compute_shard, []

    def killed(*a, **k):
        if len(done) == 2:
            raise KeyboardInterrupt
        done.append(1)
        return real(*a, **k)

    monkeypatch.setattr(ens, "_compute_shard", killed)
    status = cli(capsys, "run", scene, "--shards", "--threads", 1, "-o", out)[0]
    assert status == 130
    folder = shard_dir_for(out)
    assert not (folder / MANIFEST).exists()
    status, text, _ = cli(capsys, "show", folder)
    assert status == 1 and "INCOMPLETE" in text and "2 shard file(s)" in text
    monkeypatch.setattr(ens, "_compute_shard", real)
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


# --- 2: sweep points that would collide --------------------------------------------------

COLLIDING = [
    ({"zeta": [0.1, 0.1000001]}, "both name the point 'zeta0.1'"),
    ({"phi": [30, 30.000001]}, "both name the point 'phi30'"),
    ({"ell": [0.1, 0.1]}, "0.1 is given twice"),
    ({}, "sweep: names no axis"),
]


@pytest.mark.parametrize("sweep,message", COLLIDING)
def test_sweep_points_that_would_share_a_file_are_refused_before_any_work(
    tmp_path, capsys, sweep, message
):
    raw = {**EQ, "sweep": sweep}
    if "ell" in sweep:
        raw["effects"] = {"internal_friction": {"zeta": 0.1, "correlation_length": 0.2}}
    scene = write(tmp_path / "s.yaml", raw)
    before = listing(tmp_path)
    for command in (["validate", scene], ["run", scene, "-o", tmp_path / "r.nc"]):
        status, _, err = cli(capsys, *command)
        assert status == 2 and one_line(err) and message in err, err
    assert listing(tmp_path) == before


# --- 4: inputs and other people's files are not overwritten -------------------------------


def test_an_output_that_is_the_input_is_refused(tmp_path, capsys):
    scene = write(tmp_path / "scene.nc", SDE)  # a scene whose name ends in .nc
    status, _, err = cli(capsys, "run", scene, "-o", scene)
    assert status == 2 and one_line(err) and "is this command's input" in err
    assert yaml.safe_load(scene.read_text()) == SDE
    result = tmp_path / "a.nc"
    assert cli(capsys, "run", write(tmp_path / "s.yaml", SDE), "-o", result)[0] == 0
    before = result.read_bytes()
    status, _, err = cli(capsys, "reduce", "moments", result, "-o", result)
    assert status == 2 and one_line(err) and "is this command's input" in err
    assert result.read_bytes() == before


def test_a_file_binstress_did_not_write_is_replaced_only_with_force(tmp_path, capsys):
    scene = write(tmp_path / "s.yaml", SDE)
    notes = tmp_path / "notes.nc"
    notes.write_text("my notes")
    status, _, err = cli(capsys, "run", scene, "-o", notes)
    assert status == 2 and one_line(err) and "not a binstress result" in err and "--force" in err
    assert notes.read_text() == "my notes"
    assert cli(capsys, "run", scene, "-o", notes, "--force")[0] == 0
    assert store.is_binstress_file(notes)
    assert cli(capsys, "run", scene, "-o", notes)[0] == 0  # its own result: replaced


def test_an_empty_output_name_is_refused_not_defaulted(tmp_path, capsys, monkeypatch):
    monkeypatch.chdir(tmp_path)
    scene = write(tmp_path / "s.yaml", SDE)
    loads = tmp_path / "wheat.yaml"
    loads.write_text((ROOT / "params/scenes/wheat.yaml").read_text())
    for command, path in (("run", scene), ("loads", loads)):
        status, _, err = cli(capsys, command, path, "-o", "")
        assert status == 2 and one_line(err) and "--output = ''" in err
    assert listing(tmp_path) == {"s.yaml", "wheat.yaml"}


@pytest.mark.parametrize("suffix", [".shards", ".points"])
def test_a_file_where_the_shard_or_point_folder_goes_is_one_line(tmp_path, capsys, suffix):
    scene = write(tmp_path / "s.yaml", SDE)
    (tmp_path / f"r.nc{suffix}").write_text("in the way")
    status, _, err = cli(capsys, "run", scene, "-o", tmp_path / "r.nc")
    assert status == 2 and one_line(err) and "exists and is not a folder" in err


def test_an_unwritable_lock_is_one_line(tmp_path, capsys):
    scene = write(tmp_path / "s.yaml", SDE)
    (tmp_path / ".r.nc.lock").mkdir()  # even root cannot open a folder as the lock file
    status, _, err = cli(capsys, "run", scene, "-o", tmp_path / "r.nc")
    assert status == 2 and one_line(err) and "cannot make its lock" in err


# --- 9: values that float32 cannot hold -------------------------------------------------


def test_a_value_beyond_float32_is_refused_with_where_not_stored_as_inf(tmp_path, capsys):
    scene = write(tmp_path / "s.yaml", {**EQ, "effects": {}})
    ds = xr.Dataset(
        {"sigma_yy": (("realization", "y"), [[1.0, 4e38]])},
        coords={"realization": [0], "y": [0.0, 1.0]},
    )
    with pytest.raises(store.NonFiniteError, match=r"sigma_yy = 4e\+38 at realization = 0, y = 1"):
        store.write_atomic(ds, tmp_path / "x.nc", float32=True)
    assert not (tmp_path / "x.nc").exists()
    store.write_atomic(ds, tmp_path / "x.nc")  # float64 holds it
    status, _, err = cli(capsys, "validate", scene, "--set", "surcharge=1e39")
    assert status == 2 and one_line(err) and "surcharge" in err


# --- 12, 15: degenerate or unbounded study arguments ------------------------------------


@pytest.mark.parametrize(
    "args,message",
    [
        (["noise-grid", "--realizations", "-5"], "must be at least 2"),
        (["field-grid", "--min-nx", "100", "--max-nx", "10"], "--min-nx = 100: must be one of"),
        (["field-grid", "--min-nx", "96", "--max-nx", "12"], "must not exceed the finest"),
        (["paper-claims", "--realizations", "0"], "must be at least 2"),
        (["noise-grid", "--max-nx", "100000000"], "--max-nx = 100000000: must be one of"),
        (["field-grid", "--ell", "-1"], "must be a finite length > 0"),
        (["noise-grid", "-o", "x.txt"], "must end in .nc"),
    ],
)
def test_study_arguments_are_bounded_before_any_work(tmp_path, capsys, monkeypatch, args, message):
    monkeypatch.chdir(tmp_path)
    try:
        status = main(["study", *args])
    except SystemExit as stop:  # argparse's refusals
        status = stop.code
    err = capsys.readouterr().err
    assert status == 2 and one_line(err) and message in err, err
    assert listing(tmp_path) == set()


def test_figure_numbers_has_help_and_says_what_it_needs(tmp_path, capsys, monkeypatch):
    monkeypatch.chdir(tmp_path)
    with pytest.raises(SystemExit) as stop:
        main(["study", "figure-numbers", "--help"])
    assert (
        stop.value.code == 0 and "usage: binstress study figure-numbers" in capsys.readouterr().out
    )
    status, _, err = cli(capsys, "study", "figure-numbers")
    assert status == 2 and one_line(err) and "run snakemake --cores 2 first" in err


# --- 13, 14: resources and scheduler addresses ------------------------------------------


@pytest.mark.parametrize("flag", ["--workers", "--threads"])
def test_more_workers_or_threads_than_cores_is_refused(tmp_path, capsys, flag):
    scene = write(tmp_path / "s.yaml", SDE)
    status, _, err = cli(capsys, "run", scene, flag, 10000, "-o", tmp_path / "r.nc")
    assert status == 2 and one_line(err) and f"{flag} = 10000: more than the" in err
    assert listing(tmp_path) == {"s.yaml"}


def _silent_listener():
    srv = socket.socket()
    srv.bind(("127.0.0.1", 0))
    srv.listen(8)
    return srv, f"tcp://127.0.0.1:{srv.getsockname()[1]}"


def _http_400_server():
    srv = socket.socket()
    srv.bind(("127.0.0.1", 0))
    srv.listen(8)

    def serve():
        while True:
            try:
                conn, _ = srv.accept()
            except OSError:
                return
            conn.sendall(b"HTTP/1.1 400 Bad Request\r\nContent-Length: 0\r\n\r\n")
            conn.close()

    threading.Thread(target=serve, daemon=True).start()
    return srv, f"127.0.0.1:{srv.getsockname()[1]}"


@pytest.mark.parametrize("server", [_silent_listener, _http_400_server])
def test_an_address_that_answers_wrongly_is_one_line_within_the_timeout(tmp_path, capsys, server):
    srv, address = server()
    scene = write(tmp_path / "s.yaml", SDE)
    try:
        t0 = time.monotonic()
        status, _, err = cli(capsys, "run", scene, "--scheduler", address, "-o", tmp_path / "r.nc")
        took = time.monotonic() - t0
    finally:
        srv.close()
    assert status == 2 and one_line(err) and "not" in err and address in err, err
    assert took < ens.SCHEDULER_TIMEOUT_S + 3  # the handshake is bounded by the timeout
    assert not (tmp_path / "r.nc").exists()


def test_an_empty_scheduler_address_is_refused(tmp_path, capsys):
    scene = write(tmp_path / "s.yaml", SDE)
    status, _, err = cli(capsys, "run", scene, "--scheduler", "", "-o", tmp_path / "r.nc")
    assert status == 2 and one_line(err) and "--scheduler = ''" in err


# --- 16, 17: disks that are full, folders that cannot be written -------------------------


def test_the_disk_check_counts_the_shards_and_the_files_overhead(tmp_path, monkeypatch):
    import pipeline.limits as limits
    from pipeline.point import resolve_points
    from pipeline.scene import validate

    points = resolve_points(validate(EQ))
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
    import pipeline.limits as limits
    from pipeline.point import resolve_points
    from pipeline.scene import validate

    points = resolve_points(validate(EQ))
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

    monkeypatch.setattr(ens, "write_atomic", refused)
    status, _, err = cli(capsys, "run", scene, "--threads", 1, "-o", out)
    assert status == 1 and one_line(err) and "cannot write" in err, err
    monkeypatch.setattr(ens, "write_atomic", real)
    assert cli(capsys, "run", scene, "-o", out)[0] == 0
    clean = tmp_path / "clean.nc"
    assert cli(capsys, "run", scene, "-o", clean)[0] == 0
    with xr.open_dataset(out) as a, xr.open_dataset(clean) as b:
        np.testing.assert_array_equal(a.sigma_bar.values, b.sigma_bar.values)


# --- 18-23: tracebacks that are one line now --------------------------------------------


@pytest.mark.parametrize("value", ["abc", "", "1e3", "1.5", "inf", "10 GB", "-1", "0"])
def test_a_bad_load_limit_in_the_environment_is_one_line_when_a_file_is_read(
    tmp_path, capsys, monkeypatch, value
):
    result = tmp_path / "a.nc"
    assert cli(capsys, "run", write(tmp_path / "s.yaml", SDE), "-o", result)[0] == 0
    monkeypatch.setenv("BINSTRESS_MAX_LOAD_BYTES", value)
    status, _, err = cli(capsys, "show", result)
    assert status == 2 and one_line(err) and "BINSTRESS_MAX_LOAD_BYTES" in err
    monkeypatch.setenv("BINSTRESS_MAX_LOAD_BYTES", "100000000")
    assert cli(capsys, "show", result)[0] == 0


@pytest.mark.parametrize(
    "override,message",
    [
        ("output.y=[]", "output.y = []: keeps no level"),
        ("output.fields=[]", "output.fields = []: keeps nothing"),
        ("material.phi=" + "9" * 5000, "--set material.phi: not a usable number"),
    ],
)
def test_empty_outputs_and_huge_integers_are_refused_by_validate_and_run(
    tmp_path, capsys, override, message
):
    scene = write(tmp_path / "s.yaml", SDE)
    for command in (["validate", scene], ["run", scene, "-o", tmp_path / "r.nc"]):
        status, _, err = cli(capsys, *command, "--set", override)
        assert status == 2 and one_line(err) and message in err, err
    assert listing(tmp_path) == {"s.yaml"}


def test_validate_runs_the_checks_a_run_makes_before_its_work(tmp_path, capsys, monkeypatch):
    import pipeline.limits as limits

    scene = write(tmp_path / "s.yaml", EQ)
    monkeypatch.setattr(limits, "_available_memory", lambda: 1000)
    status, _, err = cli(capsys, "validate", scene)
    assert status == 2 and one_line(err) and "ensemble.chunk: a task would hold" in err


def test_reduce_of_a_sweep_gives_each_point_its_product(tmp_path, capsys):
    raw = {**SDE, "sweep": {"eps": [0.2, 0.3]}, "ensemble": {"realizations": 50, "chunk": 25}}
    result = tmp_path / "sw.nc"
    assert cli(capsys, "run", write(tmp_path / "s.yaml", raw), "-o", result)[0] == 0
    status, _, err = cli(capsys, "reduce", "moments", result, "-o", tmp_path / "m.nc")
    assert status == 0, err
    from pipeline.products import ensemble_moments

    with xr.open_dataset(tmp_path / "m.nc") as m, xr.open_dataset(result) as ds:
        for eps in (0.2, 0.3):
            alone = ensemble_moments(ds.sel(eps=eps).load())
            for name in alone.data_vars:
                np.testing.assert_allclose(m[name].sel(eps=eps).values, alone[name].values)


def test_plot_refuses_labels_it_does_not_take_and_formats_it_does_not_write(tmp_path, capsys):
    some = tmp_path / "p.nc"
    some.write_bytes(b"")
    status, _, err = cli(
        capsys, "plot", "noise-grid", some, "-o", tmp_path / "f.png", "--label", "a"
    )
    assert status == 2 and one_line(err) and "takes no --label" in err
    jpg = tmp_path / "f.jpg"
    status, _, err = cli(capsys, "plot", "profiles", some, "-o", jpg, "--label", "a")
    assert status == 2 and one_line(err) and ".png and .pdf" in err
    assert listing(tmp_path) == {"p.nc"}


def test_show_survives_a_variable_it_cannot_decode_and_a_closed_pipe(tmp_path, capsys):
    import netCDF4

    path = tmp_path / "vlen.nc"
    with netCDF4.Dataset(path, "w") as nc:
        nc.createDimension("n", 2)
        vl = nc.createVLType(np.int32, "ragged_t")
        v = nc.createVariable("ragged", vl, ("n",))
        v[0] = np.arange(3, dtype=np.int32)
        v[1] = np.arange(5, dtype=np.int32)
        nc.createVariable("x", "f8", ("n",))[:] = [1.0, 2.0]
    status, out, err = cli(capsys, "show", path)
    assert status == 0 and "x('n',)" in out and err == ""
    # a reader that stops after two lines: no BrokenPipeError traceback
    proc = subprocess.run(
        f"{sys.executable} -m pipeline.cli show {path} | head -1",
        shell=True, capture_output=True, text=True, cwd=ROOT,
    )  # fmt: skip
    assert proc.returncode == 0 and "Traceback" not in proc.stderr and "Error" not in proc.stderr


def test_an_effect_of_another_kind_of_scene_is_named_plainly(tmp_path, capsys):
    raw = yaml.safe_load((ROOT / "params/scenes/wheat_stochastic.yaml").read_text())
    raw["effects"] = {"friction_noise": {"eps": 0.1}}
    status, _, err = cli(capsys, "validate", write(tmp_path / "s.yaml", raw))
    assert status == 2 and one_line(err)
    assert "not an effect of a design-load scene" in err and "(it belongs to" not in err


# --- 24: SIGTERM, as a batch scheduler sends it -----------------------------------------


def test_sigterm_is_one_line_cleans_up_and_the_run_resumes(tmp_path, capsys, monkeypatch):
    scene = write(tmp_path / "s.yaml", SDE)
    out = tmp_path / "r.nc"
    real, done = ens._compute_shard, []

    def terminated(*a, **k):
        if len(done) == 2:
            os.kill(os.getpid(), signal.SIGTERM)  # handled in the main thread
            time.sleep(5)  # the main thread's handler ends the run meanwhile
        done.append(1)
        return real(*a, **k)

    monkeypatch.setattr(ens, "_compute_shard", terminated)
    before = signal.getsignal(signal.SIGTERM)
    status, _, err = cli(capsys, "run", scene, "--threads", 1, "-o", out)
    assert status == 143 and one_line(err), err
    assert "terminated (SIGTERM): 2 finished chunk(s) kept" in err
    assert signal.getsignal(signal.SIGTERM) is before  # restored for whoever called main
    assert not list(tmp_path.glob(".r.nc*")), "the temporary file and the lock are removed"
    monkeypatch.setattr(ens, "_compute_shard", real)
    assert cli(capsys, "run", scene, "-o", out)[0] == 0
    clean = tmp_path / "clean.nc"
    assert cli(capsys, "run", scene, "-o", clean)[0] == 0
    with xr.open_dataset(out) as a, xr.open_dataset(clean) as b:
        np.testing.assert_array_equal(a.sigma_bar.values, b.sigma_bar.values)


def test_a_sweep_over_phi_keeping_chosen_depths_combines_by_the_requested_depth(tmp_path, capsys):
    """Each phi has its own depth step, so the level kept for y = 1 lies at a slightly
    different depth per point: labelled by the requested depth, with the kept one beside."""
    raw = {
        **EQ,
        "output": {"fields": ["sigma_yy"], "x": [0.0], "y": [0.5, 1.0]},
        "sweep": {"phi": [25, 35]},
        "wall": "paper",  # no return map (not what is tested here)
        "effects": {"internal_friction": {"zeta": 0.05}},
    }
    out = tmp_path / "sw.nc"
    assert cli(capsys, "run", write(tmp_path / "s.yaml", raw), "-o", out)[0] == 0
    with xr.open_dataset(out) as ds:
        assert list(ds.y.values) == [0.5, 1.0] and ds.y_depth.dims == ("phi", "y")
        for phi in (25, 35):
            with xr.open_dataset(tmp_path / "sw.nc.points" / f"rev_eq_phi{phi}.nc") as one:
                np.testing.assert_array_equal(ds.sigma_yy.sel(phi=phi).values, one.sigma_yy.values)
                np.testing.assert_array_equal(ds.y_depth.sel(phi=phi).values, one.y.values)


def test_plot_of_the_wrong_product_or_of_a_sweep_is_one_line(tmp_path, capsys):
    result, prof = tmp_path / "a.nc", tmp_path / "a.profiles.nc"
    raw = {**EQ, "effects": {}, "output": {"fields": ["sigma_yy"]}}
    assert cli(capsys, "run", write(tmp_path / "s.yaml", raw), "-o", result)[0] == 0
    assert cli(capsys, "reduce", "profiles", result, "-o", prof)[0] == 0
    assert cli(capsys, "plot", "profiles", prof, "-o", tmp_path / "ok.png", "--label", "a")[0] == 0
    status, _, err = cli(
        capsys, "plot", "profiles", result, "-o", tmp_path / "f.png", "--label", "a"
    )
    assert status == 2 and one_line(err) and "do not hold what this figure draws" in err
    status, _, err = cli(capsys, "plot", "noise-grid", result, "-o", tmp_path / "g.png")
    assert status == 2 and one_line(err) and "do not hold what this figure draws" in err
    sweep = tmp_path / "sw.nc"
    swept = {**raw, "sweep": {"phi": [25, 35]}, "output": {"fields": ["sigma_yy"], "y": [0.5, 1]}}
    assert cli(capsys, "run", write(tmp_path / "t.yaml", swept), "-o", sweep)[0] == 0
    assert cli(capsys, "reduce", "profiles", sweep, "-o", tmp_path / "swp.nc")[0] == 0
    status, _, err = cli(capsys, "plot", "profiles", tmp_path / "swp.nc", "-o",
                         tmp_path / "h.png", "--label", "a")  # fmt: skip
    assert status == 2 and one_line(err) and "is a sweep over phi" in err
    assert not list(tmp_path.glob("[fgh].*"))


def test_a_sweep_says_what_it_will_cost_before_it_starts(tmp_path, capsys):
    raw = {**SDE, "sweep": {"eps": [0.1, 0.2, 0.3]}, "ensemble": {"realizations": 20}}
    status, _, err = cli(capsys, "run", write(tmp_path / "s.yaml", raw), "-o", tmp_path / "r.nc")
    assert status == 0
    note = next(line for line in err.splitlines() if "a sweep of 3 points" in line)
    assert "60 realizations" in note and "cell updates" in note and "of output" in note
