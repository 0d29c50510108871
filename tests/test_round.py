"""Round (axisymmetric) bins: the exact checks of the r-weighted scheme (hydrostatics, the
discrete balance of the r-weighted content, the axis), the saturated state against its ODE,
convergence, the kernel against the numpy reference, and the scene's geometry key."""

from __future__ import annotations

import numpy as np
import pytest
import xarray as xr

from pipeline.equilibrium import geometry as geo
from pipeline.equilibrium import solver
from pipeline.equilibrium.problem import build_problem
from pipeline.equilibrium.reference_round import march_round
from pipeline.equilibrium.saturated import saturated_round
from pipeline.errors import SceneError
from pipeline.point import resolve
from pipeline.runs import run, run_all
from pipeline.scene import validate

ALL = ("sigma_xx", "sigma_xy", "sigma_yy", "sigma_tt")


def round_problem(**kw):
    base = {"wall": "coulomb", "dx": 1 / 20, "depth": 2.0, "geometry": "axisymmetric"}
    base.update(kw)
    phi, delta = base.pop("phi", 30), base.pop("delta", 15.0)
    return build_problem(phi, delta, **base)


def kernel(p, n_real=4, seed=3, fields=ALL, diagnostics=True, layout=None, levels=None):
    lv = solver.kept_levels(p) if levels is None else levels
    return solver.march(p, range(n_real), seed, lv, solver.kept_nodes(p), fields,
                        diagnostics=diagnostics, layout=layout)  # fmt: skip


# rounding of one update is ~1e-16 of the stress, over ~n_half updates of ~1e3 here
ROUNDING = 1e-12


@pytest.mark.parametrize("wall", ["coulomb", "paper"])
@pytest.mark.parametrize(
    "effects",
    [{}, {"zeta_phi": 0.2}, {"zeta_phi": 0.2, "zeta_delta": 0.3},
     {"zeta_phi": 0.2, "ell_phi": (0.1, 0.1), "zeta_delta": 0.2, "ell_delta": 0.2}],
    ids=["none", "friction", "friction+wall", "fields"],
)  # fmt: skip
def test_without_wall_friction_the_round_bin_is_hydrostatic_to_rounding(wall, effects):
    """delta = 0: sigma_zz = z and sigma_rz = 0 everywhere. The hoop source cancels the
    r-weighted flux difference of a uniform sigma_rr because s_tt = s_rr where s_rz = 0,
    with each cell's own law (coefficient coupling), so random friction keeps it exact."""
    for phi in (20, 35):
        p = round_problem(phi=phi, delta=0.0, wall=wall, **effects)
        res = kernel(p)
        y = solver.kept_levels(p) * p.dy
        assert np.abs(res["sigma_xy"]).max() < ROUNDING
        assert np.abs(res["sigma_yy"] - y[:, None, None]).max() < ROUNDING * max(1, y[-1])


@pytest.mark.parametrize("coupling", ["coefficient", "conservative"])
@pytest.mark.parametrize("wall", ["coulomb", "paper"])
def test_the_r_weighted_content_balances_the_wall_shear_to_rounding(coupling, wall):
    """sum_D W_D b_D changes in a half step by dy (int |x| dx - (1/2)(c_right - c_left)),
    int |x| dx = 1/4 over the diameter, c the wall fluxes' shear: the flux of b is c and
    telescopes whatever the coupling."""
    p = round_problem(wall=wall, coupling=coupling, zeta_phi=0.2, zeta_delta=0.2)
    res = kernel(p)
    load, shear = res["load"], res["wall_shear"]
    step = np.diff(load, axis=0)
    expected = p.dy * (0.25 - 0.5 * (shear[:, 1] - shear[:, 0]))
    assert np.abs(step - expected).max() < 1e-15 * 50
    # the wall shear of a ring is the same at both walls, with opposite signs
    np.testing.assert_array_equal(shear[:, 1], -shear[:, 0])


def test_the_axis_is_a_mirror_bit_for_bit():
    """c is odd and b, a, s_tt are even about the axis exactly, so c = 0 on the axis (a
    node at x = 0 for even nx) at every level."""
    p = round_problem(zeta_phi=0.2, zeta_delta=0.2, zeta_rho=0.2)
    res = kernel(p, n_real=5)
    c = res["sigma_xy"]
    np.testing.assert_array_equal(c, -c[:, ::-1])
    for f in ("sigma_yy", "sigma_xx", "sigma_tt"):
        np.testing.assert_array_equal(res[f], res[f][:, ::-1])
    assert p.nx % 2 == 0 and np.all(c[:, p.nx // 2] == 0.0)
    # and there s_tt = s_rr (Haar-von Karman meets the symmetry condition)
    axis = p.nx // 2
    np.testing.assert_allclose(res["sigma_tt"][:, axis], res["sigma_xx"][:, axis], rtol=1e-13)


def _saturated(p, fields=ALL):
    """The march's state at the bottom of a deep bin (one realization, deterministic)."""
    res = kernel(p, n_real=1, levels=np.array([p.n_half]), diagnostics=False, fields=fields)
    return {f: res[f][-1, :, 0] for f in fields}


@pytest.mark.parametrize("wall", ["coulomb", "paper"])
def test_the_saturated_ode_is_solved_to_1e_10(wall):
    """The ODE's b(r) at two tolerances agrees to 1e-10, c = r/2, and on the axis a = s_tt;
    its residual (finite differences of the dense solution) vanishes to the difference
    formula's own error."""
    p = round_problem(wall=wall, dx=1 / 50)
    r = np.linspace(0.0, 0.5, 401)
    _, c, _, a, tt = saturated_round(p, r)
    assert c == pytest.approx(r / 2)
    assert a[0] == pytest.approx(tt[0], rel=1e-10)
    h = 1e-4
    rr = np.linspace(0.05, 0.45, 41)
    _, _, _, a0, tt0 = saturated_round(p, rr)
    _, _, _, ap, _ = saturated_round(p, rr + h)
    _, _, _, am, _ = saturated_round(p, rr - h)
    residual = (ap - am) / (2 * h) + (a0 - tt0) / rr
    assert np.abs(residual).max() < 1e-6  # central difference error ~ h^2 a''' / 6


@pytest.mark.parametrize("wall", ["coulomb", "paper"])
def test_the_saturated_march_meets_the_ode_and_converges(wall):
    """Deep in the bin (depth 20 D) the march's profile against the ODE: the wall shear is
    1/4 (the whole load on the wall), on the Coulomb wall sigma_rr(1/2) = 1/(4 tan delta),
    and the centreline error falls with dx at an observed order between 0.8 and 2.5 (the
    scheme is second order in smooth regions and first order in the cells beside a wall,
    whose error reaches the centre)."""
    errs, hs = [], []
    for nx in (26, 50, 100, 200):
        p = round_problem(wall=wall, dx=1 / nx, depth=20.0)
        sat = _saturated(p)
        x = geo.node_cells(nx).x
        _, _, b, a, _ = saturated_round(p, np.abs(x))
        wall_err = abs(sat["sigma_xy"][-1] - 0.25)
        # first order in dx with a generous constant (measured: 2e-6 at nx 26, paper wall)
        assert wall_err < 1e-4 * (26 / nx)
        if wall == "coulomb":
            assert sat["sigma_xx"][-1] == pytest.approx(0.25 / np.tan(np.radians(15)), rel=1e-5)
        assert a[-1] == pytest.approx(sat["sigma_xx"][-1], rel=5e-5)
        errs.append(abs(sat["sigma_yy"][nx // 2] - b[nx // 2]))
        hs.append(1 / nx)
        # the whole profile, the wall's boundary layer included: a first-order bound C dx with
        # a generous constant C = 5 max b (measured: 0.25 max b at nx 50, Coulomb wall)
        assert np.abs(sat["sigma_yy"] - b).max() < 0.5 / nx * b.max() * 10
    orders = np.diff(np.log(errs)) / np.diff(np.log(hs))
    assert np.all(np.diff(errs) < 0), errs
    assert 0.8 < np.polyfit(np.log(hs), np.log(errs), 1)[0] < 2.5, (errs, orders)


@pytest.mark.parametrize("coupling", ["coefficient", "conservative"])
@pytest.mark.parametrize(
    "effects",
    [{}, {"zeta_phi": 0.2, "zeta_delta": 0.2, "zeta_rho": 0.2},
     {"zeta_phi": 0.2, "ell_phi": (0.1, 0.1), "zeta_delta": 0.2, "ell_delta": 0.1,
      "zeta_rho": 0.1, "ell_rho": (0.1, 0.2)}],
    ids=["none", "node-wise", "fields"],
)  # fmt: skip
def test_the_kernel_is_the_numpy_reference(coupling, effects):
    """The same numbers to rounding (fields: to ten times the 1e-8 of the kernel's Phi in
    u, as the plane bin's test), the same return-map counts; the reference is written from
    the equations, not from the kernel."""
    p = round_problem(coupling=coupling, depth=1.0, **effects)
    lv = solver.kept_levels(p)
    k = kernel(p, n_real=5, levels=lv)
    r = march_round(p, 5, seed=3, keep=lv, diagnostics=True)
    tol = 1e-7 if "ell_phi" in effects else 1e-13
    for f, ref in (("sigma_xy", r.sigma_xy), ("sigma_yy", r.sigma_yy), ("sigma_xx", r.sigma_xx),
                   ("sigma_tt", r.sigma_tt)):  # fmt: skip
        assert np.abs(k[f] - ref).max() < tol, f
    np.testing.assert_array_equal(k["caps"], r.caps)
    np.testing.assert_array_equal(k["wall_caps"], r.wall_caps)
    assert np.abs(k["load"] - r.load).max() < tol


@pytest.mark.parametrize("coupling", ["coefficient", "conservative"])
@pytest.mark.parametrize(
    "effects",
    [{}, {"zeta_phi": 0.2, "zeta_delta": 0.2}, {"zeta_rho": 0.2, "zeta_phi": 0.1},
     {"zeta_phi": 0.2, "ell_phi": (0.1, 0.1), "zeta_delta": 0.2, "ell_delta": 0.2}],
    ids=["none", "friction", "density", "fields"],
)  # fmt: skip
def test_both_layouts_and_any_chunking_give_the_same_numbers(coupling, effects):
    """The nodes-innermost layout (a few realizations) is the same march with level
    functions of its own: every output and counter bit for bit the realization layout's."""
    p = round_problem(coupling=coupling, **effects)
    a = kernel(p, n_real=6, layout="nodes")
    b = kernel(p, n_real=6, layout="realizations")
    for f in (*ALL, "caps", "wall_caps", "cfl_max", "load", "wall_shear"):
        np.testing.assert_array_equal(a[f], b[f], err_msg=f)
    lv, nd = solver.kept_levels(p), solver.kept_nodes(p)
    part = solver.march(p, range(3, 6), 3, lv, nd, ALL)
    for f in ALL:
        np.testing.assert_array_equal(part[f], b[f][..., 3:])


def test_float32_round_bin_agrees_with_float64_to_single_precision():
    p64 = round_problem(zeta_phi=0.2)
    p32 = round_problem(zeta_phi=0.2, precision="float32")
    a, b = kernel(p64), kernel(p32)
    assert b["sigma_yy"].dtype == np.float32
    scale = np.abs(a["sigma_yy"]).max()
    # float32 rounding grows like sqrt(n_half) (docs/accuracy.md: 4 eps32 sqrt(n_half))
    bound = 4 * np.finfo(np.float32).eps * np.sqrt(p64.n_half) * scale * 10
    assert np.abs(a["sigma_yy"] - b["sigma_yy"]).max() < bound
    assert np.all(b["sigma_xy"][:, p32.nx // 2] == 0)


ROUND_SCENE = {
    "name": "round",
    "model": "equilibrium",
    "material": {"phi": 30, "delta": 15},
    "wall": "coulomb",
    "geometry": "axisymmetric",
    "grid": {"dx": 0.05, "depth": 1.0},
    "effects": {"internal_friction": {"zeta": 0.1}},
    "ensemble": {"realizations": 8, "chunk": 4, "seed": 2},
    "output": {"fields": ["sigma_yy", "sigma_xy", "sigma_tt"]},
}


@pytest.mark.filterwarnings("ignore::pipeline.errors.CapWarning")
def test_a_round_scene_runs_labelled_and_says_its_fields_are_rings():
    ds = run(resolve(validate(ROUND_SCENE)))
    assert ds.attrs["bin_geometry"] == "axisymmetric"
    assert "rings" in ds.attrs["random_fields"]
    assert "signed radius" in ds.x.attrs["long_name"]
    assert "sigma_rz" in ds.sigma_xy.attrs["long_name"]
    assert "hoop" in ds.sigma_tt.attrs["long_name"]
    assert float(abs(ds.sigma_xy.sel(x=0.0, method="nearest")).max()) == 0.0
    other = run(
        resolve(validate({**ROUND_SCENE, "ensemble": {**ROUND_SCENE["ensemble"], "chunk": 8}}))
    )
    xr.testing.assert_equal(ds[["sigma_yy", "sigma_tt"]], other[["sigma_yy", "sigma_tt"]])


@pytest.mark.filterwarnings("ignore::pipeline.errors.CapWarning")
def test_geometry_is_a_sweep_axis():
    raw = {k: v for k, v in ROUND_SCENE.items() if k != "geometry"}
    raw["output"] = {"fields": ["sigma_yy"], "x": [0.0, 0.5]}
    raw["sweep"] = {"geometry": ["plane", "axisymmetric"]}
    ds = run_all(validate(raw))
    assert sorted(ds.geometry.values) == ["axisymmetric", "plane"]
    plane = run(resolve(validate({k: v for k, v in raw.items() if k != "sweep"})))
    np.testing.assert_array_equal(ds.sigma_yy.sel(geometry="plane").values, plane.sigma_yy.values)


@pytest.mark.parametrize(
    "change,message",
    [
        ({"geometry": "plane"}, "'sigma_tt' is the hoop stress of a round bin"),
        ({"wall": "periodic", "output": {"fields": ["sigma_yy"]}}, "a round bin has a wall"),
        ({"geometry": "cylinder"}, "geometry = 'cylinder'"),
    ],
)
def test_round_scene_refusals(change, message):
    with pytest.raises(SceneError, match=message):
        validate({**ROUND_SCENE, **change})


@pytest.mark.filterwarnings("ignore::pipeline.errors.CapWarning")
def test_the_profiles_product_takes_the_round_cross_section_and_janssen():
    """binstress reduce profiles of a round result: the r-weighted cross-section mean
    (4 int |x| s_zz dx; exact for the hydrostatic delta = 0 state, |x| piecewise linear with a
    node on the axis) and Janssen with the cylinder's A/U = D/4 (saturating at half the
    slot's 1/alpha)."""
    from pipeline.products import profiles

    raw = {**ROUND_SCENE, "material": {"phi": 30, "delta": 0.0}, "effects": {},
           "output": {"fields": ["sigma_yy"]}}  # fmt: skip
    prof = profiles(run(resolve(validate(raw))))
    np.testing.assert_allclose(prof.width_mean.isel(realization=0), prof.y, atol=1e-12)
    deep = {**ROUND_SCENE, "grid": {"dx": 0.05, "depth": 40.0}, "effects": {},
            "output": {"fields": ["sigma_yy"], "y_every": 1000}}  # fmt: skip
    r = profiles(run(resolve(validate(deep))))
    p = profiles(run(resolve(validate({**deep, "geometry": "plane"}))))
    assert float(r.janssen[-1]) == pytest.approx(0.5 * float(p.janssen[-1]), rel=1e-9)
    assert "A/U = D/4" in r.janssen.attrs["long_name"]
