"""The accuracy studies (binstress study NAME --quick) write labelled, self-describing NetCDF, and
the plotting step draws them; the physics they measure is asserted where it is cheap."""

import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
import xarray as xr

from pipeline.cli import main as cli

ROOT = Path(__file__).resolve().parents[1]


def study(tmp_path: Path, script: str) -> xr.Dataset:
    out = tmp_path / f"{script}.nc"
    subprocess.run(
        [
            sys.executable,
            "-m",
            "pipeline.cli",
            "study",
            script.replace("_", "-"),
            "--quick",
            "-o",
            str(out),
        ],
        check=True,
        capture_output=True,
        timeout=300,
    )
    with xr.open_dataset(out) as ds:
        return ds.load()


@pytest.fixture(scope="module")
def tmp(tmp_path_factory):
    return tmp_path_factory.mktemp("studies")


def test_work_precision_study(tmp):
    ds = study(tmp, "work_precision")
    assert set(ds.scheme.values) == {"lxf", "nt-minmod", "nt-mc"}
    for k in ("center", "wall", "l1"):
        assert np.isfinite(ds[f"error_{k}"]).all()
        # the reference resolves the errors it is used to measure (coarsest grids)
        assert (ds[f"error_{k}"].isel(dx=0) > ds[f"reference_error_{k}"]).all()
    # float32 (grid.precision): on the coarsest grid its rounding is far below the scheme's
    # error, so its error is the float64 one; its runs are timed
    coarse = ds.isel(dx=0)
    assert (coarse.float32_rounding < 0.01 * coarse.error_l1).all()
    assert (ds.seconds_float32 > 0).all()
    # the second-order scheme beats first-order LxF on the finest grid
    lxf, mc = ds.error_l1.sel(scheme="lxf"), ds.error_l1.sel(scheme="nt-mc")
    assert (mc.isel(dx=-1) < lxf.isel(dx=-1)).all()
    # a reached target names its scheme and costs time; the settings obey the criterion
    reached = ds.cheapest_scheme != ""
    assert reached.sel(target=1e-2).all()
    assert ((ds.cheapest_seconds > 0) == reached).all()
    for case in ds.case.values:
        for t in ds.target.values:
            c = ds.sel(case=case, target=t)
            if c.cheapest_scheme.item():
                e = ds.sel(case=case, scheme=c.cheapest_scheme.item(), dx=float(c.cheapest_dx))
                bound = (e.error_center + e.reference_error_center) / e.reference_center
                assert bound <= t
    assert (
        cli(["plot", "work-precision", str(tmp / "work_precision.nc"), "-o", str(tmp / "wp.png")])
        == 0
    )
    assert (tmp / "wp.png").stat().st_size > 0


def test_sde_accuracy_study(tmp):
    ds = study(tmp, "sde_accuracy")
    d = ds.sel(noise="friction")
    # multiplicative noise: Milstein beats Euler-Maruyama pathwise at every step size
    assert (d.strong.sel(scheme="milstein") < d.strong.sel(scheme="euler")).all()
    # additive noise: the two schemes are the same scheme
    a = ds.sel(noise="density")
    np.testing.assert_allclose(a.strong.sel(scheme="milstein"), a.strong.sel(scheme="euler"))
    # the reference agrees with the exact moments within 4 standard errors
    assert (np.abs(ds.reference_bias_mean) < 4 * ds.reference_bias_mean_se).all()
    # Monte Carlo: the ensemble mean and std agree with the exact moments within 4 SE at
    # every N (the step bias at dy = Y/256 is below the SE of these N)
    assert (ds.mc_error_mean < 4 * ds.mc_se_mean).all()
    assert (ds.mc_error_std < 4 * ds.mc_se_std).all()
    assert (
        cli(["plot", "sde-accuracy", str(tmp / "sde_accuracy.nc"), "-o", str(tmp / "s.png")]) == 0
    )


def test_noise_grid_study(tmp):
    ds = study(tmp, "noise_grid")
    assert ds.fluctuation_std.dims == ("sweep", "wall", "dx")
    assert (ds.fluctuation_std > 0).all() and (ds.fluctuation_se > 0).all()
    # fixed dy means what it says; fixed cfl makes dy shrink with dx
    fixed = ds.dy.sel(sweep="fixed_dy")
    assert (abs(fixed - fixed.isel(dx=-1)) <= 1e-12 * fixed).all()
    assert (ds.dy.sel(sweep="fixed_cfl").diff("dx") < 0).all()
    assert ds.attrs["realizations"] > 1 and "seed" in ds.attrs
    assert cli(["plot", "noise-grid", str(tmp / "noise_grid.nc"), "-o", str(tmp / "n.png")]) == 0


def test_a_benchmark_records_which_code_each_tree_ran(tmp_path):
    """tree_commit: the commit of a source tree, marked -dirty when its pipeline/ differs
    from it (an A/B benchmark of uncommitted code must not claim the commit), '' outside
    git."""
    from pipeline.studies.targets import tree_commit

    def git(*args):
        subprocess.run(["git", "-C", str(tmp_path), *args], check=True, capture_output=True)

    assert tree_commit(tmp_path) == ""
    (tmp_path / "pipeline").mkdir()
    (tmp_path / "pipeline" / "a.py").write_text("x = 1\n")
    git("init", "-q")
    git("add", "-A")
    git("-c", "user.name=t", "-c", "user.email=t@t", "commit", "-qm", "a")
    head = tree_commit(tmp_path)
    assert len(head) == 40 and not head.endswith("-dirty")
    (tmp_path / "notes.txt").write_text("outside pipeline/: not the code\n")
    assert tree_commit(tmp_path) == head
    (tmp_path / "pipeline" / "a.py").write_text("x = 2\n")
    assert tree_commit(tmp_path) == head + "-dirty"
