"""Hard cases: each either runs to the end stable and admissible, or is refused up front."""

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from pipeline.equilibrium import walls
from pipeline.equilibrium.solver import march
from pipeline.errors import SceneError
from pipeline.models.equilibrium.model import problem_from_scene
from pipeline.scene import validate

ALL = ("sigma_xx", "sigma_xy", "sigma_yy")


def scene(
    phi=30.0,
    delta=15.0,
    wall="coulomb",
    zeta_phi=0.0,
    zeta_delta=0.0,
    dx=0.05,
    depth=1.0,
    cfl=0.45,
    state="passive",
    surcharge=0.0,
    zeta_rho=0.0,
):
    effects = {}
    if zeta_phi:
        effects["internal_friction"] = {"zeta": zeta_phi}
    if zeta_delta:
        effects["wall_friction"] = {"zeta": zeta_delta}
    if zeta_rho:
        effects["density"] = {"zeta": zeta_rho}
    return {
        "name": "hard",
        "model": "equilibrium",
        "material": {"phi": phi, "delta": delta, "state": state},
        "effects": effects,
        "grid": {"dx": dx, "depth": depth, "cfl": cfl},
        "wall": wall,
        "surcharge": surcharge,
    }


def bound(phi, wall="coulomb"):
    return float(np.degrees(walls.max_wall_friction(np.radians(phi), wall)))


def check_stable(raw, n_real=3, seed=5):
    """Run; assert finite, admissible, CFL-bounded and force-balanced. Returns the result."""
    p = problem_from_scene(validate(raw))
    d = march(
        p,
        range(n_real),
        seed,
        np.arange(0, p.n_half + 1, 2),
        np.arange(p.nx + 1),
        ALL,
        diagnostics=True,
    )
    for f in ALL:
        assert np.all(np.isfinite(d[f]))
    zp = raw["effects"].get("internal_friction", {}).get("zeta", 0.0)
    t_max = np.tan(np.radians(raw["material"]["phi"] * (1 + zp / 2)))
    assert np.all(np.abs(d["sigma_xy"]) <= t_max * d["sigma_yy"] * (1 + 1e-12) + 1e-14)
    assert np.all(d["sigma_yy"] >= 0)
    assert np.all(d["cfl_max"] <= 0.5 + 1e-12)
    if not raw["effects"].get("density"):
        load, sh = d["load"], d["wall_shear"]
        res = (load[1:] - load[:-1]) - p.dy * (1 - (sh[:, 1] - sh[:, 0]))
        assert np.max(np.abs(res)) < 1e-12 * max(1.0, load.max())
    return p, d


@pytest.mark.parametrize("phi", [10.0, 20.0, 30.0, 40.0, 50.0])
@pytest.mark.parametrize("wall", ["coulomb", "paper"])
def test_friction_angles_from_10_to_50_degrees_run_stably(phi, wall):
    check_stable(scene(phi=phi, delta=0.5 * bound(phi, wall), wall=wall, depth=2.0))


@pytest.mark.parametrize("wall", ["coulomb", "paper"])
def test_no_wall_friction_is_hydrostatic(wall):
    p, d = check_stable(scene(delta=0.0, wall=wall, depth=3.0))
    y = np.arange(0, p.n_half + 1, 2) * p.dy
    np.testing.assert_allclose(
        d["sigma_yy"][:, :, 0], y[:, None] + 0 * d["sigma_yy"][:, :, 0], atol=1e-12
    )


@pytest.mark.parametrize("wall", ["coulomb", "paper"])
def test_wall_friction_just_inside_its_bound_runs_and_just_beyond_is_refused(wall):
    b = bound(30, wall)
    check_stable(scene(delta=b - 0.2, wall=wall, dx=0.1, depth=0.3), n_real=1)
    with pytest.raises(SceneError, match="not time-like"):
        validate(scene(delta=b + 0.2, wall=wall))


def test_random_wall_friction_past_its_bound_is_capped_locally_and_counted():
    _p, d = check_stable(scene(delta=15.0, zeta_delta=1.0, depth=2.0), n_real=4)
    assert d["wall_caps"].sum() > 0  # delta (1 + xi) reaches 22.5 > 19.1 degrees


def test_the_largest_internal_friction_spread_validation_accepts_stays_stable():
    _p, d = check_stable(scene(zeta_phi=1.95, zeta_delta=1.0, depth=1.0), n_real=4)
    assert d["caps"].sum() > 0


@pytest.mark.parametrize(
    "override,pattern",
    [
        ({"grid": {"dx": 0.05, "depth": 1.0, "cfl": 0.95}}, r"grid\.cfl = 0\.95"),
        ({"effects": {"internal_friction": {"zeta": 2.0}}}, r"zeta < 2"),
    ],
)
def test_what_cannot_be_marched_stably_is_refused_up_front(override, pattern):
    with pytest.raises(SceneError, match=pattern):
        validate({**scene(), **override})


def test_fine_grid_dx_0_0025_runs():
    check_stable(scene(dx=0.0025, depth=0.02), n_real=1)


def test_depth_200_runs_and_saturates():
    p, d = check_stable(scene(dx=0.1, depth=200.0, wall="paper"), n_real=1)
    c = d["sigma_yy"][:, p.nx // 2, 0]
    assert abs(c[-1] - c[len(c) // 2]) < 1e-3 * c[-1]


def test_active_state_runs():
    check_stable(scene(state="active", delta=10.0, depth=3.0, zeta_phi=0.1))


def test_surcharge_at_the_top_runs_and_keeps_the_force_balance():
    _p, d = check_stable(scene(surcharge=2.0, depth=2.0, zeta_phi=0.1, zeta_delta=0.1))
    # interior nodes carry the surcharge; the wall nodes report the wall state, which
    # satisfies the wall condition (the corner mismatch of a uniform top load)
    assert d["sigma_yy"][0, 1:-1, 0] == pytest.approx(2.0)
    assert d["sigma_xy"][0, -1, 0] > 0 > d["sigma_xy"][0, 0, 0]


@settings(max_examples=20, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(
    phi=st.floats(10, 50),
    frac=st.floats(0.0, 0.95),
    zeta=st.floats(0.0, 0.5),
    wall=st.sampled_from(["coulomb", "paper"]),
    seed=st.integers(0, 2**32 - 1),
)
def test_property_random_admissible_scenes_are_finite_admissible_and_balanced(
    phi, frac, zeta, wall, seed
):
    check_stable(
        scene(
            phi=phi,
            delta=frac * bound(phi, wall),
            wall=wall,
            zeta_phi=zeta,
            zeta_delta=zeta,
            dx=0.1,
            depth=0.5,
        ),
        n_real=2,
        seed=seed,
    )


@settings(max_examples=15, deadline=None)
@given(phi=st.floats(10, 50), frac=st.floats(0.0, 0.95), wall=st.sampled_from(["coulomb", "paper"]))
def test_property_deterministic_solution_is_symmetric(phi, frac, wall):
    _p, d = check_stable(
        scene(phi=phi, delta=frac * bound(phi, wall), wall=wall, dx=0.1, depth=0.5), n_real=1
    )
    yy, xy = d["sigma_yy"][:, :, 0], d["sigma_xy"][:, :, 0]
    np.testing.assert_allclose(yy, yy[:, ::-1], atol=1e-12 * max(1, yy.max()))
    np.testing.assert_allclose(xy, -xy[:, ::-1], atol=1e-12 * max(1, yy.max()))
