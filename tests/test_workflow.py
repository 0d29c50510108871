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


def test_the_report_builds_and_holds_every_figure_with_its_caption(built):
    res = snakemake(built, "--cores", "2", "--report", "report.html")
    assert res.returncode == 0, res.stderr[-3000:]
    html = (built / "report.html").read_text()
    for name in ("janssen_moments", "fig2a", "fig5", "fig7"):
        assert f"{name}.png" in html
    # every figure's caption sets the paper's claim beside the measurement and the verdict
    assert html.count("Verdict") >= 4 and "Gaussian" in html
    # and the configuration it was built from
    assert "Configuration" in html and "params/config.yaml" in html


def test_the_default_target_runs_no_study_and_the_studies_target_runs_them(tmp_path):
    # a fresh clone's state: the real configuration and the committed study results
    shutil.copytree(ROOT / "params", tmp_path / "params")
    shutil.copytree(ROOT / "data" / "benchmarks", tmp_path / "data" / "benchmarks")
    default = snakemake(tmp_path, "-n", "--quiet", "rules")
    assert default.returncode == 0, default.stderr[-3000:]
    out = default.stdout + default.stderr
    assert "run_point" in out and "figure_accuracy" in out and "figure_fig7" in out
    assert "figure_field_grid" in out
    assert "study_" not in out
    studies = snakemake(tmp_path, "studies", "-n", "--quiet", "rules")
    out = studies.stdout + studies.stderr
    assert all(
        f"study_{s}" in out for s in ("work_precision", "noise_grid", "field_grid", "sde_accuracy")
    )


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
