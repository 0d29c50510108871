"""One line that says what is wrong, for the cases the third review found misleading: each
names the key or path, the value and what is allowed, and no work is done."""

from __future__ import annotations

import re
import shutil
import signal
import subprocess
import time
from pathlib import Path

import pytest
import yaml

from pipeline.cli import main

SCENES = Path(__file__).resolve().parents[1] / "params" / "scenes"


def cli(capsys, *argv) -> tuple[int, str]:
    status = main([str(a) for a in argv])
    return status, capsys.readouterr().err.strip()


def test_an_output_that_is_a_symbolic_link_is_refused(tmp_path, capsys):
    for target in (tmp_path / "other.zarr", tmp_path / "nowhere.zarr"):
        link = tmp_path / "link.zarr"
        if target.name == "other.zarr":
            target.mkdir()
        link.unlink(missing_ok=True)
        link.symlink_to(target)
        status, err = cli(capsys, "run", SCENES / "janssen_moments.yaml", "-o", link)
        assert status == 2 and "is a symbolic link" in err and "\n" not in err
        assert link.is_symlink() and not (tmp_path / "nowhere.zarr").exists()


def test_a_name_too_long_for_the_files_beside_it_is_refused_before_any_work(tmp_path, capsys):
    out = tmp_path / ("a" * 250 + ".nc")
    status, err = cli(capsys, "run", SCENES / "janssen_moments.yaml", "-o", out)
    assert status == 2 and "give a name of at most 242 bytes" in err
    ok = tmp_path / ("b" * 239 + ".nc")
    assert cli(capsys, "run", SCENES / "janssen_moments.yaml", "-o", ok)[0] == 0


def test_a_round_bin_past_its_wall_limit_is_not_told_to_try_a_periodic_wall(tmp_path, capsys):
    raw = {"name": "r", "model": "equilibrium", "material": {"phi": 85, "delta": 40},
           "geometry": "axisymmetric", "grid": {"dx": 0.1, "depth": 1.0}}  # fmt: skip
    scene = tmp_path / "s.yaml"
    scene.write_text(yaml.safe_dump(raw))
    status, err = cli(capsys, "validate", scene)
    assert status == 2 and "periodic" not in err and "wall:" in err


def test_a_material_given_to_the_q_model_is_refused_for_what_it_is(tmp_path, capsys):
    status, err = cli(capsys, "validate", SCENES / "qmodel_fig7.yaml", "--set", "material.phi=30")
    assert status == 2 and "the q-model has no friction angles" in err


def test_an_empty_scheduler_address_in_the_environment_is_named_as_such(
    tmp_path, capsys, monkeypatch
):
    monkeypatch.setenv("DASK_SCHEDULER_ADDRESS", "")
    status, err = cli(capsys, "run", SCENES / "janssen_moments.yaml", "-o", tmp_path / "o.nc")
    assert status == 2 and err.startswith("binstress: error: DASK_SCHEDULER_ADDRESS = ''")
    assert "--scheduler" not in err and not (tmp_path / "o.nc").exists()


BINSTRESS = shutil.which("binstress")


@pytest.mark.skipif(BINSTRESS is None, reason="the binstress command is not installed")
@pytest.mark.parametrize("delay", [0.3, 0.8])
def test_an_interrupt_while_the_command_starts_is_one_line_and_no_traceback(tmp_path, delay):
    p = subprocess.Popen(
        [BINSTRESS, "run", str(SCENES / "janssen_friction.yaml"), "-o", str(tmp_path / "o.nc")],
        stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True,
    )  # fmt: skip
    time.sleep(delay)
    p.send_signal(signal.SIGINT)
    _, err = p.communicate(timeout=120)
    assert p.returncode == 130 and "Traceback" not in err and err.count("\n") == 1, err
    assert not (tmp_path / "o.nc").exists()


@pytest.mark.skipif(BINSTRESS is None, reason="the binstress command is not installed")
def test_an_interrupted_store_run_counts_the_blocks_its_store_recorded(tmp_path):
    from pipeline.io.zarrstore import store_state

    out = tmp_path / "o.zarr"
    p = subprocess.Popen(
        [BINSTRESS, "run", str(SCENES / "janssen_friction.yaml"), "-o", str(out),
         "--set", "ensemble.realizations=400000", "--set", "ensemble.chunk=2500"],
        stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True,
    )  # fmt: skip
    deadline = time.time() + 180
    while time.time() < deadline and store_state(out).get("blocks_recorded", 0) < 3:
        time.sleep(0.1)
    p.send_signal(signal.SIGINT)
    _, err = p.communicate(timeout=120)
    n = int(re.search(r"interrupted: (\d+) finished block\(s\) recorded in", err).group(1))
    # blocks whose kernels were running at the interrupt may still be recorded after the
    # count: it is what was recorded when the message was written
    assert p.returncode == 130 and 3 <= n <= store_state(out)["blocks_recorded"]


def test_other_libraries_warnings_do_not_reach_the_user(tmp_path, capsys):
    """numpy's 0/0 at the free surface (a distribution of few realizations) and zarr's note
    on a string coordinate's data type (a sweep over geometry into a store)."""
    out = tmp_path / "d.nc"
    assert main(["run", str(SCENES / "fluct.yaml"), "-o", str(out), "--set",
                 "ensemble.realizations=8", "--set", "grid.depth=4"]) == 0  # fmt: skip
    capsys.readouterr()
    assert main(["reduce", "distribution", str(out), "-o", str(tmp_path / "p.nc")]) == 0
    assert "warning" not in capsys.readouterr().err
    store = tmp_path / "g.zarr"
    argv = ["run", str(SCENES / "fluct.yaml"), "-o", str(store), "--set",
            "sweep={geometry: [plane, axisymmetric]}", "--set", "ensemble.realizations=4",
            "--set", "grid.depth=1", "--set", "output.y=[0.5, 1]"]  # fmt: skip
    assert main(argv) == 0
    assert "specification" not in capsys.readouterr().err
