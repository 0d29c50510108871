"""Numbers that must not be written silently: a run that fails numerically, a value float32
cannot hold, the per-realization diagnostics in every output mode, and no common zeta made up."""

import pytest
import xarray as xr
from support.cli_cases import (
    EQ_FILES,
    EQ_SMALL,
    cli,
    cli_err,
    listing,
    one_line,
    write,
)

import pipeline.store as store
from pipeline.ensemble import run_ensemble
from pipeline.errors import CapWarning
from pipeline.point import resolve
from pipeline.scene import apply_overrides, validate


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
    status, err = cli_err(capsys, "run", str(scene), "-o", str(tmp_path / "r.nc"))
    assert status == 1 and err.count("\n") == 1 and "sigma_bar left its domain" in err
    # s = dy > 0 after the first step from s = 0; the noise, proportional to s, acts next
    assert "in realization" in err and "at depth y = 0.02 (step 2)" in err
    assert listing(tmp_path) == before


def test_a_value_beyond_float32_is_refused_with_where_not_stored_as_inf(tmp_path, capsys):
    scene = write(tmp_path / "s.yaml", {**EQ_SMALL, "effects": {}})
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


def test_reduced_runs_carry_the_diagnostics_of_every_chunk(tmp_path):
    # a Coulomb wall with random internal friction needs the return map (docs/equilibrium.md)
    raw = apply_overrides(EQ_FILES, ["ensemble.realizations=32", "ensemble.chunk=8", "wall=coulomb",
                               "effects={internal_friction: {zeta: 0.2}}"])  # fmt: skip
    with pytest.warns(CapWarning, match="return map onto the capped yield cone"):
        full = run_ensemble(resolve(validate(raw)), tmp_path / "full.nc")
    with pytest.warns(CapWarning, match="return map onto the capped yield cone"):
        reduced = run_ensemble(
            resolve(validate(apply_overrides(raw, ["output.reduce=moments"]))), tmp_path / "red.nc"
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
        EQ_FILES,
        [
            "effects={internal_friction: {zeta: 0.1}, wall_friction: {zeta: 0.2}}",
            "ensemble.realizations=2",
        ],
    )
    ds = run(resolve(validate(raw)))
    assert "zeta" not in ds.coords
    assert float(ds.zeta_internal) == 0.1 and float(ds.zeta_wall) == 0.2
    same = run(resolve(validate(apply_overrides(EQ_FILES, ["ensemble.realizations=2"]))))
    assert float(same.zeta) == 0.1
