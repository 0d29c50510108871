"""Janssen theory (paper Section 2): closed forms and exact moments of the stochastic forms."""

import warnings

import numpy as np
import pytest
from scipy.integrate import solve_ivp

from pipeline.janssen import closed_forms as janssen

DEPTHS = np.array([0.01, 0.1, 0.3, 0.7, 1.0, 2.0, 5.0, 10.0, 30.0])


def moment_ode_reference(y, a, eps_f, eps_d, rho_g=1.0):
    """High-precision numerical mean m, second moment P and variance V of the Ito SDE.

    P' = (eps_f^2 - 2 alpha) P + 2 m rho g + (eps_d rho g)^2 is the paper's moment ODE (with
    the density term); V = P - m^2 obeys V' = (eps_f^2 - 2 alpha) V + eps_f^2 m^2 + (eps_d rho
    g)^2, integrated alongside so that the reference variance has no cancellation either.
    """

    def rhs(_, z):
        m, p, v = z
        lam = eps_f**2 - 2 * a
        return [
            rho_g - a * m,
            lam * p + 2 * m * rho_g + (eps_d * rho_g) ** 2,
            lam * v + (eps_f * m) ** 2 + (eps_d * rho_g) ** 2,
        ]

    sol = solve_ivp(
        rhs, (0, y.max()), [0.0, 0.0, 0.0], t_eval=y, rtol=1e-10, atol=1e-16, method="DOP853"
    )
    assert sol.success
    return sol.y


def test_earth_pressure_ratio_is_three_for_phi_30_passive_and_a_third_active():
    assert janssen.earth_pressure_ratio(30, "passive") == pytest.approx(3.0, rel=1e-14)
    assert janssen.earth_pressure_ratio(30, "active") == pytest.approx(1 / 3, rel=1e-14)


def test_alpha_is_twice_tan_delta_times_k():
    assert janssen.alpha(30, 15) == pytest.approx(2 * np.tan(np.radians(15)) * 3.0, rel=1e-14)


def test_mean_stress_solves_the_janssen_equation_and_saturates():
    y = np.linspace(0, 10, 2001)
    m = janssen.mean_stress(y, 30, 15)
    a = janssen.alpha(30, 15)
    dmdy = np.gradient(m, y, edge_order=2)
    # second-order finite differences: error ~ h^2 m'''/6 with h = 0.005
    np.testing.assert_allclose(dmdy + a * m, 1.0, atol=1e-4)
    assert m[0] == 0.0
    assert m[-1] == pytest.approx(1 / a, rel=1e-6)


@pytest.mark.parametrize("a", [0.0, 1e-12, 1e-8])
def test_no_wall_friction_limit_is_hydrostatic_without_zero_over_zero(a):
    y = np.array([1e-6, 0.5, 1.0, 50.0])
    mean, std = janssen.moments(y, a, eps_density=0.3)
    # alpha y <= 5e-7: the corrections to rho g y and eps rho g sqrt(y) are below 1e-6 relative
    np.testing.assert_allclose(mean, y, rtol=1e-6)
    np.testing.assert_allclose(std, 0.3 * np.sqrt(y), rtol=1e-6)
    assert np.all(np.isfinite(mean)) and np.all(np.isfinite(std))


def test_mean_stress_at_delta_zero_is_exactly_hydrostatic():
    y = np.array([0.0, 0.25, 3.0])
    np.testing.assert_array_equal(janssen.mean_stress(y, 30, 0.0), y)


@pytest.mark.parametrize("eps", [0.1, 0.3, 1.0])
def test_density_noise_std_matches_the_paper_closed_form(eps):
    a = janssen.alpha(30, 15)
    _, std = janssen.stochastic_moments(DEPTHS, 30, 15, eps, noise="density")
    paper = eps / np.sqrt(2 * a) * np.sqrt(1 - np.exp(-2 * a * DEPTHS))
    np.testing.assert_allclose(std, paper, rtol=1e-12)


@pytest.mark.parametrize("phi,delta", [(30, 15), (20, 10), (45, 5)])
@pytest.mark.parametrize("eps_factor", [0.2, 1.0, 1.0 / np.sqrt(2), 1.2])
def test_friction_noise_moments_match_the_moment_ode(phi, delta, eps_factor):
    """eps^2 = eps_factor^2 * 2 alpha: below, at alpha, at 2 alpha and beyond (growth)."""
    a = janssen.alpha(phi, delta)
    eps = eps_factor * np.sqrt(2 * a)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", janssen.UnboundedMomentWarning)
        mean, std = janssen.stochastic_moments(DEPTHS, phi, delta, eps, noise="friction")
    m_ref, p_ref, v_ref = moment_ode_reference(DEPTHS, a, eps, 0.0)
    # the reference integrates at rtol 1e-10; its global error stays below 1e-8 here
    np.testing.assert_allclose(mean, m_ref, rtol=1e-8)
    np.testing.assert_allclose(std**2 + mean**2, p_ref, rtol=1e-8)
    np.testing.assert_allclose(std**2, v_ref, rtol=1e-8)


def test_both_noises_together_match_the_moment_ode():
    a = janssen.alpha(30, 15)
    mean, std = janssen.moments(DEPTHS, a, eps_friction=0.4, eps_density=0.2)
    _, p_ref, v_ref = moment_ode_reference(DEPTHS, a, 0.4, 0.2)
    np.testing.assert_allclose(std**2 + mean**2, p_ref, rtol=1e-8)
    np.testing.assert_allclose(std**2, v_ref, rtol=1e-8)


def test_friction_std_near_the_top_grows_like_y_to_three_halves():
    """Var = eps^2 int_0^y m^2 ~ eps^2 y^3/3 (1 - O(alpha y)): std within ~alpha y of it."""
    a = janssen.alpha(30, 15)
    for y in (1e-5, 1e-4, 1e-3):
        _, std = janssen.stochastic_moments(np.array([y]), 30, 15, 0.3)
        assert std[0] == pytest.approx(0.3 * y**1.5 / np.sqrt(3), rel=a * y)


def test_paper_form_is_right_at_saturation_and_far_off_near_the_top():
    eps = 0.3
    _, exact = janssen.stochastic_moments(np.array([0.2, 0.5, 40.0]), 30, 15, eps)
    paper = janssen.saturation_approximation_std(np.array([0.2, 0.5, 40.0]), 30, 15, eps)
    assert paper[2] == pytest.approx(exact[2], rel=1e-10)
    assert paper[0] > 5 * exact[0]
    assert paper[1] > 3 * exact[1]
    assert exact[2] == pytest.approx(janssen.saturated_std(30, 15, eps), rel=1e-10)


def test_unbounded_second_moment_is_said_not_returned_as_garbage():
    a = janssen.alpha(30, 15)
    eps = 1.01 * np.sqrt(2 * a)
    with pytest.warns(janssen.UnboundedMomentWarning, match="without bound"):
        _, std = janssen.stochastic_moments(np.array([1.0, 20.0]), 30, 15, eps)
    assert np.all(np.isfinite(std)) and std[1] > std[0]
    with pytest.raises(ValueError, match="grows without bound"):
        janssen.saturated_std(30, 15, eps)


def test_exp_divided_difference_matches_its_definition_and_its_confluent_limit():
    x = np.array([0.3, -1.1, 2.0])
    want = (np.exp(x[0]) - np.exp(x[1])) / (x[0] - x[1])
    assert janssen.exp_divided_difference(x[0], x[1]) == pytest.approx(want, rel=1e-14)
    d01 = (np.exp(x[0]) - np.exp(x[1])) / (x[0] - x[1])
    d12 = (np.exp(x[1]) - np.exp(x[2])) / (x[1] - x[2])
    want3 = (d01 - d12) / (x[0] - x[2])
    assert janssen.exp_divided_difference(*x) == pytest.approx(want3, rel=1e-12)
    # all points equal: exp(x)/n!
    got = janssen.exp_divided_difference(0.5, 0.5, 0.5, 0.5)
    assert got == pytest.approx(np.exp(0.5) / 6, rel=1e-13)
