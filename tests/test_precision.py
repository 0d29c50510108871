"""grid.precision: float32 compute, what it records, and what it costs in accuracy.

float32 draws the same random numbers as float64, rounded (pipeline.precision), so a
float32 realization is its float64 twin plus rounding: the statistics are compared paired,
with tolerances from the Monte Carlo standard error, and the per-realization difference
against the bounds of rounding arithmetic (eps32 per half step at most).
"""

import dataclasses
import warnings

import numpy as np
import pytest
import xarray as xr

from pipeline.ensemble import run_ensemble
from pipeline.equilibrium.problem import build_problem
from pipeline.equilibrium.solver import kept_levels, kept_nodes, march
from pipeline.errors import PrecisionWarning, SceneError
from pipeline.io.shards import shard_dir_for
from pipeline.janssen.closed_forms import alpha, stochastic_moments
from pipeline.janssen.ou import OuProblem, simulate_ou
from pipeline.janssen.sde import SdeProblem, simulate
from pipeline.models.equilibrium.model import float32_rounding, prepare, scheme_error
from pipeline.point import resolve, scene_key
from pipeline.runs import run_block
from pipeline.scene import apply_overrides, validate

EPS32 = float(np.finfo(np.float32).eps)

EQ = {
    "name": "prec",
    "model": "equilibrium",
    "material": {"phi": 30, "delta": 15},
    "effects": {"internal_friction": {"zeta": 0.1}, "wall_friction": {"zeta": 0.1}},
    "grid": {"dx": 0.05, "depth": 2.0, "precision": "float32"},
    "wall": "paper",
    "ensemble": {"realizations": 12, "chunk": 5, "seed": 2},
    "output": {"fields": ["sigma_yy"], "x": [0.0], "y_every": 5},
}


def fig7_problem(precision: str, depth: float = 5.0):
    """The Fig. 7 scene's physics (paper wall, phi 30 / delta 15, zeta 0.1 on both
    frictions, dx 0.02), at a test's depth."""
    return build_problem(
        30, 15, wall="paper", dx=0.02, depth=depth, cfl=0.45, zeta_phi=0.1, zeta_delta=0.1,
        precision=precision,
    )  # fmt: skip


def centreline(p, n_real: int, levels=None) -> np.ndarray:
    levels = np.array([p.n_half]) if levels is None else levels
    res = march(p, range(n_real), 7, levels, np.array([p.nx // 2]), ("sigma_yy",))
    return res["sigma_yy"][:, 0, :].astype(np.float64)


def test_float32_computes_in_float32_and_stays_within_the_rounding_bound():
    """Deterministic work-precision problem (Coulomb wall, phi 30 / delta 15, y = 10): the
    difference is above what rounding only the output would give (eps32/2 of the stress),
    so the march really runs in single precision, and below eps32 per half step of the
    largest stress (rounding errors cannot add up to more)."""
    p64 = build_problem(30, 15, wall="coulomb", dx=1 / 48, depth=10.0, cfl=0.45)
    p32 = dataclasses.replace(p64, precision="float32")
    lv, nodes = np.array([p64.n_half]), np.arange(p64.nx + 1)
    u64 = march(p64, range(1), 0, lv, nodes, ("sigma_yy",))["sigma_yy"][0, :, 0]
    r32 = march(p32, range(1), 0, lv, nodes, ("sigma_yy",))
    assert r32["sigma_yy"].dtype == np.float32
    diff = np.abs(r32["sigma_yy"][0, :, 0].astype(float) - u64).max()
    scale = np.abs(u64).max()
    assert EPS32 * scale < diff < EPS32 * p64.n_half * scale


@pytest.mark.parametrize("wall", ["paper", "coulomb", "periodic"])
@pytest.mark.parametrize("correlated", [False, True])
def test_float32_layouts_give_the_same_numbers(wall, correlated):
    ell = (0.2, 0.2) if correlated else None
    p = build_problem(
        30, 0 if wall == "periodic" else 15, wall=wall, dx=1 / 24, depth=1.0,
        zeta_phi=0.1, zeta_delta=0.1, zeta_rho=0.1, ell_phi=ell, ell_rho=ell,
        precision="float32",
    )  # fmt: skip
    lv, nodes = kept_levels(p), kept_nodes(p)
    a = march(p, range(3, 8), 5, lv, nodes, diagnostics=True, layout="nodes")
    b = march(p, range(3, 8), 5, lv, nodes, diagnostics=True, layout="realizations")
    for k in a:
        np.testing.assert_array_equal(a[k], b[k], err_msg=k)


def test_fig7_statistics_agree_with_float64_within_monte_carlo_error():
    """Fig. 7: the centreline sigma_yy over realizations. Mean and std of float32 within
    2 standard errors of float64's (SE of the mean s/sqrt N, of the std s/sqrt(2(N-1))),
    at N = 2,000 and a depth of 5 (the scene's 50 is a minute per precision)."""
    n = 2000
    x64 = centreline(fig7_problem("float64"), n)[0]
    x32 = centreline(fig7_problem("float32"), n)[0]
    s = x64.std(ddof=1)
    assert abs(x32.mean() - x64.mean()) < 2 * s / np.sqrt(n)
    assert abs(x32.std(ddof=1) - s) < 2 * s / np.sqrt(2 * (n - 1))


def test_fig5_amplitude_agrees_with_float64_within_monte_carlo_error():
    """Fig. 5: the std over 20 < y < 50 of the normalized centreline deviation, one number
    per realization; its mean over 16 realizations within 2 SE (from their spread)."""

    def amplitudes(precision):
        p = fig7_problem(precision, depth=50.0)
        lv = kept_levels(p)
        y = lv * p.dy
        x = centreline(p, 16, lv)[(y > 20) & (y < 50)]
        return (x / x.mean(axis=0) - 1).std(axis=0)

    a64, a32 = amplitudes("float64"), amplitudes("float32")
    se = a64.std(ddof=1) / np.sqrt(a64.size)
    assert abs(a32.mean() - a64.mean()) < 2 * se


def test_sde_float32_moments_match_the_exact_ones_within_4_se():
    """Friction noise, phi 30 / delta 15, eps 0.3: float32 Milstein at dy 0.01, 20,000
    paths, against the exact mean and std at three depths (bias O(dy) is far below SE)."""
    a = alpha(30.0, 15.0)
    ys = np.array([1.0, 3.0, 6.0])
    n, dy = 20000, 0.01
    keep = np.rint(ys / dy).astype(int)
    pr = SdeProblem(alpha=a, eps_friction=0.3)
    x = simulate(pr, dy, 600, range(n), 3, keep=keep, precision="float32")
    assert x.dtype == np.float32
    mean, std = stochastic_moments(ys, 30.0, 15.0, 0.3)
    x = x.astype(np.float64)
    assert np.all(np.abs(x.mean(axis=1) - mean) < 4 * std / np.sqrt(n))
    assert np.all(np.abs(x.std(axis=1, ddof=1) - std) < 4 * std / np.sqrt(2 * (n - 1)))


def test_ou_float32_paths_are_their_float64_twins_to_rounding():
    """The correlated-noise ODE (Heun): same eta, rounded; the path difference after 500
    steps below eps32 per step of the stress, and the means within the SE."""
    pr = OuProblem(alpha=0.3, eps_friction=0.2, eps_density=0.1, ell_friction=0.5, ell_density=0.5)
    x64 = simulate_ou(pr, 0.01, 500, range(4000), 1, keep=[500])[0]
    x32 = simulate_ou(pr, 0.01, 500, range(4000), 1, keep=[500], precision="float32")[0]
    assert x32.dtype == np.float32
    assert np.abs(x32 - x64).max() < EPS32 * 500 * np.abs(x64).max()
    assert abs(x32.mean() - x64.mean()) < 2 * x64.std() / np.sqrt(x64.size)


def test_a_result_records_its_compute_precision_apart_from_its_stored_dtype(tmp_path):
    with xr.open_dataset(run_ensemble(resolve(validate(EQ)), tmp_path / "a.nc")) as ds:
        assert ds.sigma_yy.dtype == np.float32
        assert ds.attrs["compute_precision"] == "float32"
        assert "storage_dtype" not in ds.attrs
    f64 = validate(apply_overrides(EQ, ["grid.precision=float64"]))
    with xr.open_dataset(run_ensemble(resolve(f64), tmp_path / "b.nc", float32=True)) as ds:
        assert ds.sigma_yy.dtype == np.float32  # rounded on writing
        assert ds.attrs["compute_precision"] == "float64"
        assert ds.attrs["storage_dtype"] == "float32"
    assert validate(apply_overrides(EQ, ["grid.precision=float64"])).grid.precision == "float64"
    default = {**EQ, "grid": {"dx": 0.05, "depth": 2.0}}
    assert validate(default).grid.precision == "float64"


def test_a_float32_shard_is_never_merged_into_a_float64_result(tmp_path):
    f32 = validate(EQ)
    f64 = validate(apply_overrides(EQ, ["grid.precision=float64"]))
    assert scene_key(f32) != scene_key(f64)
    assert scene_key(f64) != scene_key(f64, float32=True)
    clean = xr.load_dataset(run_ensemble(resolve(f64), tmp_path / "clean.nc"))
    out = tmp_path / "r.nc"
    folder = shard_dir_for(out)
    folder.mkdir()
    shard = run_block(resolve(f32), range(0, 5))
    shard.attrs.update(shard_key=scene_key(f32), shard_start=0, shard_stop=5)
    shard.to_netcdf(folder / "r000000000-000000005.nc")
    with pytest.warns(UserWarning, match="precision"):
        result = xr.load_dataset(run_ensemble(resolve(f64), out))
    assert result.sigma_yy.dtype == np.float64
    xr.testing.assert_identical(result.sigma_yy, clean.sigma_yy)


def test_a_float32_grid_finer_than_single_precision_can_use_warns_with_the_numbers():
    fine = validate(apply_overrides(EQ, ["grid.dx=0.000325520833333333", "grid.depth=10.0"]))
    with pytest.warns(PrecisionWarning, match=r"float32 with dx = 0\.0003255 over \d+ half steps"):
        p = prepare(fine).problem
    assert float32_rounding(p.n_half) > scheme_error(p.dx)
    with warnings.catch_warnings():
        warnings.simplefilter("error", PrecisionWarning)
        prepare(validate(EQ))  # the default grid: rounding far below the scheme's error
        prepare(validate(apply_overrides(fine.model_dump(mode="json"), ["grid.precision=float64"])))


def test_an_unknown_precision_is_refused_in_one_line():
    with pytest.raises(SceneError, match=r"grid\.precision = 'float16'.*'float64' or 'float32'"):
        validate(apply_overrides(EQ, ["grid.precision=float16"]))


@pytest.mark.parametrize("wall", ["coulomb", "paper"])
@pytest.mark.parametrize("zeta", [0.0, 0.2])
def test_float32_keeps_the_discrete_force_balance_to_its_rounding(wall, zeta):
    """As test_equilibrium's float64 test, with eps32: d/dy int sigma_yy dx = 1 - wall
    shear (the load integral is summed in float64 from the float32 state)."""
    p = build_problem(
        30, 15, wall=wall, dx=0.04, depth=3.0, zeta_phi=zeta, zeta_delta=zeta, precision="float32"
    )
    d = march(p, range(3), 1, np.array([p.n_half]), np.array([0]), ("sigma_yy",), diagnostics=True)
    load, shear = d["load"], d["wall_shear"]
    residual = (load[1:] - load[:-1]) - p.dy * (1.0 - (shear[:, 1] - shear[:, 0]))
    assert np.max(np.abs(residual)) < 50 * EPS32 * load.max()


@pytest.mark.parametrize("wall", ["coulomb", "paper", "periodic"])
@pytest.mark.parametrize("field", ["node-wise", "correlated"])
def test_float32_zero_wall_friction_stays_hydrostatic_to_its_rounding(wall, field):
    """delta = 0 under random internal and wall friction: sigma_yy = y, sigma_xy = 0 to a
    few ulps (eps32) of y per half step, the float64 test's bound in single precision."""
    ell = {"ell_phi": (0.1, 0.2), "ell_delta": 0.1} if field == "correlated" else {}
    p = build_problem(
        30, 0, wall=wall, dx=0.02, depth=5.0, zeta_phi=0.1, zeta_delta=0.1,
        precision="float32", **ell,
    )  # fmt: skip
    levels = np.arange(0, p.n_half + 1, 2)
    res = march(p, range(4), 3, levels, np.arange(p.nx + 1), ("sigma_xy", "sigma_yy"))
    tol = 8 * EPS32 * p.n_half * 5.0
    y = (levels * p.dy)[:, None, None]
    assert np.max(np.abs(res["sigma_yy"] - y)) < tol
    assert np.max(np.abs(res["sigma_xy"])) < tol
    assert res["caps"].sum() == 0


def test_float32_fields_are_their_float64_twins_to_float32_rounding():
    """Correlated fields in float32 (normals and Phi in float32, the states in float64):
    the angle fields differ from float64's by the float32 rounding of the angle (a few
    eps32 of it) and the density factor by that of 1 + zeta u, i.e. the offsets u agree to
    a few ulps. Realizations are the same whatever the block they run in."""
    kw = dict(
        wall="coulomb", dx=1 / 24, depth=1.0, zeta_phi=0.1, zeta_delta=0.1, zeta_rho=0.1,
        ell_phi=(0.1, 0.2), ell_delta=0.1, ell_rho=(0.2, 0.1),
    )  # fmt: skip
    fields = ("phi_field", "delta_field", "rho_field", "sigma_yy")
    res = {}
    for prec in ("float64", "float32"):
        p = build_problem(30, 15, precision=prec, **kw)
        res[prec] = march(p, range(2, 39), 5, kept_levels(p), kept_nodes(p), fields)
    for name, top in (("phi_field", 33.0), ("delta_field", 16.5), ("rho_field", 1.1)):
        a, b = res["float64"][name], res["float32"][name]
        assert b.dtype == np.float32
        assert 0 < np.abs(b - a).max() < 8 * EPS32 * top, name
    lv, nodes = kept_levels(p), kept_nodes(p)
    parts = [march(p, r, 5, lv, nodes, fields) for r in (range(2, 15), range(15, 39))]
    for name in fields:
        np.testing.assert_array_equal(
            res["float32"][name], np.concatenate([q[name] for q in parts], axis=-1), err_msg=name
        )


def test_the_size_estimate_counts_float32_results_at_four_bytes():
    import pipeline.limits as limits

    f32 = limits.estimate(validate(EQ))
    f64 = limits.estimate(validate(apply_overrides(EQ, ["grid.precision=float64"])))
    assert 2 * f32.output_bytes == f64.output_bytes
    assert 2 * f32.task_bytes == f64.task_bytes
