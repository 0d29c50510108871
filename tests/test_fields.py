"""Correlated random fields of the equilibrium problem (pipeline.equilibrium.fields).

The law is the specification: u = Phi(g) - 1/2 with g Gaussian, unit variance, correlation
exp(-|dx|/ell_x - |dy|/ell_y). Through the Gaussian copula the correlation of u at a lag
where g has correlation rho is (6/pi) arcsin(rho/2) (Pearson's formula for ranks), and u is
uniform on (-1/2, 1/2). Monte Carlo checks use 4 standard errors of per-realization means
(realizations are independent; points within one are not).
"""

import re
import warnings

import numpy as np
import pytest
import scipy.special as sp
from scipy import stats

from pipeline.equilibrium import fields as fld
from pipeline.equilibrium import reference
from pipeline.equilibrium.problem import build_problem
from pipeline.equilibrium.solver import march
from pipeline.errors import ResolutionWarning
from pipeline.inner import entry
from pipeline.point import resolve
from pipeline.runs import run as solve
from pipeline.scene import apply_overrides, sweep_points, validate

ELL = 0.1


def u_correlation(rho_g):
    return 6.0 / np.pi * np.arcsin(rho_g / 2.0)


# --- the polynomial building blocks against libm and scipy ----------------------------------


def test_phi_matches_scipy_to_1e_8_over_the_whole_line():
    """The weighted fit of log erfcx on z in [0, 4] (error below 8e-9 in Phi - 1/2), times
    exp to 1e-8 relative (it multiplies erfc/2 <= 1/2), and the clamp beyond z = 4 within
    erfc(4)/2 = 7.7e-9: Phi - 1/2 within 1e-8 of scipy's ndtr, on a grid finer than the
    fit's and beyond the clamp; Phi(0) = 1/2 exactly, and Phi is odd exactly."""
    g = np.linspace(-9.0, 9.0, 720_001)
    u = fld.centered_cdf_array(g)
    assert np.abs(u - (sp.ndtr(g) - 0.5)).max() < 1e-8
    assert fld.centered_cdf_array(np.array([0.0]))[0] == 0.0
    h = g[g >= 0]
    assert np.array_equal(fld.centered_cdf_array(-h), -fld.centered_cdf_array(h))


def test_box_muller_parts_match_libm():
    import numba

    @numba.njit
    def parts(u, v, x):
        a, b, c, d = np.empty_like(u), np.empty_like(u), np.empty_like(u), np.empty_like(u)
        for i in range(u.size):
            a[i] = fld.log_unit(u[i])
            b[i], c[i] = fld.sincos_2pi(v[i])
            d[i] = fld.exp_neg(x[i])
        return a, b, c, d

    u = np.geomspace(2.0**-33, 1.0, 50_001)
    v = np.linspace(-0.5, 0.5, 50_001)
    x = np.linspace(-40.0, 0.0, 50_001)
    lg, sn, cs, ex = parts(u, v, x)
    np.testing.assert_allclose(lg, np.log(u), rtol=0, atol=1e-14)
    np.testing.assert_allclose(sn, np.sin(2 * np.pi * v), rtol=0, atol=2e-15)
    np.testing.assert_allclose(cs, np.cos(2 * np.pi * v), rtol=0, atol=2e-15)
    np.testing.assert_allclose(ex, np.exp(x), rtol=1e-8, atol=0)


EPS32 = float(np.finfo(np.float32).eps)


def test_float32_building_blocks_are_accurate_to_a_few_float32_ulps():
    """grid.precision float32 makes the fields' normals and Phi in float32 polynomials.
    Bounds: log and exp within 3 ulps relative; sin/cos within 3 ulps of 1 absolute (the
    angle pi v itself is rounded to float32); Phi - 1/2 within Abramowitz & Stegun 7.1.26's
    1.5e-7 of erf, halved, plus the rounding of t P(t) exp(-z^2) (about 4 ulps: polynomial,
    product, exp), halved: near g = 0, 1/2 - (t P e)/2 cancels to the absolute error."""
    import numba

    @numba.njit
    def parts(u, v, x, g):
        f = np.float32
        a, b, c = np.empty(u.size, f), np.empty(u.size, f), np.empty(u.size, f)
        d, e = np.empty(x.size, f), np.empty(g.size, f)
        for i in range(u.size):
            a[i] = fld.log_unit32(u[i])
            b[i], c[i] = fld.sincos_2pi32(v[i])
        for i in range(x.size):
            d[i] = fld.exp32(x[i])
        for i in range(g.size):
            e[i] = fld.centered_cdf32(g[i])
        return a, b, c, d, e

    u = np.geomspace(2.0**-33, 1.0, 100_001).astype(np.float32)
    v = np.linspace(-0.5, 0.5, 100_001).astype(np.float32)
    x = np.linspace(-87.0, 0.0, 100_001).astype(np.float32)
    g = np.linspace(-9.0, 9.0, 180_001).astype(np.float32)
    lg, sn, cs, ex, ph = parts(u, v, x, g)
    u, v, x, g = (t.astype(float) for t in (u, v, x, g))
    assert np.all(np.abs(lg - np.log(u)) <= 3 * EPS32 * np.maximum(np.abs(np.log(u)), 1.0))
    assert np.abs(sn - np.sin(2 * np.pi * v)).max() < 3 * EPS32
    assert np.abs(cs - np.cos(2 * np.pi * v)).max() < 3 * EPS32
    assert np.all(np.abs(ex - np.exp(x)) <= 3 * EPS32 * np.exp(x))
    assert np.abs(ph - (sp.ndtr(g) - 0.5)).max() < 0.75e-7 + 4 * EPS32 * 0.5
    assert np.array_equal(ph[::-1], -ph)  # odd, exactly


def test_float32_normals_are_the_float64_normals_rounded():
    """The same Philox words through float32 Box-Muller: the uniforms are rounded once
    (eps32/2), the angle 2 pi v to a few ulps, so |dz| stays within a few ulps of the pair's
    radius (rms), far below the normal's own scale. The largest |dz| is bounded by a
    uniform within 2^-25 of 1 that rounds to 1 in float32: radius sqrt(2 * 2^-24) = 3.5e-4
    becomes 0."""
    n_real = 4000
    n64, n32 = np.zeros((5, n_real)), np.zeros((8, n_real), np.float32)
    entry(fld.normals64)(n64, 3, 7, 0, 5, 1, 2)  # compiled, as the kernels run them
    entry(fld.normals32)(n32, 3, 7, 0, 5, 1, 2)
    z, dz = n64[:4], n32[:4].astype(float) - n64[:4]
    rad = np.repeat(np.hypot(z[0::2], z[1::2]), 2, axis=0)
    assert np.sqrt(np.mean(dz**2)) < 4 * EPS32 * np.sqrt(np.mean(rad**2))
    assert 0 < np.abs(dz).max() < 1e-3  # rounded, not equal; never a different normal


# --- the kernel against the numpy oracle -----------------------------------------------------


@pytest.mark.parametrize("wall", ["coulomb", "paper", "periodic"])
@pytest.mark.parametrize("coupling", ["coefficient", "conservative"])
def test_kernel_agrees_with_the_numpy_reference_for_correlated_fields(wall, coupling):
    """The oracle draws the same normals with libm and takes Phi from scipy; the kernel's Phi
    differs by at most 1e-8 in u (above), which moves phi, delta and rho by at most
    1e-8 zeta of themselves; the stresses (of order 1 here) move by that times what the
    march accumulates over its 60 levels and through the wall's return map, allowed an
    order of magnitude, as when Phi was good to 1e-11 and this bound 1e-10: 1e-7."""
    p = build_problem(
        30,
        15 if wall != "periodic" else 0,
        wall=wall,
        dx=0.05,
        depth=1.5,
        coupling=coupling,
        zeta_phi=0.2,
        zeta_delta=0.2,
        zeta_rho=0.1,
        ell_phi=(0.1, 0.2),
        ell_delta=0.1,
        ell_rho=(0.3, 0.05),
    )
    levels = np.arange(0, p.n_half + 1, 2)
    k = march(p, range(3, 9), 4, levels, np.arange(p.nx + 1), ("sigma_xx", "sigma_xy", "sigma_yy"))
    r = reference.march(p, 6, seed=4, r0=3, keep=levels)
    m = r.sigma_yy.shape[1]
    for f in ("sigma_xx", "sigma_xy", "sigma_yy"):
        np.testing.assert_allclose(k[f][:, :m], getattr(r, f), rtol=0, atol=1e-7)
    np.testing.assert_array_equal(k["caps"], r.caps)


def test_the_statistics_of_an_ensemble_do_not_move_beyond_a_tenth_of_a_standard_error():
    """The price of a 1e-8 Phi, in the unit a user reads: over 300 realizations of a fully
    random scene with correlated fields, the mean and the standard deviation of sigma_yy at
    every node of the bottom level, from the kernel and from the oracle (scipy's Phi) on the
    same normals, differ by less than a tenth of their Monte Carlo standard errors
    (std/sqrt(n) and std/sqrt(2(n - 1)))."""
    p = build_problem(
        30,
        15,
        wall="paper",
        dx=0.05,
        depth=1.0,
        zeta_phi=0.2,
        zeta_delta=0.2,
        zeta_rho=0.1,
        ell_phi=(0.1, 0.1),
        ell_delta=0.1,
        ell_rho=(0.1, 0.1),
    )
    n, last = 300, np.array([p.n_half - p.n_half % 2])
    k = march(p, range(n), 2, last, np.arange(p.nx + 1), ("sigma_yy",))["sigma_yy"][0]
    r = reference.march(p, n, seed=2, keep=last).sigma_yy[0]  # (node, realization)
    k = k[: r.shape[0]]
    std = r.std(axis=1, ddof=1)
    assert np.all(std > 0)
    assert np.abs(k.mean(axis=1) - r.mean(axis=1)).max() < 0.1 * (std / np.sqrt(n)).min()
    d_std = np.abs(k.std(axis=1, ddof=1) - std)
    assert np.all(d_std < 0.1 * std / np.sqrt(2 * (n - 1)))


# --- the law of the field ------------------------------------------------------------------


def _fields(dx, dy, n_real=2000, seed=11):
    p = build_problem(
        30,
        15,
        wall="coulomb",
        dx=dx,
        dy=dy,
        depth=0.3,
        zeta_phi=0.01,
        zeta_delta=0.01,
        ell_phi=(ELL, ELL),
        ell_delta=ELL,
    )
    levels = np.rint(np.array([0.0, ELL, 2 * ELL]) / p.dy).astype(np.int64)
    assert np.allclose(levels * p.dy, [0.0, ELL, 2 * ELL]) and (levels % 2 == 0).all()
    res = march(p, range(n_real), seed, levels, np.arange(p.nx + 1), ("phi_field", "delta_field"))
    u = (res["phi_field"] / 30.0 - 1.0) / 0.01  # (level, node, R)
    uw = (res["delta_field"] / 15.0 - 1.0) / 0.01  # (level, wall, R)
    return p, u, uw


def _check_lag(a, b, rho_g):
    """a, b: (pairs, R) values of u at the two ends of each pair."""
    per_real = np.mean(a * b, axis=0)
    est, se = per_real.mean(), per_real.std(ddof=1) / np.sqrt(per_real.size)
    expected = u_correlation(rho_g) / 12.0
    assert abs(est - expected) < 4 * se, (est, expected, se)


@pytest.mark.parametrize("dx,dy", [(0.05, 0.0025), (0.025, 0.00125)])
def test_field_correlation_at_lags_is_the_continuum_one_on_any_grid(dx, dy):
    p, u, uw = _fields(dx, dy)
    s = round(ELL / p.dx)  # nodes per ell
    # (0, ell), (0, 2 ell), (ell, 0), (ell, ell)
    _check_lag(u[0], u[1], np.exp(-1.0))
    _check_lag(u[0], u[2], np.exp(-2.0))
    _check_lag(u[1, :-s], u[1, s:], np.exp(-1.0))
    _check_lag(u[0, :-s], u[1, s:], np.exp(-2.0))
    # the walls: exp(-dy/ell) along each, the two independent
    _check_lag(uw[0], uw[1], np.exp(-1.0))
    _check_lag(uw[:, :1], uw[:, 1:], 0.0)


def test_field_marginal_is_uniform():
    _, u, uw = _fields(0.05, 0.0025)
    mid = u.shape[1] // 2
    assert stats.kstest(u[2, mid] + 0.5, "uniform").pvalue > 1e-3
    assert stats.kstest(uw[2, 0] + 0.5, "uniform").pvalue > 1e-3


def test_cell_centres_of_half_levels_have_the_continuum_law():
    """Odd half levels read the cell centres: node (n - 1, k) and cell (n, k) are dx/2 and dy
    apart. Checked on the numpy form of the recursion (the kernel equals it, above)."""
    nx, dx, dy, n_real = 10, 0.1, 0.02, 4000
    f = reference.GaussianField((5, 6), 0, n_real, 9, nx, dx, dy, 0.15, 0.05)
    nodes = f.offsets(8, nx + 1)
    cells = f.offsets(9, nx)
    assert stats.kstest(cells[4] + 0.5, "uniform").pvalue > 1e-3
    _check_lag(nodes[:-1], cells, np.exp(-0.5 * dx / 0.15 - dy / 0.05))
    _check_lag(nodes[1:], cells, np.exp(-0.5 * dx / 0.15 - dy / 0.05))


def test_a_correlation_length_far_beyond_the_depth_gives_one_value_per_realization():
    p = build_problem(30, 15, dx=0.05, depth=2.0, zeta_phi=0.2, ell_phi=(1e12, 1e12))
    res = march(p, range(200), 3, np.array([0, p.n_half]), np.arange(p.nx + 1), ("phi_field",))
    phi = res["phi_field"]
    spread = phi.max(axis=(0, 1)) - phi.min(axis=(0, 1))
    assert spread.max() < 1e-4  # sqrt(2 * 2 / 1e12) of a unit-variance g
    # and across realizations the values are the paper's uniform spread
    assert stats.kstest((phi[0, 0] / 30 - 1) / 0.2 + 0.5, "uniform").pvalue > 1e-3


def test_large_ell_limit_each_realization_is_a_deterministic_bin_at_its_own_phi():
    """ell >> depth on a Coulomb wall: realization r is the deterministic bin at phi_r, its
    own field value (tested at every kept depth, the saturated end included). Tolerance: the
    field's own spread within a realization (sqrt(2 depth / ell) of a unit g: 1.3e-5 degrees
    at most here) times the sensitivity of sigma_yy (4% per degree at depth 6) is 5e-7
    relative; rtol 1e-6 is twice that."""
    kw = dict(wall="coulomb", dx=0.05, depth=6.0, dy=0.001)
    p = build_problem(30, 15, zeta_phi=0.2, ell_phi=(1e12, 1e12), **kw)
    levels = np.arange(0, p.n_half + 1, 500)
    centre = np.array([p.nx // 2])
    res = march(p, range(4), 8, levels, centre, ("sigma_yy", "phi_field"))
    for r in range(4):
        phi_r = float(res["phi_field"][0, 0, r])
        det = build_problem(phi_r, 15, **kw)
        assert det.n_half == p.n_half and abs(det.dy - p.dy) < 1e-15
        d = march(det, range(1), 0, levels, centre, ("sigma_yy",))["sigma_yy"][:, 0, 0]
        got = res["sigma_yy"][:, 0, r]
        deep = got[-1]
        assert 0.0 < deep < 0.5 * p.depth  # saturated, far below the hydrostatic y
        np.testing.assert_allclose(got, d, rtol=1e-6, atol=1e-9)


# --- promises that hold for correlated fields too --------------------------------------------

SCENE = {
    "name": "corr",
    "model": "equilibrium",
    "material": {"phi": 30, "delta": 15},
    "wall": "paper",
    "effects": {
        "internal_friction": {"zeta": 0.1, "correlation_length": 0.1},
        "wall_friction": {"zeta": 0.1, "correlation_length": 0.2},
    },
    "grid": {"dx": 0.05, "depth": 1.0},
    "ensemble": {"realizations": 12, "chunk": 12, "seed": 5},
    "output": {"fields": ["sigma_yy", "phi_field", "delta_field"]},
}


@pytest.mark.parametrize("chunk", [1, 5])
def test_correlated_realizations_do_not_depend_on_the_chunking(chunk):
    whole = solve(resolve(validate(SCENE)))
    other = solve(resolve(validate(apply_overrides(SCENE, [f"ensemble.chunk={chunk}"]))))
    for f in ("sigma_yy", "phi_field", "delta_field"):
        np.testing.assert_array_equal(whole[f].values, other[f].values)


def test_correlated_realizations_do_not_depend_on_the_outputs_kept():
    full = solve(resolve(validate(SCENE)))
    few = solve(
        resolve(validate(apply_overrides(SCENE, ["output.fields=[sigma_yy]", "output.y=[0.5]"])))
    )
    np.testing.assert_array_equal(
        full.sigma_yy.sel(y=[0.5], method="nearest").values, few.sigma_yy.values
    )


def test_a_switched_off_effect_draws_nothing_beside_a_correlated_one():
    base = solve(resolve(validate(SCENE)))
    plus = solve(
        resolve(
            validate(
                apply_overrides(SCENE, ["effects.density={zeta: 0.0, correlation_length: 0.1}"])
            )
        )
    )
    np.testing.assert_array_equal(base.sigma_yy.values, plus.sigma_yy.values)


def test_field_outputs_are_labelled():
    ds = solve(resolve(validate(SCENE)))
    assert ds.phi_field.dims == ("realization", "y", "x")
    assert ds.phi_field.attrs["units"] == "degree"
    assert ds.delta_field.dims == ("realization", "y", "wall")
    assert list(ds.wall.values) == ["left", "right"]
    assert float(ds.ell_internal_x) == 0.1 and float(ds.ell_wall) == 0.2
    assert "ell" not in ds.coords  # two different lengths: no common one
    # node-wise noise keeps no ell coordinate (its files are as before)
    plain = solve(
        resolve(validate(apply_overrides(SCENE, ["effects={internal_friction: {zeta: 0.1}}"])))
    )
    assert not any(c.startswith("ell") for c in plain.coords)


def test_a_correlation_length_below_the_grid_spacing_warns_with_the_ratio():
    scene = validate(apply_overrides(SCENE, ["effects.internal_friction.correlation_length=0.01"]))
    with pytest.warns(ResolutionWarning) as said:  # across (x) and down (y), one each
        solve(resolve(scene))
    text = [str(w.message) for w in said]
    assert any(re.search(r"correlation_length \(x\) = 0.01 is 0.2 of", m) for m in text)
    assert any(re.search(r"correlation_length \(y\) = 0.01 is 0.93 of", m) for m in text)
    with warnings.catch_warnings():
        warnings.simplefilter("error", ResolutionWarning)
        solve(resolve(validate(SCENE)))


@pytest.mark.parametrize(
    "value,message",
    [
        (0, "must be a length > 0"),
        (-0.1, "must be a length > 0"),
        (".nan", "must be a finite number"),
        (".inf", "must be a finite number"),
        ("{x: 0.1}", "give one length or {x: ..., y: ...}"),
        ("{x: 0.1, y: 0}", "y: must be a length > 0"),
    ],
)
def test_bad_correlation_lengths_are_refused_in_one_line(value, message):
    from pipeline.errors import SceneError

    with pytest.raises(SceneError, match=r"^effects\.internal_friction\.correlation_length") as e:
        validate(apply_overrides(SCENE, [f"effects.internal_friction.correlation_length={value}"]))
    assert message in str(e.value) and "\n" not in str(e.value)


def test_sweep_over_ell_names_points_and_combines_along_ell():
    from pipeline.runs import run_all

    raw = apply_overrides(SCENE, ["sweep={ell: [0.1, 0.3]}", "ensemble.realizations=2"])
    points = sweep_points(validate(raw))
    assert [p.name for p in points] == ["corr_ell0.1", "corr_ell0.3"]
    kw = points[1].problem_kwargs()
    assert kw["ell_delta"] == 0.3 and kw["ell_phi"] == (0.3, 0.3)
    ds = run_all(validate(raw))
    assert ds.sigma_yy.dims[0] == "ell" and list(ds.ell.values) == [0.1, 0.3]


def test_moments_reduce_the_field_outputs_too():
    """reduce: moments keeps no per-realization field; the field's mean and std at a node are
    the marginal's, 30 and 30 x 0.1 / sqrt(12), within 4 standard errors."""
    raw = apply_overrides(
        SCENE,
        [
            "output.reduce=moments",
            "ensemble.realizations=400",
            "ensemble.chunk=100",
            "output.fields=[sigma_yy, phi_field]",
        ],
    )
    import tempfile
    from pathlib import Path

    from pipeline.ensemble import run_ensemble
    from pipeline.store import open_result

    with tempfile.TemporaryDirectory() as d:
        path = run_ensemble(resolve(validate(raw)), Path(d) / "m.nc")
        with open_result(path) as ds:
            assert "phi_field" not in ds and ds.phi_field_mean.dims == ("y", "x")
            point = ds.isel(y=-1, x=5)
            n = 400
            assert abs(float(point.phi_field_mean) - 30.0) < 4 * float(point.phi_field_se)
            sd = 30 * 0.1 / np.sqrt(12)
            assert abs(float(point.phi_field_std) - sd) < 4 * sd / np.sqrt(2 * (n - 1))


def test_sweep_over_ell_applies_to_the_janssen_sde_noise_too():
    from pipeline.runs import run_all

    raw = {
        "name": "ou",
        "model": "janssen-sde",
        "material": {"phi": 30, "delta": 15},
        "effects": {"friction_noise": {"eps": 0.2, "correlation_length": 0.1}},
        "grid": {"depth": 1.0, "dy": 0.05},
        "ensemble": {"realizations": 8},
        "sweep": {"ell": [0.1, 0.5]},
    }
    points = sweep_points(validate(raw))
    assert [p.effects.ell_friction for p in points] == [0.1, 0.5]
    ds = run_all(validate(raw))
    assert list(ds.ell.values) == [0.1, 0.5] and "ell" in ds.sigma_bar.dims
    # a longer correlation length is a different noise: the paths differ
    assert not np.array_equal(ds.sigma_bar.sel(ell=0.1).values, ds.sigma_bar.sel(ell=0.5).values)
