"""A sweep's points line up on one depth axis: points whose depth step follows from phi or
delta keep different depths, and such a sweep is refused before any work unless it names
the depths to keep; then every point is labelled on them, and the attributes that summarize
a sweep summarize all of it."""

from __future__ import annotations

import numpy as np
import pytest
import xarray as xr
import yaml

from pipeline.cli import main

SCENE = {
    "name": "sw",
    "model": "equilibrium",
    "material": {"phi": 30, "delta": 15},
    "effects": {"internal_friction": {"zeta": 0.1}},
    "grid": {"dx": 0.1, "depth": 2.0},
    "ensemble": {"realizations": 4, "seed": 1},
    "output": {"fields": ["sigma_yy"], "y_every": 2},
}


@pytest.fixture
def scene(tmp_path):
    p = tmp_path / "s.yaml"
    p.write_text(yaml.safe_dump(SCENE))
    return p


@pytest.mark.parametrize(
    "sweep", ["sweep={phi: [20, 40]}", "sweep={geometry: [plane, axisymmetric], phi: [25, 35]}"]
)
@pytest.mark.parametrize("command", ["validate", "run"])
def test_a_sweep_whose_points_keep_different_depths_is_refused_before_any_work(
    tmp_path, capsys, scene, sweep, command
):
    out = tmp_path / "o.nc"
    argv = [command, str(scene), "--set", sweep] + (["-o", str(out)] if command == "run" else [])
    assert main(argv) == 2
    err = capsys.readouterr().err.strip()
    assert "keep different depths" in err and "give output.y" in err and "\n" not in err
    assert not out.exists() and not (tmp_path / "o.nc.points").exists()


def test_with_requested_depths_every_point_is_labelled_and_the_summaries_cover_the_sweep(
    tmp_path, scene
):
    out = tmp_path / "o.nc"
    argv = ["run", str(scene), "-o", str(out), "--set", "sweep={phi: [20, 40]}",
            "--set", "output.y=[0.5, 1.0, 2.0]"]  # fmt: skip
    with pytest.warns(UserWarning):  # both points cap more than 0.1 % of their cells
        assert main(argv) == 0
    ds = xr.open_dataset(out)
    assert not ds.sigma_yy.isnull().any()
    assert ds.cap_events.dims == ("phi", "realization")
    assert ds.attrs["cap_events_total"] == int(ds.cap_events.sum())
    assert ds.attrs["cfl_realized_max"] == pytest.approx(float(ds.cfl_realized.max()))
    cells = ds.attrs["cell_updates_per_realization"]
    assert np.isfinite(ds.attrs["cap_fraction"]) and 0 < ds.attrs["cap_fraction"] < 1
    assert cells > 0
