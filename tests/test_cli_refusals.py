"""Bad input, refused before any work: one line on stderr, exit status 2, and nothing
left behind (scenes, overrides, limits, outputs, resources and scheduler addresses)."""

import os
import socket
import threading
import time
from pathlib import Path

import pytest
import xarray as xr
import yaml
from support.cli_cases import (
    EQ_FILES,
    EQ_SMALL,
    JANSSEN,
    ROOT,
    SDE,
    cli,
    cli_err,
    listing,
    one_line,
    write,
)

import pipeline.executors as executors
import pipeline.limits as limits
from pipeline.cli import main
from pipeline.ensemble import run_ensemble
from pipeline.point import resolve
from pipeline.scene import validate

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
    (EQ_FILES, ["wall=coulomb", "material.delta=19.1066054"],
     r"delta = 19\.1066054: .*below 19\.10660535"),
    (EQ_FILES, ["wall=paper", "material.delta=29.999999999"], r"depth steps per realization"),
    (EQ_FILES, ["grid.depth=1e9"], r"grid: .* depth steps per realization, above the soft limit"),
    (EQ_FILES, ["ensemble.realizations=1e12"], r"cell updates in all, above the soft limit"),
    (EQ_FILES, ["ensemble.realizations=5000000", "output.x=all", "output.y_every=1",
          "output.fields=[sigma_xx, sigma_xy, sigma_yy]"], r"above the soft limit of 50 GB"),
]  # fmt: skip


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


@pytest.mark.parametrize("text,sets,message", BAD_SCENES)
def test_a_bad_scene_is_one_line_exit_2_and_leaves_nothing(tmp_path, capsys, text, sets, message):
    import re

    scene = write(tmp_path / "s.yaml", text)
    before = listing(tmp_path)
    argv = ["run", str(scene), "-o", str(tmp_path / "out" / "r.nc")]
    status, err = cli_err(capsys, *argv, *[a for s in sets for a in ("--set", s)])
    assert status == 2
    assert err.count("\n") == 1 and err.startswith("binstress: error: ")
    assert re.search(message, err), err
    assert listing(tmp_path) == before


def test_unreadable_scene_files_are_one_line_exit_2(tmp_path, capsys):
    for path, message in _unreadable_scenes(tmp_path):
        for command in ("validate", "run"):
            status, err = cli_err(capsys, command, str(path))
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
    scene = write(tmp_path / "s.yaml", EQ_FILES)
    before = listing(tmp_path)
    out = output if output.startswith("/") else str(tmp_path / output)
    status, err = cli_err(capsys, "run", str(scene), "-o", out)
    assert status == 2 and err.count("\n") == 1 and message in err, err
    assert listing(tmp_path) == before


@pytest.mark.parametrize(
    "flag,value", [("--threads", "0"), ("--threads", "-1"), ("--workers", "0")]
)
def test_thread_and_worker_counts_must_be_positive(tmp_path, capsys, flag, value):
    scene = write(tmp_path / "s.yaml", EQ_FILES)
    status, err = cli_err(capsys, "run", str(scene), flag, value, "-o", str(tmp_path / "r.nc"))
    assert status == 2 and f"{flag} = {value}: must be at least 1" in err
    assert not (tmp_path / "r.nc").exists()


@pytest.mark.parametrize("value", ["-1", "10"])
def test_a_compression_level_outside_zlib_is_refused_before_any_work(tmp_path, capsys, value):
    scene = write(tmp_path / "s.yaml", EQ_FILES)
    before = listing(tmp_path)
    status, err = cli_err(
        capsys, "run", str(scene), "--compress", value, "-o", str(tmp_path / "r.nc")
    )
    assert status == 2 and err.count("\n") == 1
    assert f"--compress = {value}: must be a zlib level from 0 (none) to 9" in err
    assert listing(tmp_path) == before


def test_the_output_size_limit_is_checked_before_any_work(tmp_path, capsys, monkeypatch):
    scene = write(tmp_path / "s.yaml", EQ_FILES)
    est = limits.estimate(validate(EQ_FILES))
    monkeypatch.setattr(limits, "MAX_OUTPUT_BYTES", est.output_bytes - 1)
    before = listing(tmp_path)
    status, err = cli_err(capsys, "run", str(scene), "-o", str(tmp_path / "r.nc"))
    assert status == 2 and "above the soft limit" in err and listing(tmp_path) == before
    status, _ = cli_err(capsys, "run", str(scene), "--allow-large", "-o", str(tmp_path / "r.nc"))
    assert status == 0


def test_the_estimate_matches_what_a_run_writes(tmp_path):
    scene = validate(EQ_FILES)
    est = limits.estimate(scene)
    out = run_ensemble(resolve(scene), tmp_path / "r.nc")
    with xr.open_dataset(out) as ds:
        stored = ds.sigma_yy.size * 8
    assert stored <= est.output_bytes <= stored + 24 * 24 + 64


def test_an_empty_output_name_is_refused_not_defaulted(tmp_path, capsys, monkeypatch):
    monkeypatch.chdir(tmp_path)
    scene = write(tmp_path / "s.yaml", SDE)
    loads = tmp_path / "wheat.yaml"
    loads.write_text((ROOT / "params/scenes/wheat.yaml").read_text())
    for command, path in (("run", scene), ("loads", loads)):
        status, _, err = cli(capsys, command, path, "-o", "")
        assert status == 2 and one_line(err) and "--output = ''" in err
    assert listing(tmp_path) == {"s.yaml", "wheat.yaml"}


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


@pytest.mark.parametrize("flag", ["--workers", "--threads"])
def test_more_workers_or_threads_than_cores_is_refused(tmp_path, capsys, flag):
    scene = write(tmp_path / "s.yaml", SDE)
    status, _, err = cli(capsys, "run", scene, flag, 10000, "-o", tmp_path / "r.nc")
    assert status == 2 and one_line(err) and f"{flag} = 10000: more than the" in err
    assert listing(tmp_path) == {"s.yaml"}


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
    assert took < executors.SCHEDULER_TIMEOUT_S + 3  # the handshake is bounded by the timeout
    assert not (tmp_path / "r.nc").exists()


def test_an_empty_scheduler_address_is_refused(tmp_path, capsys):
    scene = write(tmp_path / "s.yaml", SDE)
    status, _, err = cli(capsys, "run", scene, "--scheduler", "", "-o", tmp_path / "r.nc")
    assert status == 2 and one_line(err) and "--scheduler = ''" in err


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

    scene = write(tmp_path / "s.yaml", EQ_SMALL)
    monkeypatch.setattr(limits, "_available_memory", lambda: 1000)
    status, _, err = cli(capsys, "validate", scene)
    assert status == 2 and one_line(err) and "ensemble.chunk: a task would hold" in err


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


def test_an_effect_of_another_kind_of_scene_is_named_plainly(tmp_path, capsys):
    raw = yaml.safe_load((ROOT / "params/scenes/wheat_stochastic.yaml").read_text())
    raw["effects"] = {"friction_noise": {"eps": 0.1}}
    status, _, err = cli(capsys, "validate", write(tmp_path / "s.yaml", raw))
    assert status == 2 and one_line(err)
    assert "not an effect of a design-load scene" in err and "(it belongs to" not in err


def test_plot_of_the_wrong_product_or_of_a_sweep_is_one_line(tmp_path, capsys):
    result, prof = tmp_path / "a.nc", tmp_path / "a.profiles.nc"
    raw = {**EQ_SMALL, "effects": {}, "output": {"fields": ["sigma_yy"]}}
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
