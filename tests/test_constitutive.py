"""Mohr-Coulomb closure, characteristic speeds and wall conditions (paper Section 3)."""

import numpy as np
import pytest

from pipeline.equilibrium import constitutive as mc
from pipeline.equilibrium import walls
from pipeline.equilibrium.problem import build_problem
from pipeline.errors import InadmissibleSceneError

PHIS = [10.0, 15.0, 30.0, 45.0, 50.0]


def state_of(sigma, psi, s, branch=1.0):
    """(sigma_xx, sigma_xy, sigma_yy) of the paper's (sigma, psi) form (branch -1: psi from
    the vertical)."""
    return (
        sigma * (1 + branch * s * np.cos(2 * psi)),
        sigma * s * np.sin(2 * psi),
        sigma * (1 - branch * s * np.cos(2 * psi)),
    )


@pytest.mark.parametrize("phi", PHIS)
@pytest.mark.parametrize("branch", [1.0, -1.0])
def test_sigma_xx_recovers_the_paper_change_of_variables(phi, branch):
    s = np.sin(np.radians(phi))
    mu = mc.edge_angle(np.radians(phi), branch)
    psi = np.linspace(-0.95 * mu, 0.95 * mu, 41)
    a, c, b = state_of(1.7, psi, s, branch)
    np.testing.assert_allclose(mc.sigma_xx(c, b, s, branch), a, rtol=1e-12)
    # tau / sigma = s on the cone
    tau = np.sqrt(((a - b) / 2) ** 2 + c**2)
    np.testing.assert_allclose(tau / ((a + b) / 2), s, rtol=1e-12)


@pytest.mark.parametrize("phi", PHIS)
def test_admissible_cone_is_the_shear_ratio_tan_phi(phi):
    s, t_edge = np.sin(np.radians(phi)), np.tan(np.radians(phi))
    assert mc.shear_ratio_of_angle(mc.edge_angle(np.radians(phi)), s) == pytest.approx(t_edge)
    # just inside the cone the discriminant is positive, just outside it is negative
    disc = lambda t: s**2 - (1 - s**2) * t**2  # noqa: E731
    assert disc(t_edge * (1 - 1e-9)) > 0 > disc(t_edge * (1 + 1e-9))


@pytest.mark.parametrize("phi", PHIS)
@pytest.mark.parametrize("branch", [1.0, -1.0])
def test_jacobian_matches_finite_differences(phi, branch):
    s = np.sin(np.radians(phi))
    for t in (-0.6 * np.tan(np.radians(phi)), 0.0, 0.3 * np.tan(np.radians(phi))):
        b, c, h = 1.3, 1.3 * t, 1e-6
        fd_c = (mc.sigma_xx(c + h, b, s, branch) - mc.sigma_xx(c - h, b, s, branch)) / (2 * h)
        fd_b = (mc.sigma_xx(c, b + h, s, branch) - mc.sigma_xx(c, b - h, s, branch)) / (2 * h)
        a_c, a_b = mc.jacobian(t, s, branch)
        # central differences: error ~ h^2 a''' ~ 1e-12; rounding ~ eps/h ~ 1e-10
        assert a_c == pytest.approx(fd_c, abs=1e-8)
        assert a_b == pytest.approx(fd_b, abs=1e-8)


@pytest.mark.parametrize("phi", PHIS)
def test_characteristic_slopes_are_cot_psi_plus_minus_mu(phi):
    """Passive: characteristics at +-(pi/4 - phi/2) from the major principal direction."""
    s, mu = np.sin(np.radians(phi)), mc.edge_angle(np.radians(phi))
    psi = np.linspace(-0.9 * mu, 0.9 * mu, 13)
    _, c, b = state_of(1.0, psi, s)
    lam_m, lam_p = mc.speeds(c / b, s)
    np.testing.assert_allclose(lam_p, 1 / np.tan(psi + mu), rtol=1e-10)
    np.testing.assert_allclose(lam_m, 1 / np.tan(psi - mu), rtol=1e-10)
    # psi = 0: +-tan(pi/4 + phi/2) = +-sqrt(K)
    lm, lp = mc.speeds(0.0, s)
    assert lp == pytest.approx(np.sqrt((1 + s) / (1 - s)), rel=1e-12) and lm == -lp


@pytest.mark.parametrize("phi", [15.0, 30.0])
def test_active_slopes_are_tan_psi_plus_minus_mu(phi):
    s, mu = np.sin(np.radians(phi)), mc.edge_angle(np.radians(phi), 1.0)
    psi = np.linspace(-0.5, 0.5, 11)  # from the vertical
    _, c, b = state_of(1.0, psi, s, -1.0)
    lam_m, lam_p = mc.speeds(c / b, s, -1.0)
    np.testing.assert_allclose(
        np.sort([lam_m, lam_p], axis=0),
        np.sort([np.tan(psi - mu), np.tan(psi + mu)], axis=0),
        rtol=1e-10,
    )


@pytest.mark.parametrize("phi", PHIS)
def test_the_capped_cone_bounds_every_slope_by_cot_gamma(phi):
    s, gamma = np.sin(np.radians(phi)), np.radians(4.0)
    t_cap = mc.cap_ratio(s, gamma)
    assert mc.max_speed(t_cap, s) == pytest.approx(1 / np.tan(gamma), rel=1e-10)
    assert mc.max_speed(0.999 * t_cap, s) < 1 / np.tan(gamma)


@pytest.mark.parametrize("phi", [15.0, 30.0, 45.0])
@pytest.mark.parametrize("delta", [2.0, 8.0, 12.0])
def test_coulomb_wall_mobilises_the_full_friction_and_paper_wall_less(phi, delta):
    p, d = np.radians(phi), np.radians(delta)
    s = np.sin(p)
    psi = walls.wall_angle(p, d, "coulomb")
    a, c, _b = state_of(1.0, psi, s)
    assert c / a == pytest.approx(np.tan(d), rel=1e-12)
    mob = walls.mobilised_friction(p, d, "paper")
    a, c, _ = state_of(1.0, d, s)
    assert np.tan(mob) == pytest.approx(c / a, rel=1e-12)
    assert mob < d


@pytest.mark.parametrize("phi", [15.0, 30.0, 45.0])
def test_wall_friction_bound_keeps_the_wall_state_time_like(phi):
    p = np.radians(phi)
    for wall in ("coulomb", "paper"):
        bound = walls.max_wall_friction(p, wall)
        assert walls.wall_margin(p, bound * (1 - 1e-6), wall) > 0
        assert walls.wall_margin(p, bound * (1 + 1e-6), wall) < 0
    # coulomb: tan(delta) = sin cos / (1 + sin^2), well below phi at large phi
    assert np.degrees(walls.max_wall_friction(np.radians(30), "coulomb")) == pytest.approx(
        19.1066, abs=1e-4
    )


@pytest.mark.parametrize("wall,ok", [("coulomb", False), ("paper", True)])
def test_figure_4a_phi_15_delta_15_is_admissible_only_on_the_paper_wall(wall, ok):
    if ok:
        p = build_problem(15, 15, wall=wall, depth=0.1)
        assert p.psi_wall == pytest.approx(np.radians(15))
    else:
        with pytest.raises(InadmissibleSceneError, match=r"delta must be below 13\.18"):
            build_problem(15, 15, wall=wall, depth=0.1)


def test_just_inside_the_bound_runs_just_outside_is_refused():
    bound = np.degrees(walls.max_wall_friction(np.radians(30), "coulomb"))
    p = build_problem(30, bound - 0.05, wall="coulomb", dx=0.1, depth=0.05)
    assert p.lambda_bound > 50  # the wall characteristic is nearly horizontal
    with pytest.raises(InadmissibleSceneError):
        build_problem(30, bound + 0.05, wall="coulomb", dx=0.1, depth=0.05)


@pytest.mark.parametrize("wall", ["coulomb", "paper"])
def test_saturated_state_balances_the_weight_at_the_walls(wall):
    p, d = np.radians(30), np.radians(15)
    psi_w = walls.wall_angle(p, d, wall)
    x = np.linspace(-0.5, 0.5, 101)
    a, c, b = mc.saturated_profile(x, 30, psi_w)
    assert c[-1] == pytest.approx(0.5) and c[0] == pytest.approx(-0.5)
    np.testing.assert_allclose(mc.sigma_xx(c, b, np.sin(p)), a, rtol=1e-12)
    t = c[-1] / b[-1]
    assert t == pytest.approx(walls.wall_ratio(p, d, wall), rel=1e-12)


def test_coulomb_saturated_centerline_equals_janssen_saturation():
    """sigma_xx = 1/(2 tan delta) (wall balance) and sigma_yy = sigma_xx / K at x = 0."""
    from pipeline.janssen import closed_forms as janssen

    psi_w = walls.wall_angle(np.radians(30), np.radians(15), "coulomb")
    _, _, b = mc.saturated_profile(np.array([0.0]), 30, psi_w)
    assert b[0] == pytest.approx(1 / janssen.alpha(30, 15), rel=1e-12)
