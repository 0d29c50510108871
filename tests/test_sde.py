"""Monte Carlo ensembles of the stochastic Janssen SDE against exact moments and known orders."""

import numpy as np
import pytest

from pipeline.errors import NonFiniteError
from pipeline.janssen import closed_forms as janssen
from pipeline.janssen.sde import STREAM_FRICTION_NOISE, SdeProblem, simulate
from pipeline.streams import normals, philox_block

# --- the random streams ----------------------------------------------------------------------


@pytest.mark.parametrize(
    "counter,key,want",
    [  # Random123 known-answer vectors for philox4x32-10
        ((0, 0, 0, 0), (0, 0), (0x6627E8D5, 0xE169C58D, 0xBC57AC4C, 0x9B00DBD8)),
        ((0xFFFFFFFF,) * 4, (0xFFFFFFFF,) * 2, (0x408F276D, 0x41C83B0E, 0xA20BC7C6, 0x6D5451FD)),
        (
            (0x243F6A88, 0x85A308D3, 0x13198A2E, 0x03707344),
            (0xA4093822, 0x299F31D0),
            (0xD16CFE09, 0x94FDCCEB, 0x5001E420, 0x24126EA1),
        ),
    ],
)
def test_philox_matches_the_random123_known_answers(counter, key, want):
    assert philox_block(counter, key) == want


def test_normals_have_unit_variance_and_gaussian_kurtosis():
    z = normals(3, range(500), 2000, STREAM_FRICTION_NOISE).ravel()
    n = z.size
    assert abs(z.mean()) < 4 / np.sqrt(n)
    assert abs(z.var() - 1) < 4 * np.sqrt(2 / n)
    assert abs(np.mean(z**4) - 3) < 4 * np.sqrt(96 / n)  # Var(z^4) = 105 - 9


def test_realization_streams_do_not_depend_on_the_batch_they_are_drawn_in():
    whole = normals(5, range(0, 40), 33, 0)
    part = normals(5, range(17, 23), 33, 0)
    np.testing.assert_array_equal(whole[17:23], part)
    assert not np.array_equal(normals(6, range(17, 23), 33, 0), part)


# --- ensemble statistics against the exact moments ----------------------------------------------


def discrete_moments(a, eps_f, eps_d, dy, nsteps, milstein):
    """Exact mean and variance of the *numerical scheme* (linear recursion of its moments)."""
    m, p = 0.0, 0.0
    ms, vs = [0.0], [0.0]
    g2 = (1 - a * dy) ** 2 + eps_f**2 * dy + (0.5 * eps_f**4 * dy**2 if milstein else 0.0)
    for _ in range(nsteps):
        # s' = G s + dy + eps_d dW_d, E G = 1 - a dy, E G^2 = g2, dW_d independent of G
        m, p = (1 - a * dy) * m + dy, g2 * p + 2 * dy * (1 - a * dy) * m + dy**2 + eps_d**2 * dy
        ms.append(m)
        vs.append(p - m**2)
    return np.array(ms), np.array(vs)


# (depths, dy, realizations): the step bias grows relative to the Monte Carlo error where the
# spread is small (the top, friction noise), so that case needs the finer step
ENSEMBLES = {
    "friction": (np.array([0.25, 0.5, 1.0, 3.0]), 2.5e-4, 10000),
    "density": (np.array([0.25, 0.5, 1.0, 3.0, 8.0]), 1e-3, 20000),
}


@pytest.mark.parametrize("noise", ["friction", "density"])
@pytest.mark.parametrize("scheme", ["euler", "milstein"])
def test_ensemble_mean_and_variance_match_exact_moments_within_4_standard_errors(noise, scheme):
    levels_y, dy, n_real = ENSEMBLES[noise]
    a, eps = janssen.alpha(30, 15), 0.3
    eps_f, eps_d = (eps, 0.0) if noise == "friction" else (0.0, eps)
    keep = np.rint(levels_y / dy).astype(int)
    nsteps = keep[-1]
    s = simulate(SdeProblem(a, eps_f, eps_d), dy, nsteps, range(n_real), 11, scheme, keep)
    mean, std = janssen.moments(levels_y, a, eps_f, eps_d)

    se_mean = s.std(axis=1, ddof=1) / np.sqrt(n_real)
    dev = s - s.mean(axis=1, keepdims=True)
    var = s.var(axis=1, ddof=1)
    se_var = np.sqrt((np.mean(dev**4, axis=1) - var**2) / n_real)

    # the time-step bias of the scheme itself must be small beside the Monte Carlo error,
    # else a pass or fail would say nothing about the ensemble
    m_h, v_h = discrete_moments(a, eps_f, eps_d, dy, nsteps, scheme == "milstein")
    assert np.all(np.abs(m_h[keep] - mean) < 0.25 * se_mean)
    assert np.all(np.abs(v_h[keep] - std**2) < 0.25 * se_var)

    assert np.all(np.abs(s.mean(axis=1) - mean) < 4 * se_mean)
    assert np.all(np.abs(var - std**2) < 4 * se_var)


def test_ensemble_rejects_the_paper_form_near_the_top():
    a, eps, dy, n_real = janssen.alpha(30, 15), 0.3, 0.002, 20000
    y = np.array([0.25, 0.5])
    keep = np.rint(y / dy).astype(int)
    s = simulate(SdeProblem(a, eps), dy, keep[-1], range(n_real), 12, "milstein", keep)
    sample_std = s.std(axis=1, ddof=1)
    dev = s - s.mean(axis=1, keepdims=True)
    se_std = np.sqrt((np.mean(dev**4, axis=1) - sample_std**4) / n_real) / (2 * sample_std)
    paper = janssen.saturation_approximation_std(y, 30, 15, eps)
    _, exact = janssen.stochastic_moments(y, 30, 15, eps)
    assert np.all(np.abs(sample_std - exact) < 4 * se_std)
    assert np.all(np.abs(sample_std - paper) > 50 * se_std)


# --- convergence orders on geometric Brownian motion (rho g = 0: known solution) ----------------

# strong errors on a noisy problem (the noise term dominates EM's error); weak errors on a
# quieter one, so that the common-random-number estimate resolves them
GBM_STRONG = SdeProblem(alpha=1.0, eps_friction=1.0, rho_g=0.0, s0=1.0)
GBM_WEAK = SdeProblem(alpha=1.0, eps_friction=0.3, rho_g=0.0, s0=1.0)
T, N_FINE = 1.0, 256
SUBSTEPS = [1, 2, 4, 8, 16]  # dy = 1/256 .. 1/16, inside the asymptotic range


def gbm_errors(problem, scheme, n_real, seed):
    z = normals(seed, range(n_real), N_FINE, STREAM_FRICTION_NOISE)
    w = z.sum(axis=1) * np.sqrt(T / N_FINE)
    a, e = problem.alpha, problem.eps_friction
    exact = np.exp(-(a + e**2 / 2) * T - e * w)
    hs, strong, weak1, weak2, se = [], [], [], [], []
    for m in SUBSTEPS:
        nsteps = N_FINE // m
        x = simulate(
            problem, T / nsteps, nsteps, range(n_real), seed, scheme, [nsteps], m,
            check_domain=False,  # the scheme's errors as they are, excursions below 0 too
        )[0]  # fmt: skip
        hs.append(T / nsteps)
        strong.append(np.mean(np.abs(x - exact)))
        # weak errors through common random numbers: E[x - exact] has the weak error as
        # its expectation and the strong error / sqrt(N) as its standard error
        weak1.append(abs(np.mean(x - exact)))
        weak2.append(abs(np.mean(x**2 - exact**2)))
        se.append(max(np.std(x - exact), np.std(x**2 - exact**2)) / np.sqrt(n_real))
    return np.array(hs), np.array(strong), np.array(weak1), np.array(weak2), np.array(se)


def slope(h, err):
    return np.polyfit(np.log(h), np.log(err), 1)[0]


@pytest.mark.parametrize("scheme,strong_order", [("euler", 0.5), ("milstein", 1.0)])
def test_strong_and_weak_orders_on_geometric_brownian_motion(scheme, strong_order):
    h, strong, *_ = gbm_errors(GBM_STRONG, scheme, n_real=4000, seed=21)
    assert abs(slope(h, strong) - strong_order) < 0.15
    h, _, weak1, weak2, se = gbm_errors(GBM_WEAK, scheme, n_real=40000, seed=22)
    assert np.all(weak1 > 10 * se) and np.all(weak2 > 10 * se)  # the errors are resolved
    assert abs(slope(h, weak1) - 1.0) < 0.15
    assert abs(slope(h, weak2) - 1.0) < 0.15


# --- behaviour -----------------------------------------------------------------------------------


def test_a_path_is_the_same_numbers_in_any_batch():
    p = SdeProblem(janssen.alpha(30, 15), 0.3, 0.2)
    whole = simulate(p, 0.01, 300, range(0, 50), 4, "milstein")
    for block in (range(0, 1), range(7, 14), range(49, 50)):
        part = simulate(p, 0.01, 300, block, 4, "milstein")
        np.testing.assert_array_equal(whole[:, block.start : block.stop], part)


def test_non_finite_paths_are_reported_with_realization_and_depth():
    p = SdeProblem(alpha=1.0, eps_friction=200.0)
    with pytest.raises(NonFiniteError, match=r"realization \d+ at depth y = "):
        simulate(p, 0.5, 2000, range(3), 1, "euler")


def test_without_noise_the_kernel_is_euler_for_the_janssen_ode():
    a, dy, n = janssen.alpha(30, 15), 0.01, 500
    s = simulate(SdeProblem(a), dy, n, range(2), 1, "milstein")
    want = (1 - (1 - a * dy) ** np.arange(n + 1)) / a  # closed form of s_{k+1} = s_k(1-a dy)+dy
    np.testing.assert_allclose(s[:, 0], want, rtol=1e-12, atol=1e-15)
    np.testing.assert_array_equal(s[:, 0], s[:, 1])


# --- steps the schemes cannot take ------------------------------------------------------------

SCENE = {
    "name": "steps",
    "model": "janssen-sde",
    "material": {"phi": 30, "delta": 15},
    "effects": {"friction_noise": {"eps": 0.3}},
    "grid": {"depth": 40.0, "dy": 0.01},
    "ensemble": {"realizations": 200, "chunk": 100},
}


def _validate(*overrides):
    from pipeline.scene import apply_overrides, validate

    return validate(apply_overrides(SCENE, list(overrides)))


@pytest.mark.parametrize("dy", [2.0, 1.25])
@pytest.mark.parametrize("scheme", ["euler", "milstein"])
def test_a_step_where_the_mean_diverges_is_refused(dy, scheme):
    """alpha dy >= 2: the step's factor 1 - alpha dy has modulus >= 1 (dy = 2 gave a bottom
    mean of -4.2e6 against Janssen's 0.622 before this check)."""
    from pipeline.errors import SceneError

    a = janssen.alpha(30, 15)
    assert a * 1.25 >= 2  # both steps are past the bound for this material
    with pytest.raises(SceneError, match=r"alpha dy = .* >= 2"):
        _validate(f"grid.dy={dy}", f"grid.scheme={scheme}")


def test_an_inaccurate_step_is_warned_about_well_before_the_bound():
    import warnings

    from pipeline.errors import AccuracyWarning

    a = janssen.alpha(30, 15)
    with warnings.catch_warnings(record=True) as seen:
        warnings.simplefilter("always")
        _validate("grid.dy=0.2", "grid.scheme=euler", "effects={}")  # alpha dy = 0.32
        _validate("grid.dy=0.04", "grid.scheme=euler", "effects={}")  # alpha dy = 0.064
    warned = [str(w.message) for w in seen if issubclass(w.category, AccuracyWarning)]
    assert len(warned) == 1 and f"alpha dy = {0.2 * a:.3g}" in warned[0]


def test_milstein_is_refused_where_its_step_can_cross_zero_and_accepted_where_it_cannot():
    """The Milstein factor 1 - x - eps sqrt(dy) xi + eps^2 dy (xi^2 - 1) / 2 has no real
    root in xi exactly when dy (2 alpha + eps^2) < 1."""
    from pipeline.errors import SceneError

    a, eps = janssen.alpha(30, 15), 30.0
    coarse = 1 / float(np.floor(2 * a + eps**2))  # just past the bound
    fine = 1 / float(np.ceil(2 * a + eps**2))  # just inside it
    assert coarse * (2 * a + eps**2) >= 1 > fine * (2 * a + eps**2)
    with pytest.raises(SceneError, match=r"dy \(2 alpha \+ eps\^2\) < 1"):
        _validate(f"effects.friction_noise.eps={eps}", f"grid.dy={coarse!r}",
                  f"grid.depth={100 * coarse!r}")  # fmt: skip
    _validate(f"effects.friction_noise.eps={eps}", f"grid.dy={fine!r}",
              f"grid.depth={100 * fine!r}")  # fmt: skip
    s = simulate(SdeProblem(a, eps), fine, 100, range(5000), 5, "milstein")
    assert s.min() >= 0  # on every path and level, as the bound says


def test_an_euler_path_that_leaves_the_domain_fails_with_where():
    p = SdeProblem(janssen.alpha(30, 15), 30.0)
    with pytest.raises(NonFiniteError, match=r"left its domain .* realization \d+ at depth y"):
        simulate(p, 0.01, 100, range(100), 5, "euler")
    # the convergence studies switch the check off and see the excursions as they are
    s = simulate(p, 0.01, 3, range(100), 5, "euler", check_domain=False)
    assert s.min() < 0
