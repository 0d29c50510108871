"""The equilibrium solver: physics and behaviour, not snapshots."""

import numpy as np
import pytest
import xarray as xr
from scipy.integrate import quad

from pipeline.equilibrium import constitutive as mc
from pipeline.equilibrium import reference
from pipeline.equilibrium.problem import build_problem
from pipeline.equilibrium.solver import march
from pipeline.errors import NonFiniteStressError
from pipeline.point import resolve
from pipeline.runs import run as solve
from pipeline.scene import apply_overrides, validate

ALL = ("sigma_xx", "sigma_xy", "sigma_yy")


def run(p, n_real=1, seed=0, levels=None, diagnostics=False, initial=None):
    levels = np.arange(0, p.n_half + 1, 2) if levels is None else np.asarray(levels)
    return march(p, range(n_real), seed, levels, np.arange(p.nx + 1), ALL, diagnostics, initial)


# --- the kernel against the numpy oracle ----------------------------------------------------------


@pytest.mark.parametrize("wall", ["coulomb", "paper", "periodic"])
@pytest.mark.parametrize("coupling", ["coefficient", "conservative"])
@pytest.mark.parametrize("scheme,limiter", [("nt", "minmod"), ("nt", "mc"), ("lxf", "minmod")])
def test_kernel_agrees_with_the_numpy_reference_to_rounding(wall, coupling, scheme, limiter):
    p = build_problem(
        30,
        15,
        wall=wall,
        dx=0.05,
        depth=1.5,
        coupling=coupling,
        scheme=scheme,
        limiter=limiter,
        zeta_phi=0.2,
        zeta_delta=0.2,
        zeta_rho=0.1,
    )
    k = run(p, 6, seed=4, diagnostics=True)
    r = reference.march(p, 6, seed=4, diagnostics=True)
    for f, rf in (("sigma_yy", r.sigma_yy), ("sigma_xy", r.sigma_xy), ("sigma_xx", r.sigma_xx)):
        np.testing.assert_allclose(k[f], rf, rtol=0, atol=1e-12)
    np.testing.assert_array_equal(k["caps"], r.caps)
    np.testing.assert_array_equal(k["wall_caps"], r.wall_caps)
    np.testing.assert_allclose(k["load"], r.load, atol=1e-12)
    # the kernel takes square roots only for a row that sets a new maximum: same maxima
    np.testing.assert_allclose(k["cfl_max"], r.cfl_max, rtol=1e-12)


# --- conservation, exact solutions, symmetry ---------------------------------------------------


@pytest.mark.parametrize("wall", ["coulomb", "paper"])
@pytest.mark.parametrize("zeta", [0.0, 0.2])
def test_discrete_vertical_force_balance_holds_to_rounding(wall, zeta):
    """d/dy int sigma_yy dx = 1 - (sigma_xy(+1/2) - sigma_xy(-1/2)) for the wall fluxes used."""
    p = build_problem(30, 15, wall=wall, dx=0.04, depth=3.0, zeta_phi=zeta, zeta_delta=zeta)
    d = run(p, 3, seed=1, diagnostics=True)
    load, shear = d["load"], d["wall_shear"]
    residual = (load[1:] - load[:-1]) - p.dy * (1.0 - (shear[:, 1] - shear[:, 0]))
    assert np.max(np.abs(residual)) < 50 * np.finfo(float).eps * load.max()


@pytest.mark.parametrize("wall,delta", [("coulomb", 0.0), ("paper", 0.0), ("periodic", 15.0)])
def test_no_wall_friction_and_periodic_walls_give_the_hydrostatic_stress_exactly(wall, delta):
    p = build_problem(30, delta, wall=wall, dx=0.05, depth=4.0)
    d = run(p)
    y = np.arange(0, p.n_half + 1, 2) * p.dy
    np.testing.assert_allclose(
        d["sigma_yy"][:, :, 0], np.broadcast_to(y[:, None], (len(y), p.nx + 1)), rtol=0, atol=1e-12
    )
    assert np.max(np.abs(d["sigma_xy"])) < 1e-12


def test_random_friction_keeps_hydrostatic_only_in_coefficient_coupling():
    kw = dict(wall="periodic", dx=0.05, depth=4.0, zeta_phi=0.1)
    coef = run(build_problem(30, 0, coupling="coefficient", **kw), 2)
    cons = run(build_problem(30, 0, coupling="conservative", **kw), 2)
    y = np.arange(coef["sigma_yy"].shape[0]) * 2 * build_problem(30, 0, **kw).dy

    def dev(d):
        return np.max(np.abs(d["sigma_yy"] - y[:, None, None]) / np.maximum(y, 1)[:, None, None])

    assert dev(coef) < 1e-12
    assert dev(cons) > 1e-3  # the jumps of sin(phi) force shear that moves load around


@pytest.mark.parametrize("wall", ["coulomb", "paper"])
def test_deterministic_solution_is_symmetric(wall):
    d = run(build_problem(30, 15, wall=wall, dx=0.04, depth=3.0))
    yy, xy = d["sigma_yy"][:, :, 0], d["sigma_xy"][:, :, 0]
    np.testing.assert_allclose(yy, yy[:, ::-1], atol=1e-12)
    np.testing.assert_allclose(xy, -xy[:, ::-1], atol=1e-12)


@pytest.mark.parametrize("wall", ["coulomb", "paper"])
def test_wall_condition_holds_at_the_wall_nodes_at_every_level(wall):
    p = build_problem(30, 15, wall=wall, dx=0.04, depth=2.0)
    d = run(p)
    xy, yy = d["sigma_xy"][1:, :, 0], d["sigma_yy"][1:, :, 0]
    r_w = mc.shear_ratio_of_angle(p.psi_wall, np.sin(p.phi))
    np.testing.assert_allclose(xy[:, -1], r_w * yy[:, -1], rtol=1e-13)
    np.testing.assert_allclose(xy[:, 0], -r_w * yy[:, 0], rtol=1e-13)


@pytest.mark.parametrize("zeta", [0.0, 0.3])
def test_states_stay_admissible_everywhere(zeta):
    p = build_problem(30, 15, dx=0.04, depth=3.0, zeta_phi=zeta, zeta_delta=zeta)
    d = run(p, 4, seed=2)
    t_max = np.tan(p.phi * (1 + zeta / 2))
    assert np.all(np.abs(d["sigma_xy"]) <= t_max * d["sigma_yy"] * (1 + 1e-12) + 1e-15)
    assert np.all(d["cfl_max"] <= 0.5 + 1e-12)


# --- deep in the bin ------------------------------------------------------------------------------


@pytest.mark.parametrize("wall", ["coulomb", "paper"])
def test_solution_approaches_the_saturated_state_deep_in_the_bin(wall):
    """Averaged over the regular oscillations, the profile tends to the exact y-independent
    state; the error sits next to the walls (first-order wall treatment, steep profile there)
    and halves with dx."""
    errors, l1 = [], []
    for dx in (0.04, 0.02):
        p = build_problem(30, 15, wall=wall, dx=dx, depth=16.0)
        d = run(p, levels=np.arange(0, p.n_half + 1, 2))
        y = np.arange(0, p.n_half + 1, 2) * p.dy
        window = y > 12  # several oscillation periods, long after saturation (1/alpha < 1)
        computed = d["sigma_yy"][window, :, 0].mean(axis=0)
        x = -0.5 + np.arange(p.nx + 1) * dx
        _, _, exact = mc.saturated_profile(x, 30, p.psi_wall)
        rel = np.abs(computed - exact) / exact
        errors.append(rel.max())
        l1.append(rel.mean())
    assert errors[1] < 0.6 * errors[0]
    assert l1[1] < 0.005


def predicted_period(p):
    """Centerline period of the corner-wave pattern: one crossing of the width along the
    + characteristic of the saturated state, int dx / lambda_+(x)."""
    s = np.sin(p.phi)

    def inv_speed(x):
        _, c, b = mc.saturated_profile(np.array([x]), np.degrees(p.phi), p.psi_wall)
        return 1.0 / mc.speeds(c / b, s)[1][0]

    return quad(inv_speed, -0.5, 0.5)[0]


def zero_crossing_period(v, y):
    d = v - np.polyval(np.polyfit(y, v, 2), y)
    i = np.where(np.diff(np.sign(d)) != 0)[0]
    yc = y[i] - d[i] * (y[i + 1] - y[i]) / (d[i + 1] - d[i])
    return 2 * (yc[-1] - yc[0]) / (len(yc) - 1)


@pytest.mark.parametrize("wall", ["coulomb", "paper"])
@pytest.mark.parametrize("phi,delta", [(30, 15), (20, 10)])
def test_regular_oscillations_have_the_period_of_the_characteristics(wall, phi, delta):
    """Paper Fig. 2a: the corner mismatch sends a wave bouncing between the walls."""
    p = build_problem(phi, delta, wall=wall, dx=0.01, depth=8.0)
    d = march(p, range(1), 0, np.arange(0, p.n_half + 1, 2), np.array([p.nx // 2]), ("sigma_yy",))
    y = np.arange(0, p.n_half + 1, 2) * p.dy
    w = (y >= 3) & (y <= 8)
    measured = zero_crossing_period(d["sigma_yy"][w, 0, 0], y[w])
    # the prediction linearizes about the saturated state, which the window has nearly reached
    assert measured == pytest.approx(predicted_period(p), rel=0.1)


# --- convergence ----------------------------------------------------------------------------------


def smooth_periodic(nx):
    x = -0.5 + np.arange(nx) / nx
    return 0.1 * np.sin(2 * np.pi * x), 1.0 + 0.2 * np.cos(2 * np.pi * x)


def smooth_errors(scheme, limiter, ns=(40, 80, 160, 320), n_ref=2560):
    def solve_at(nx):
        # cfl 0.2 keeps every state of this initial data clear of the cap (checked below)
        p = build_problem(
            30, 0, wall="periodic", dx=1 / nx, depth=0.15, scheme=scheme, limiter=limiter, cfl=0.2
        )
        d = march(
            p,
            range(1),
            0,
            np.array([p.n_half]),
            np.arange(nx + 1),
            ("sigma_yy",),
            initial=smooth_periodic(nx),
        )
        assert d["caps"].sum() == 0
        return d["sigma_yy"][0, :, 0]

    ref = solve_at(n_ref)
    return np.array([np.mean(np.abs(solve_at(nx) - ref[:: n_ref // nx])) for nx in ns])


@pytest.mark.parametrize(
    "scheme,limiter,order", [("lxf", "minmod", 1.0), ("nt", "minmod", 2.0), ("nt", "mc", 2.0)]
)
def test_observed_order_on_a_smooth_periodic_problem(scheme, limiter, order):
    """Smooth data, depth 0.15 (well before characteristics cross): the design orders."""
    e = smooth_errors(scheme, limiter)
    observed = np.log2(e[-2] / e[-1])
    assert observed > order - 0.15
    if scheme == "lxf":
        assert observed < order + 0.15


def test_bin_problem_converges_at_first_order_in_l1():
    """The corner mismatch makes the bin solution non-smooth and the wall treatment is first
    order: NT converges at about first order in L1, faster and with smaller errors than LxF."""

    def profile(nx, scheme):
        p = build_problem(30, 15, wall="paper", dx=1 / nx, depth=2.0, scheme=scheme)
        return march(p, range(1), 0, np.array([p.n_half]), np.arange(nx + 1), ("sigma_yy",))[
            "sigma_yy"
        ][0, :, 0]

    ref = profile(640, "nt")
    err = {
        s: np.array([np.mean(np.abs(profile(n, s) - ref[:: 640 // n])) for n in (40, 80, 160)])
        for s in ("nt", "lxf")
    }
    order_nt = np.log2(err["nt"][:-1] / err["nt"][1:])
    assert np.all(order_nt > 0.8)
    assert np.all(err["nt"] < err["lxf"])


# --- randomness and behaviour -------------------------------------------------------------------

SCENE = {
    "name": "eq",
    "model": "equilibrium",
    "material": {"phi": 30, "delta": 15},
    "wall": "paper",  # no return map (a Coulomb wall caps 1 %): these tests are not about it
    "effects": {"internal_friction": {"zeta": 0.1}, "wall_friction": {"zeta": 0.1}},
    "grid": {"dx": 0.05, "depth": 2.0},
    "ensemble": {"realizations": 9, "chunk": 9, "seed": 3},
    "output": {"fields": list(ALL), "x": "all", "y_every": 2},
}


@pytest.mark.parametrize("chunk", [1, 4])
def test_realizations_do_not_depend_on_the_chunking(chunk):
    whole = solve(resolve(validate(SCENE)))
    other = solve(resolve(validate(apply_overrides(SCENE, [f"ensemble.chunk={chunk}"]))))
    for f in ALL:
        xr.testing.assert_identical(whole[f], other[f])


def test_realizations_do_not_depend_on_the_kernel_block_they_fall_in():
    """The kernel marches block_size(nodes) realizations at a time (64 at 129 nodes):
    realizations on both sides of a block edge are the numbers they are alone."""
    from pipeline.equilibrium.kernel import BLOCK_CELLS, block_size

    p = build_problem(30, 15, dx=1 / 128, depth=0.05, zeta_phi=0.2, zeta_delta=0.2, zeta_rho=0.1)
    block = block_size(p.nx + 1)
    assert block == 64 and block * (p.nx + 1) <= BLOCK_CELLS
    levels, nodes = np.array([p.n_half]), np.arange(p.nx + 1)
    many = march(p, range(block + 20), 3, levels, nodes, ALL)
    few = march(p, range(block - 5, block + 5), 3, levels, nodes, ALL)
    for f in ALL:
        np.testing.assert_array_equal(many[f][..., block - 5 : block + 5], few[f])


def test_realizations_do_not_depend_on_the_outputs_kept():
    full = solve(resolve(validate(apply_overrides(SCENE, ["output.y_every=1"]))))
    few = solve(
        resolve(
            validate(
                apply_overrides(
                    SCENE,
                    ["output.x=[0.0, 0.5]", "output.fields=[sigma_yy]", "output.y=[1.0, 2.0]"],
                )
            )
        )
    )
    np.testing.assert_array_equal(
        full.sigma_yy.sel(x=[0.0, 0.5], y=[1.0, 2.0], method="nearest").values, few.sigma_yy.values
    )


def test_an_effect_listed_with_zero_strength_draws_nothing():
    base = solve(
        resolve(validate(apply_overrides(SCENE, ["effects={internal_friction: {zeta: 0.1}}"])))
    )
    plus = solve(
        resolve(
            validate(
                apply_overrides(
                    SCENE, ["effects={internal_friction: {zeta: 0.1}, density: {zeta: 0.0}}"]
                )
            )
        )
    )
    np.testing.assert_array_equal(base.sigma_yy.values, plus.sigma_yy.values)


def test_a_deterministic_scene_runs_one_realization():
    ds = solve(resolve(validate(apply_overrides(SCENE, ["effects={}"]))))
    assert ds.sizes["realization"] == 1


def test_result_is_labelled_and_records_the_treatment():
    ds = solve(resolve(validate(SCENE)))
    assert ds.sigma_yy.dims == ("realization", "y", "x")
    assert ds.x.values[0] == -0.5 and ds.x.values[-1] == 0.5
    for key in (
        "dy",
        "cfl",
        "lambda_bound",
        "cap_angle_deg",
        "cap_events_total",
        "wall",
        "coupling",
        "scene_yaml",
        "seed",
    ):
        assert key in ds.attrs
    assert ds.cap_events.dims == ("realization",)


@pytest.mark.parametrize("layout", ["nodes", "realizations"])
def test_a_non_finite_state_is_reported_with_realization_depth_and_node(layout):
    p = build_problem(30, 15, dx=0.1, depth=0.5)
    c0, b0 = np.zeros(p.nx + 1), np.ones(p.nx + 1)
    b0[4] = np.nan
    with pytest.raises(
        NonFiniteStressError,
        match=r"realization 0 at depth y = [\d.]+ \(half "
        r"step 1\), cell \d",
    ):
        march(
            p,
            range(2),
            0,
            np.array([p.n_half]),
            np.arange(p.nx + 1),
            ALL,
            initial=(c0, b0),
            layout=layout,
        )


@pytest.mark.parametrize("n_nodes", [1, 2, 3, 4, 5, 7, 8, 51])
def test_the_field_of_a_level_is_lane_k_mod_4_of_philox_block_k_div_4(n_nodes):
    """Every node, the last partial block of four included, gets the documented numbers:
    xi = (x + 1/2) 2^-32 - 1/2 of lane k % 4 of the block with counter (k // 4, level, r,
    stream); the affine form offset + scale xi is the same numbers mapped."""
    from pipeline.equilibrium.effects import STREAM_INTERNAL_FRICTION
    from pipeline.equilibrium.noise import fill_uniform, uniform_field
    from pipeline.inner import entry
    from pipeline.streams import philox_block

    key, level, r0, n_real = (12345, 6789), 17, 40, 5
    got = uniform_field(key, level, n_nodes, r0, n_real, STREAM_INTERNAL_FRICTION)
    for k in range(n_nodes):
        for r in range(n_real):
            x = philox_block((k // 4, level, r0 + r, STREAM_INTERNAL_FRICTION), key)[k % 4]
            assert got[k, r] == (x + 0.5) * 2.0**-32 - 0.5
    mapped = np.empty((n_nodes, n_real))
    entry(fill_uniform)(mapped, level, r0, STREAM_INTERNAL_FRICTION, *key, 0.3, 1.0)
    np.testing.assert_array_equal(mapped, 1.0 + 0.3 * got)


@pytest.mark.parametrize("wall", ["coulomb", "paper", "periodic"])
@pytest.mark.parametrize("zeta_phi,zeta_delta", [(0.1, 0.0), (0.0, 0.1), (0.1, 0.1)])
@pytest.mark.parametrize("field", ["node-wise", "correlated"])
def test_zero_wall_friction_stays_hydrostatic_to_rounding_under_random_friction(
    wall, zeta_phi, zeta_delta, field
):
    """delta = 0: no weight reaches the walls, sigma_xy = 0 and sigma_yy = y exactly, whatever
    the random internal or wall friction, with the coefficient coupling: every flux of an
    update, the wall flux included, takes the destination's sin(phi). (With the wall flux
    at the source's sin(phi) this was off by 0.24 at depth 5, with 14,318 return-map events.)
    Tolerance: a few ulps of y per half step, accumulated over the march."""
    ell = {"ell_phi": (0.1, 0.2), "ell_delta": 0.1} if field == "correlated" else {}
    p = build_problem(
        30, 0, wall=wall, dx=0.02, depth=5.0, zeta_phi=zeta_phi, zeta_delta=zeta_delta, **ell
    )
    levels = np.arange(0, p.n_half + 1, 2)
    tol = 8 * np.finfo(float).eps * p.n_half * 5.0
    res = march(p, range(4), 3, levels, np.arange(p.nx + 1), ("sigma_xy", "sigma_yy"))
    y = (levels * p.dy)[:, None, None]
    assert np.max(np.abs(res["sigma_yy"] - y)) < tol
    assert np.max(np.abs(res["sigma_xy"])) < tol
    assert res["caps"].sum() == 0
    ref = reference.march(p, 2, seed=3, keep=levels[:60])
    assert np.max(np.abs(ref.sigma_yy - (levels[:60] * p.dy)[:, None, None])) < tol
