"""Hostile but fair input: every refusal is one line on stderr with the right exit status and
leaves nothing behind; damaged, foreign or stale shards are recomputed, never merged;
diagnostics survive every output mode; limits are checked before any work."""

import os
import warnings
from pathlib import Path

import netCDF4
import numpy as np
import pytest
import xarray as xr
import yaml

import pipeline.ensemble as ens
import pipeline.limits as limits
import pipeline.store as store
from pipeline.cli import main
from pipeline.ensemble import run_ensemble, shard_dir_for
from pipeline.errors import CapWarning, ShardWarning
from pipeline.scene import apply_overrides, validate

ROOT = Path(__file__).resolve().parents[1]
JANSSEN = {
    "name": "jan",
    "model": "janssen",
    "material": {"phi": 30, "delta": 15},
    "effects": {"friction_noise": {"eps": 0.3}},
    "grid": {"depth": 2.0, "dy": 0.01},
}
EQ = {
    "name": "rel_eq",
    "model": "equilibrium",
    "material": {"phi": 30, "delta": 15},
    "effects": {"internal_friction": {"zeta": 0.1}, "wall_friction": {"zeta": 0.1}},
    "grid": {"dx": 0.05, "depth": 2.0},
    "wall": "paper",  # no return map (a Coulomb wall caps 1 %): these tests are about files
    "ensemble": {"realizations": 24, "chunk": 6, "seed": 5},
    "output": {"fields": ["sigma_yy"], "x": [0.0, 0.5], "y_every": 5},
}


def write(path: Path, raw) -> Path:
    path.write_text(raw if isinstance(raw, str) else yaml.safe_dump(raw))
    return path


def cli(capsys, *argv) -> tuple[int, str]:
    status = main(list(argv))
    return status, capsys.readouterr().err


def listing(folder: Path) -> set[str]:
    return {str(p.relative_to(folder)) for p in folder.rglob("*")}


LAUGHS = "\n".join(
    ['a0: &a0 ["x","x","x","x","x","x","x","x","x"]']
    + [f"a{i}: &a{i} [" + ",".join([f"*a{i - 1}"] * 9) + "]" for i in range(1, 8)]
    + ["name: x", "model: janssen", "material: {phi: 30, delta: 15}"]
)

# (scene text or mapping, --set overrides, what the one line must say)
BAD_SCENES = [
    (LAUGHS, [], r"more than 10000 values after expanding its aliases"),
    ("name: x\nmodel: janssen\nmaterial: {phi: 30, delta: 15}\nmaterial: {phi: 20, delta: 5}\n",
     [], r"material: duplicate key \(line 4\)"),
    ({**JANSSEN, "materail": {"phi": 30}}, [], r"materail: unknown key; did you mean 'material'"),
    ({**JANSSEN, "description": "x" * 5000}, [], r"description.*at most 4096"),
    (JANSSEN, ["material.phi=true"], r"material.phi = True: must be a number, got bool"),
    (JANSSEN, ["material.phi='30'"], r"material.phi = '30': must be a number, got str"),
    (JANSSEN, ["ensemble.seed='7'"], r"ensemble.seed = '7': must be a whole number"),
    (JANSSEN, ["ensemble.realizations=2.5"], r"ensemble.realizations = 2.5: must be a whole"),
    (JANSSEN, ["grid.depth=.inf"], r"grid.depth = inf: must be a finite number"),
    (JANSSEN, ["grid.depth=.nan"], r"grid.depth = nan: must be a finite number"),
    (JANSSEN, ["effects.friction_noise.eps=1e300"], r"eps = 1e\+300: the exact std"),
    (JANSSEN, ["effects.friction_noise.eps=100", "grid.depth=100"], r"floating-point range"),
    (JANSSEN, ["bin={width_m: 1e200, density_kg_m3: 1e200}"], r"bin: rho g D = .* overflows"),
    (JANSSEN, ["grid={depth: [1"], r"--set grid: not valid YAML"),
    (EQ, ["wall=coulomb", "material.delta=19.1066054"],
     r"delta = 19\.1066054: .*below 19\.10660535"),
    (EQ, ["wall=paper", "material.delta=29.999999999"], r"depth steps per realization"),
    (EQ, ["grid.depth=1e9"], r"grid: .* depth steps per realization, above the soft limit"),
    (EQ, ["ensemble.realizations=1e12"], r"cell updates in all, above the soft limit"),
    (EQ, ["ensemble.realizations=5000000", "output.x=all", "output.y_every=1",
          "output.fields=[sigma_xx, sigma_xy, sigma_yy]"], r"above the soft limit of 50 GB"),
]  # fmt: skip


@pytest.mark.parametrize("text,sets,message", BAD_SCENES)
def test_a_bad_scene_is_one_line_exit_2_and_leaves_nothing(tmp_path, capsys, text, sets, message):
    import re

    scene = write(tmp_path / "s.yaml", text)
    before = listing(tmp_path)
    argv = ["run", str(scene), "-o", str(tmp_path / "out" / "r.nc")]
    status, err = cli(capsys, *argv, *[a for s in sets for a in ("--set", s)])
    assert status == 2
    assert err.count("\n") == 1 and err.startswith("binstress: error: ")
    assert re.search(message, err), err
    assert listing(tmp_path) == before


def _unreadable_scenes(tmp_path: Path) -> list[tuple[Path, str]]:
    utf16 = tmp_path / "utf16.yaml"
    utf16.write_bytes("name: x\nmodel: janssen\n".encode("utf-16"))
    latin1 = tmp_path / "latin1.yaml"
    latin1.write_bytes("name: x\ndescription: caf\xe9\n".encode("latin-1"))
    garbage = tmp_path / "garbage.yaml"
    garbage.write_bytes(bytes(range(256)) * 4)
    big = tmp_path / "big.yaml"
    big.write_text("name: x\n" + "# padding\n" * 8000)
    fifo = tmp_path / "fifo.yaml"
    os.mkfifo(fifo)
    folder = tmp_path / "folder.yaml"
    folder.mkdir()
    return [
        (utf16, "UTF-16 text; save it as UTF-8"),
        (latin1, "not UTF-8 text"),
        (garbage, "binary data"),
        (big, "a scene is at most 65536"),
        (fifo, "not a regular file"),
        (folder, "not a regular file"),
        (tmp_path / "missing.yaml", "cannot be read"),
    ]


def test_unreadable_scene_files_are_one_line_exit_2(tmp_path, capsys):
    for path, message in _unreadable_scenes(tmp_path):
        for command in ("validate", "run"):
            status, err = cli(capsys, command, str(path))
            assert status == 2 and err.count("\n") == 1 and message in err, (path, err)


def test_integral_floats_are_whole_numbers_and_yaml_1_2_floats_are_numbers(tmp_path):
    from pipeline.scene import parse_yaml

    raw = parse_yaml("ensemble: {realizations: 1e3, chunk: 100.0}")
    scene = validate({**JANSSEN, "model": "janssen-sde", **raw})
    assert scene.ensemble.realizations == 1000 and scene.ensemble.chunk == 100
    path = write(tmp_path / "s.yaml", "name: x\nmodel: janssen-sde\nmaterial: {phi: 30, delta: 15}"
                 "\nensemble: {realizations: 1e3}\n")  # fmt: skip
    from pipeline.scene import load_scene

    assert load_scene(path).ensemble.realizations == 1000


@pytest.mark.parametrize(
    "output,message",
    [
        ("folder.nc", "is a folder"),
        ("afile/x.nc", "is a file, not a folder"),
        ("/proc/x.nc", "cannot write in '/proc'"),
        ("x.txt", "must end in .nc"),
    ],
)
def test_an_output_that_cannot_be_written_is_refused_before_any_work(
    tmp_path, capsys, output, message
):
    (tmp_path / "folder.nc").mkdir()
    (tmp_path / "afile").write_text("x")
    scene = write(tmp_path / "s.yaml", EQ)
    before = listing(tmp_path)
    out = output if output.startswith("/") else str(tmp_path / output)
    status, err = cli(capsys, "run", str(scene), "-o", out)
    assert status == 2 and err.count("\n") == 1 and message in err, err
    assert listing(tmp_path) == before


@pytest.mark.parametrize(
    "flag,value", [("--threads", "0"), ("--threads", "-1"), ("--workers", "0")]
)
def test_thread_and_worker_counts_must_be_positive(tmp_path, capsys, flag, value):
    scene = write(tmp_path / "s.yaml", EQ)
    status, err = cli(capsys, "run", str(scene), flag, value, "-o", str(tmp_path / "r.nc"))
    assert status == 2 and f"{flag} = {value}: must be at least 1" in err
    assert not (tmp_path / "r.nc").exists()


@pytest.mark.parametrize("value", ["-1", "10"])
def test_a_compression_level_outside_zlib_is_refused_before_any_work(tmp_path, capsys, value):
    scene = write(tmp_path / "s.yaml", EQ)
    before = listing(tmp_path)
    status, err = cli(capsys, "run", str(scene), "--compress", value, "-o", str(tmp_path / "r.nc"))
    assert status == 2 and err.count("\n") == 1
    assert f"--compress = {value}: must be a zlib level from 0 (none) to 9" in err
    assert listing(tmp_path) == before


def test_a_second_run_into_the_same_output_refuses_while_the_first_holds_it(tmp_path, capsys):
    scene = write(tmp_path / "s.yaml", EQ)
    out = tmp_path / "r.nc"
    with store.output_lock(out):
        status, err = cli(capsys, "run", str(scene), "-o", str(out))
    assert status == 1 and "another binstress command is writing or reading it" in err
    assert err.count("\n") == 1 and not out.exists()
    status, _ = cli(capsys, "run", str(scene), "-o", str(out))  # the lock is gone with it
    assert status == 0 and out.exists()


def test_a_temporary_file_of_a_killed_run_is_cleaned_by_the_next(tmp_path, capsys):
    scene = write(tmp_path / "s.yaml", JANSSEN)
    out = tmp_path / "r.nc"
    stale = tmp_path / ".r.nc.999999999.tmp"  # no such process
    stale.write_bytes(b"half a file")
    assert cli(capsys, "run", str(scene), "-o", str(out))[0] == 0
    assert not stale.exists() and out.exists()
    assert not list(tmp_path.glob(".r.nc*"))


def test_ctrl_c_says_in_one_line_what_was_kept_and_a_rerun_resumes(tmp_path, capsys, monkeypatch):
    scene = write(tmp_path / "s.yaml", EQ)
    out = tmp_path / "r.nc"
    real = ens._compute_shard
    done = []

    def interrupted(*a, **k):
        if len(done) == 2:
            raise KeyboardInterrupt
        done.append(1)
        return real(*a, **k)

    monkeypatch.setattr(ens, "_compute_shard", interrupted)
    status, err = cli(capsys, "run", str(scene), "--threads", "1", "-o", str(out))
    assert status == 130 and err.count("\n") == 1
    assert "2 finished chunk(s) kept" in err and "resume" in err
    monkeypatch.setattr(ens, "_compute_shard", real)
    assert cli(capsys, "run", str(scene), "-o", str(out))[0] == 0
    clean = run_ensemble(validate(EQ), tmp_path / "clean.nc")
    with xr.open_dataset(out) as a, xr.open_dataset(clean) as b:
        np.testing.assert_array_equal(a.sigma_yy.values, b.sigma_yy.values)


def test_a_full_disk_is_one_line_and_finished_shards_are_kept(tmp_path, capsys, monkeypatch):
    import errno

    scene = write(tmp_path / "s.yaml", EQ)
    out = tmp_path / "r.nc"
    real = store.write_atomic
    calls = []

    def full(ds, path, **kw):
        calls.append(path)
        if len(calls) > 2:
            raise OSError(errno.ENOSPC, "No space left on device", str(path))
        return real(ds, path, **kw)

    monkeypatch.setattr(ens, "write_atomic", full)
    status, err = cli(capsys, "run", str(scene), "--threads", "1", "-o", str(out))
    assert status == 1 and err.count("\n") == 1 and "no space left on device" in err
    assert len(list(shard_dir_for(out).glob("r*.nc"))) == 2


# --- result files from colleagues ---------------------------------------------------------


def test_odd_files_given_to_show_and_reduce_are_one_line_exit_2(tmp_path, capsys):
    (tmp_path / "empty.nc").touch()
    (tmp_path / "dir.nc").mkdir()
    (tmp_path / "text.nc").write_text("not netcdf")
    cases = [
        (tmp_path / "empty.nc", "empty (0 bytes)"),
        (tmp_path / "dir.nc", "a folder"),
        (tmp_path / "text.nc", "not a NetCDF file"),
        (Path("/dev/zero"), "not a regular file"),
        (tmp_path / "missing.nc", "no such file"),
    ]
    for path, message in cases:
        for argv in (["show", str(path)], ["reduce", "profiles", str(path), "-o", "x.nc"]):
            status, err = cli(capsys, *argv)
            assert status == 2 and err.count("\n") == 1 and message in err, (argv, err)


def test_reduce_on_a_file_without_the_needed_variables_is_one_line(tmp_path, capsys):
    scene = write(tmp_path / "s.yaml", JANSSEN)
    assert cli(capsys, "run", str(scene), "-o", str(tmp_path / "j.nc"))[0] == 0
    status, err = cli(capsys, "reduce", "spectrum", str(tmp_path / "j.nc"), "-o",
                      str(tmp_path / "p.nc"))  # fmt: skip
    assert status == 2 and err.count("\n") == 1 and "does not hold what the product needs" in err
    assert not (tmp_path / "p.nc").exists()


def test_a_file_declaring_more_data_than_the_limit_is_refused_without_reading_it(
    tmp_path, capsys, monkeypatch
):
    path = tmp_path / "bomb.nc"
    with netCDF4.Dataset(path, "w") as nc:  # 1e8 zeros declared, none written: a small file
        nc.createDimension("n", 100_000_000)
        nc.createVariable("zeros", "f8", ("n",), zlib=True)
    assert path.stat().st_size < 100_000
    monkeypatch.setattr(store, "MAX_LOAD_BYTES", 100 * 2**20)
    for argv in (["show", str(path)], ["reduce", "moments", str(path), "-o", "x.nc"]):
        status, err = cli(capsys, *argv)
        assert status == 2 and "declares 0.745 GiB" in err and "BINSTRESS_MAX_LOAD_BYTES" in err


def test_show_prints_string_variables_without_statistics(tmp_path, capsys):
    path = tmp_path / "s.nc"
    xr.Dataset({"note": ("n", np.array(["a", "b"])), "v": ("n", [1.0, 2.0])}).to_netcdf(path)
    assert main(["show", str(path)]) == 0
    lines = capsys.readouterr().out.splitlines()
    note = next(line for line in lines if line.strip().startswith("note("))
    value = next(line for line in lines if line.strip().startswith("v("))
    assert "min" not in note and "2 values" in note
    assert "min 1, mean 1.5, max 2" in value


# --- limits before work, with a small configured limit ------------------------------------


def test_the_output_size_limit_is_checked_before_any_work(tmp_path, capsys, monkeypatch):
    scene = write(tmp_path / "s.yaml", EQ)
    est = limits.estimate(validate(EQ))
    monkeypatch.setattr(limits, "MAX_OUTPUT_BYTES", est.output_bytes - 1)
    before = listing(tmp_path)
    status, err = cli(capsys, "run", str(scene), "-o", str(tmp_path / "r.nc"))
    assert status == 2 and "above the soft limit" in err and listing(tmp_path) == before
    status, _ = cli(capsys, "run", str(scene), "--allow-large", "-o", str(tmp_path / "r.nc"))
    assert status == 0


def test_the_estimate_matches_what_a_run_writes(tmp_path):
    scene = validate(EQ)
    est = limits.estimate(scene)
    out = run_ensemble(scene, tmp_path / "r.nc")
    with xr.open_dataset(out) as ds:
        stored = ds.sigma_yy.size * 8
    assert stored <= est.output_bytes <= stored + 24 * 24 + 64


# --- shards that must not be merged ----------------------------------------------------------


def _shards(tmp_path, raw=EQ, **kw):
    scene = validate(raw)
    clean = run_ensemble(scene, tmp_path / "clean.nc", **kw)
    folder = run_ensemble(scene, tmp_path / "r.nc", keep_shards=True, **kw)
    with xr.open_dataset(clean) as ds:
        return scene, folder, ds.load()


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
            out = run_ensemble(scene, tmp_path / "r.nc")
        with xr.open_dataset(out) as ds:
            np.testing.assert_array_equal(ds.sigma_yy.values, clean.sigma_yy.values)
        # a flip that was noticed was noticed in this shard (one in unused header bytes may
        # not be, and must not matter: the result above is the clean one either way)
        hits = [w for w in caught if issubclass(w.category, ShardWarning)]
        assert all(shard.name in str(w.message) for w in hits)
        noticed += bool(hits)
        folder = run_ensemble(scene, tmp_path / "r.nc", keep_shards=True)
        shard.write_bytes(original)
    # flips in the data or the structure are seen (5 of these 12); the rest fell in bytes no
    # reader uses, and the result is the clean one for all of them
    assert noticed >= 1


def test_a_flip_in_the_data_is_caught_by_the_checksum(tmp_path):
    scene, folder, clean = _shards(tmp_path)
    shard = sorted(folder.glob("r*.nc"))[0]
    with netCDF4.Dataset(shard, "a") as nc:  # a well-formed file whose numbers changed
        nc["sigma_yy"][0, 0, 0] = nc["sigma_yy"][0, 0, 0] + 1e-3
    assert ens.shard_status(shard, ens.scene_key(scene), range(0, 6)) == "damaged"
    with pytest.warns(ShardWarning, match="failing their checksum"):
        out = run_ensemble(scene, tmp_path / "r.nc")
    with xr.open_dataset(out) as ds:
        np.testing.assert_array_equal(ds.sigma_yy.values, clean.sigma_yy.values)


def test_shards_of_edited_code_are_recomputed(tmp_path, monkeypatch):
    scene = validate(EQ)
    monkeypatch.setattr(ens, "source_hash", lambda: "another checkout, same version")
    run_ensemble(scene, tmp_path / "r.nc", keep_shards=True)
    monkeypatch.undo()
    with pytest.warns(ShardWarning, match="4 shard.*another scene, seed, precision or code"):
        out = run_ensemble(scene, tmp_path / "r.nc")
    clean = run_ensemble(scene, tmp_path / "clean.nc")
    with xr.open_dataset(out) as a, xr.open_dataset(clean) as b:
        xr.testing.assert_identical(a.sigma_yy, b.sigma_yy)
        assert a.attrs["source_sha256"] == b.attrs["source_sha256"]


def test_float32_shards_are_not_merged_into_a_float64_result(tmp_path):
    scene = validate(EQ)
    run_ensemble(scene, tmp_path / "r.nc", keep_shards=True, float32=True)
    with pytest.warns(ShardWarning, match="4 shard"):
        out = run_ensemble(scene, tmp_path / "r.nc")
    with xr.open_dataset(out) as ds:
        assert ds.sigma_yy.dtype == np.float64
        clean = run_ensemble(scene, tmp_path / "clean.nc")
        with xr.open_dataset(clean) as c:
            np.testing.assert_array_equal(ds.sigma_yy.values, c.sigma_yy.values)


def test_a_crash_in_the_final_step_leaves_a_resumable_run_and_no_partial_file(
    tmp_path, monkeypatch
):
    from pipeline.blockfile import BlockFile

    scene = validate(EQ)
    real = BlockFile.close

    def crash(*a, **k):
        raise RuntimeError("killed while finishing the result file")

    monkeypatch.setattr(BlockFile, "close", crash)
    with pytest.raises(RuntimeError):
        run_ensemble(scene, tmp_path / "r.nc")
    assert not (tmp_path / "r.nc").exists() and not list(tmp_path.glob(".r.nc*"))
    assert len(list(shard_dir_for(tmp_path / "r.nc").iterdir())) == 4
    monkeypatch.setattr(BlockFile, "close", real)
    with warnings.catch_warnings():
        warnings.simplefilter("error", ShardWarning)  # all four are reused, none recomputed
        out = run_ensemble(scene, tmp_path / "r.nc")
    clean = run_ensemble(scene, tmp_path / "clean.nc")
    with xr.open_dataset(out) as a, xr.open_dataset(clean) as b:
        xr.testing.assert_identical(a.sigma_yy, b.sigma_yy)


# --- diagnostics survive every output mode ------------------------------------------------


def test_reduced_runs_carry_the_diagnostics_of_every_chunk(tmp_path):
    # a Coulomb wall with random internal friction needs the return map (docs/equilibrium.md)
    raw = apply_overrides(EQ, ["ensemble.realizations=32", "ensemble.chunk=8", "wall=coulomb",
                               "effects={internal_friction: {zeta: 0.2}}"])  # fmt: skip
    with pytest.warns(CapWarning, match="return map onto the capped yield cone"):
        full = run_ensemble(validate(raw), tmp_path / "full.nc")
    with pytest.warns(CapWarning, match="return map onto the capped yield cone"):
        reduced = run_ensemble(
            validate(apply_overrides(raw, ["output.reduce=moments"])), tmp_path / "red.nc"
        )
    with xr.open_dataset(full) as f, xr.open_dataset(reduced) as r:
        assert f.attrs["cap_events_total"] > 0
        for key in (
            "cap_events_total",
            "wall_cap_events_total",
            "cfl_realized_max",
            "cap_fraction",
        ):
            assert r.attrs[key] == f.attrs[key], key
        assert r.attrs["realizations"] == 32


def test_different_spreads_per_effect_give_no_common_zeta_not_nan():
    from pipeline.runs import run

    raw = apply_overrides(
        EQ,
        [
            "effects={internal_friction: {zeta: 0.1}, wall_friction: {zeta: 0.2}}",
            "ensemble.realizations=2",
        ],
    )
    ds = run(validate(raw))
    assert "zeta" not in ds.coords
    assert float(ds.zeta_internal) == 0.1 and float(ds.zeta_wall) == 0.2
    same = run(validate(apply_overrides(EQ, ["ensemble.realizations=2"])))
    assert float(same.zeta) == 0.1


def test_kills_at_random_points_of_shard_writing_and_combine_lose_nothing(tmp_path, capsys):
    """SIGKILL a real run three times, at random points (while shards are written, and once
    in the final combine); the fourth run finishes, equals an uninterrupted run, and leaves
    no temporary file."""
    import signal
    import subprocess
    import sys
    import time

    raw = apply_overrides(EQ, ["ensemble.realizations=40", "ensemble.chunk=4", "grid.depth=4.0"])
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
    clean = run_ensemble(validate(raw), tmp_path / "clean.nc")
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
    assert cli(capsys, "run", str(scene), "-o", str(out))[0] == 0
    with xr.open_dataset(out) as a, xr.open_dataset(clean) as b:
        xr.testing.assert_identical(a.sigma_yy, b.sigma_yy)
        assert a.attrs["cap_events_total"] == b.attrs["cap_events_total"]
    assert not list(tmp_path.glob(".r.nc*")) and not folder.exists()


def test_a_run_that_fails_numerically_is_one_line_exit_1_and_leaves_no_folder(tmp_path, capsys):
    raw = {
        "name": "blowup",
        "model": "janssen-sde",
        "material": {"phi": 30, "delta": 15},
        # Euler (Milstein refuses this step before any work): the first step crosses 0
        "effects": {"friction_noise": {"eps": 1e300}},
        "grid": {"depth": 1.0, "dy": 0.01, "scheme": "euler"},
        "ensemble": {"realizations": 8, "chunk": 4},
    }
    scene = write(tmp_path / "s.yaml", raw)
    before = listing(tmp_path)
    status, err = cli(capsys, "run", str(scene), "-o", str(tmp_path / "r.nc"))
    assert status == 1 and err.count("\n") == 1 and "sigma_bar left its domain" in err
    # s = dy > 0 after the first step from s = 0; the noise, proportional to s, acts next
    assert "in realization" in err and "at depth y = 0.02 (step 2)" in err
    assert listing(tmp_path) == before
