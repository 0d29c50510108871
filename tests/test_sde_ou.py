"""The Janssen equations with Ornstein-Uhlenbeck noise: exact moments (checked against
adaptive quadrature), Monte Carlo within 4 standard errors of them, the scheme's order, and
the Wong-Zakai limit, which is the Stratonovich equation and not the paper's Ito one."""

import numpy as np
import pytest
import xarray as xr
from scipy.integrate import dblquad, quad

from pipeline.errors import SceneError
from pipeline.janssen import closed_forms as janssen
from pipeline.janssen.ou import OuProblem, simulate_ou
from pipeline.point import resolve
from pipeline.runs import run
from pipeline.scene import apply_overrides, validate

A = janssen.alpha(30, 15)  # the paper's phi 30, delta 15
SDE = {
    "name": "ou",
    "model": "janssen-sde",
    "material": {"phi": 30, "delta": 15},
    "effects": {"friction_noise": {"eps": 0.3, "correlation_length": 0.1}},
    "grid": {"depth": 2.0, "dy": 0.005},
    "ensemble": {"realizations": 64, "chunk": 16, "seed": 3},
    "output": {"y_every": 100},
}


@pytest.mark.parametrize("ell", [0.02, 0.3, 3.0])
@pytest.mark.parametrize("y", [0.3, 2.0])
def test_exact_moments_match_adaptive_quadrature(ell, y):
    eps_f, eps_d = 0.4, 0.3
    mean, std = janssen.correlated_moments([y], A, eps_f, ell, eps_d, 0.5 * ell)

    def v(t):
        return janssen.ou_integrated_variance(t, ell)

    def c_d(tau):
        return np.exp(-tau / (0.5 * ell)) / ell

    m = quad(lambda t: np.exp(-A * t + 0.5 * eps_f**2 * v(t)), 0, y, epsabs=0, epsrel=1e-12)[0]
    second = dblquad(
        lambda tau, t1: 2
        * np.exp(-A * (2 * t1 - tau) + 0.5 * eps_f**2 * (2 * v(t1) + 2 * v(t1 - tau) - v(tau)))
        * (1 + eps_d**2 * c_d(tau)),
        0, y, 0, lambda t1: t1, epsabs=0, epsrel=1e-11,
    )[0]  # fmt: skip
    assert mean[0] == pytest.approx(m, rel=1e-10)
    assert std[0] == pytest.approx(np.sqrt(second - m * m), rel=1e-8)


def _mc(problem, y_levels, dy, n, substeps=1, seed=7):
    nsteps = round(y_levels[-1] / dy)
    keep = np.rint(np.asarray(y_levels) / dy).astype(np.int64)
    return simulate_ou(problem, dy, nsteps, range(n), seed, keep=keep, substeps=substeps)


@pytest.mark.parametrize(
    "problem",
    [
        OuProblem(alpha=A, eps_friction=0.3, ell_friction=0.05),
        OuProblem(alpha=A, eps_friction=0.3, ell_friction=0.5),
        OuProblem(alpha=A, eps_density=0.3, ell_density=0.1),
        OuProblem(alpha=A, eps_friction=0.3, ell_friction=0.2, eps_density=0.2, ell_density=0.1),
    ],
)
def test_monte_carlo_matches_the_exact_moments_within_4_standard_errors(problem):
    ys = [0.25, 1.0, 2.0]
    dy, n = 0.005, 6000
    s = _mc(problem, ys, dy, n, substeps=2)
    # the step bias is far below the Monte Carlo error: halving dy on the same eta paths
    # (sampled every dy / 2 in both runs) moves the mean by less than SE / 4
    fine = _mc(problem, ys, dy / 2, n)
    m, sd = janssen.correlated_moments(
        ys, problem.alpha, problem.eps_friction, problem.ell_friction, problem.eps_density,
        problem.ell_density,
    )  # fmt: skip
    se_mean = s.std(axis=1, ddof=1) / np.sqrt(n)
    assert np.all(np.abs(fine.mean(axis=1) - s.mean(axis=1)) < se_mean / 4)
    assert np.all(np.abs(s.mean(axis=1) - m) < 4 * se_mean)
    dev = s - s.mean(axis=1, keepdims=True)
    m4 = np.mean(dev**4, axis=1)
    var = s.var(axis=1, ddof=1)
    se_std = np.sqrt(np.maximum(m4 - var**2, 0) / n) / (2 * np.sqrt(var))
    assert np.all(np.abs(np.sqrt(var) - sd) < 4 * se_std)


def test_heun_on_exact_ou_samples_is_strong_order_one():
    p = OuProblem(alpha=A, eps_friction=0.5, ell_friction=0.1)
    y, n, base = 1.0, 400, 0.02
    ref = _mc(p, [y], base / 64, n)[0]  # eta every base / 64 in every run: the same paths
    errs, steps = [], [base, base / 2, base / 4, base / 8]
    for k, dy in enumerate(steps):
        sub = 64 // 2**k
        errs.append(np.sqrt(np.mean((_mc(p, [y], dy, n, substeps=sub)[0] - ref) ** 2)))
    order = np.polyfit(np.log(steps), np.log(errs), 1)[0]
    assert 0.75 < order < 1.35, (order, errs)


def test_the_short_correlation_limit_is_stratonovich_not_ito():
    eps = 0.3
    y = np.array([2.0, 20.0])
    strat = janssen.stratonovich_mean(y, A, eps)
    gaps = []
    for ell in (1e-2, 1e-3, 1e-4):
        m, _ = janssen.correlated_moments(y, A, eps, ell)
        gaps.append(np.max(np.abs(m - strat) / strat))
        # V(t) = t - ell + O(exp(-t/ell)): the mean is off the Stratonovich one by ~eps^2 ell/2
        assert gaps[-1] < eps**2 * ell
    assert gaps[0] / gaps[2] > 50  # converging, first order in ell
    ito = janssen.moments(y, A)[0]
    # the paper's Ito equation saturates lower, by the factor (alpha - eps^2/2) / alpha
    assert strat[1] / ito[1] == pytest.approx(A / (A - eps**2 / 2), rel=1e-6)
    assert strat[1] / ito[1] - 1 > 0.025


def test_realizations_of_a_correlated_run_do_not_depend_on_the_chunks():
    whole = run(resolve(validate(SDE)))
    other = run(resolve(validate(apply_overrides(SDE, ["ensemble.chunk=5"]))))
    xr.testing.assert_identical(whole.sigma_bar, other.sigma_bar)
    assert whole.attrs["noise"] == "ornstein-uhlenbeck" and "ito" not in whole.attrs
    assert float(whole.ell_friction) == 0.1


def test_a_correlated_closed_form_scene_and_the_moments_product(tmp_path, capsys):
    raw = {**SDE, "model": "janssen"}
    raw.pop("ensemble"), raw.pop("output")
    ds = run(resolve(validate(raw)))
    m, s = janssen.correlated_moments(ds.y.values, A, 0.3, 0.1)
    np.testing.assert_allclose(ds.sigma_bar_mean.values, m, rtol=1e-12)
    np.testing.assert_allclose(ds.sigma_bar_std.values, s, rtol=1e-12)
    assert "sigma_bar_std_saturation" not in ds
    from pipeline import products

    mom = products.ensemble_moments(run(resolve(validate(SDE))))
    np.testing.assert_allclose(
        mom.exact_mean.values, janssen.correlated_moments(mom.y.values, A, 0.3, 0.1)[0]
    )


@pytest.mark.parametrize(
    "override,message",
    [
        ("effects.friction_noise.correlation_length=0", "greater than 0"),
        ("effects.friction_noise.correlation_length=-1", "greater than 0"),
        ("effects.friction_noise.correlation_length=.nan", "finite"),
        ("effects.density_noise={eps: 0.1}", "give correlation_length too"),
    ],
)
def test_bad_correlation_lengths_are_refused(override, message):
    with pytest.raises(SceneError, match=message):
        validate(apply_overrides(SDE, [override]))


# --- every finite correlation length, and steps that do not resolve it ----------------------


@pytest.mark.parametrize("ell", [1e-300, 1e-12, 1e-3, 1.0, 1e3, 1e12, 1e16, 1e50, 1e300])
def test_the_exact_moments_are_finite_and_meet_both_limits_for_every_ell(ell):
    """ell -> 0: the Stratonovich equation (Wong-Zakai); ell -> infinity: eta is one normal of
    variance 1/(2 ell) per path, and the std is its first-order effect, eps / sqrt(2 ell)
    int_0^y t exp(-alpha t) dt (relative corrections O(eps^2 / ell)). Computed without the
    cancellations of t - ell (1 - exp(-t / ell)) or of E s^2 - (E s)^2."""
    eps, y = 0.3, np.array([0.5, 2.0, 5.0])
    mean, std = janssen.correlated_moments(y, A, eps, ell)
    assert np.all(np.isfinite(mean)) and np.all(np.isfinite(std)) and np.all(std > 0)
    if ell <= 1e-12:
        np.testing.assert_allclose(mean, janssen.stratonovich_mean(y, A, eps), rtol=1e-9)
    if ell >= 1e12:
        first = eps / np.sqrt(2 * ell) * (1 - np.exp(-A * y) * (1 + A * y)) / A**2
        np.testing.assert_allclose(std, first, rtol=1e-9)
        np.testing.assert_allclose(mean, janssen.mean_stress(y, 30, 15), rtol=1e-9)


def test_the_integrated_variance_has_no_cancellation():
    t = np.array([1e-6, 0.05, 0.0999, 0.1001, 1.0, 30.0])
    for ell in (1.0, 1e8, 1e200):
        exact = np.array(
            [quad(lambda s, ti=ti, ell=ell: (ti - s) * np.exp(-s / ell) / ell, 0, ti, epsabs=0,
                  epsrel=1e-13)[0] for ti in t]
        )  # fmt: skip
        np.testing.assert_allclose(janssen.ou_integrated_variance(t, ell), exact, rtol=1e-12)


@pytest.mark.parametrize(
    "ell,outcome",
    [(0.008, "ok"), (0.004, "warn"), (0.002, "refused"), (1e-300, "refused")],
)
def test_a_step_longer_than_the_correlation_length_is_warned_then_refused(ell, outcome):
    """dy = 0.005: resolved at ell >= dy, warned up to dy = 2 ell (std up to 15 % high,
    measured in pipeline.janssen.stability), refused beyond."""
    import warnings

    from pipeline.errors import ResolutionWarning

    for term in ("friction_noise", "density_noise"):
        raw = apply_overrides(SDE, [f"effects={{{term}: {{eps: 0.3, correlation_length: {ell}}}}}"])
        with warnings.catch_warnings(record=True) as seen:
            warnings.simplefilter("always")
            if outcome == "refused":
                with pytest.raises(SceneError, match="below half a step"):
                    validate(raw)
                continue
            validate(raw)
        warned = [w for w in seen if issubclass(w.category, ResolutionWarning)]
        assert bool(warned) == (outcome == "warn")


def test_the_unresolved_step_is_as_biased_as_the_refusal_says():
    """What the bound stands on: at dy = ell the std is a few per cent high, at dy = 2 ell
    about 15 %, at dy = 4 ell about 50 % (20,000 paths: standard error 0.5 %)."""
    dy, depth, n_real = 0.01, 5.0, 20_000
    n = round(depth / dy)
    ratios = {}
    for k in (1, 2, 4):
        ell = dy / k
        p = OuProblem(alpha=A, eps_density=0.3, ell_density=ell)
        x = simulate_ou(p, dy, n, range(n_real), 3, np.array([n]))[0]
        ratios[k] = x.std() / janssen.correlated_moments([depth], A, 0, 1.0, 0.3, ell)[1][0]
    se = 4 / np.sqrt(2 * n_real)
    assert abs(ratios[1] - 1) < 0.08 and ratios[1] > 1 - se
    assert 0.10 < ratios[2] - 1 < 0.20
    assert ratios[4] - 1 > 0.35
