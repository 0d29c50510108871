"""The workflow end to end on a tiny configuration (tests/workflow/params)."""

import os
import shutil
import subprocess
import sys
from pathlib import Path

import pytest
import xarray as xr

ROOT = Path(__file__).resolve().parents[1]
TINY = Path(__file__).resolve().parent / "workflow"


def snakemake(workdir: Path, *args: str) -> subprocess.CompletedProcess:
    # this interpreter's snakemake, and its scripts (binstress) first on the rules' PATH
    path = os.pathsep.join([str(Path(sys.executable).parent), os.environ.get("PATH", "")])
    return subprocess.run(
        [
            sys.executable,
            "-m",
            "snakemake",
            "--snakefile",
            str(ROOT / "Snakefile"),
            "--directory",
            str(workdir),
            *args,
        ],
        capture_output=True,
        text=True,
        timeout=600,
        env={**os.environ, "PATH": path},
    )


@pytest.fixture(scope="module")
def built(tmp_path_factory):
    work = tmp_path_factory.mktemp("wf")
    shutil.copytree(TINY / "params", work / "params")
    res = snakemake(work, "--cores", "2")
    assert res.returncode == 0, res.stderr[-3000:]
    return work


def test_the_workflow_builds_every_configured_figure(built):
    for name in ("janssen_moments", "fig2a", "fig5", "fig7"):
        for ext in ("png", "pdf"):
            assert (built / "data" / "figures" / f"{name}.{ext}").stat().st_size > 1000


def test_products_open_with_xarray_and_hold_what_they_should(built):
    prod = built / "data" / "products"
    with xr.open_dataset(prod / "fig7.histogram.nc") as h:
        assert int(h["count"].sum()) == 60 and "normaltest_pvalue" in h.attrs
    with xr.open_dataset(prod / "fluct" / "paper_both_phi30_delta15_zeta0.1.saturation.nc") as s:
        assert s.deviation.dims == ("realization", "y") and float(s.y.min()) >= 20
    with xr.open_dataset(prod / "profile" / "coulomb_none_phi30_delta15_zeta0.1.profiles.nc") as p:
        assert {"center", "wall", "width_mean", "janssen"} <= set(p.data_vars)
    with xr.open_dataset(prod / "sde_friction.moments.nc") as m:
        assert {"mean", "std", "exact_mean", "exact_std"} <= set(m.data_vars)


def test_a_second_dry_run_has_nothing_to_do(built):
    res = snakemake(built, "-n")
    assert res.returncode == 0
    assert "Nothing to be done" in res.stdout + res.stderr


def test_changing_one_sweep_point_reruns_only_that_point(built):
    cfg = built / "params" / "config.yaml"
    text = cfg.read_text()
    cfg.write_text(text.replace("delta: [15, 5]", "delta: [15, 6]"))
    try:
        res = snakemake(built, "-n", "--quiet", "rules")
        out = res.stdout + res.stderr
        assert res.returncode == 0
        # one new run and its product, and the one figure that reads it
        assert "run_point" in out and "figure_fig5" in out
        assert "figure_fig2a" not in out and "figure_fig7" not in out
        dry = snakemake(built, "-n")
        assert "delta6" in dry.stdout
        assert "delta15_zeta0.1.nc" not in dry.stdout.split("Job stats")[0]
    finally:
        cfg.write_text(text)
