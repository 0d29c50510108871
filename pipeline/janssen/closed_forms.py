"""Janssen theory and the exact moments of its stochastic forms (Pitman 1997, Section 2).

Non-dimensional throughout, as in the paper: length by the bin width D, stress by rho g D,
so ``rho_g = 1`` unless a caller passes another weight. ``y`` is the depth below the fill
surface, ``sigma_bar`` the width-averaged vertical stress.

The stochastic forms are Ito SDEs in depth,

* friction noise (eq. randomjansen): d s = (rho g - alpha s) dy - eps_f s dW_f
* density noise (eq. randomdensity): d s = (rho g - alpha s) dy + eps_d rho g dW_d

and both at once with independent W_f, W_d. Their mean is the Janssen solution (eq.
jansensoln); the variance V = E s^2 - m^2 solves the linear ODE

    V' = (eps_f^2 - 2 alpha) V + eps_f^2 m^2 + (eps_d rho g)^2,   V(0) = 0,

whose exact solution is a sum of integrals of exponentials. Every such integral is a
divided difference of ``exp`` (``exp[x0, ..., xn]``), which we evaluate as the corner entry of
the exponential of a bidiagonal matrix (Opitz's formula). That form has no 0/0 at alpha -> 0,
at eps_f^2 = alpha or at eps_f^2 = 2 alpha, and no cancellation near the top of the bin,
where the paper's closed form (which treats m as constant) fails.
"""

from __future__ import annotations

import warnings
from typing import Literal

import numpy as np
import scipy.linalg
import scipy.special
from numpy.typing import ArrayLike, NDArray

from ..errors import UnboundedMomentWarning

State = Literal["passive", "active"]
Noise = Literal["friction", "density"]


def earth_pressure_ratio(phi: float, state: State = "passive") -> float:
    """Janssen's K = sigma_xx / sigma_yy (paper, assumption 1).

    Parameters
    ----------
    phi : float
        Internal friction angle phi [deg].
    state : {"passive", "active"}
        Passive: sigma_xx major, K = (1 + s)/(1 - s) with s = sin(phi); active: 1/K.
    """
    if state not in ("passive", "active"):
        raise ValueError(f"state = {state!r}: must be 'passive' or 'active'")
    s = np.sin(np.radians(phi))
    k = (1 + s) / (1 - s)
    return float(k if state == "passive" else 1 / k)


def alpha(phi: float, delta: float, state: State = "passive", width: float = 1.0) -> float:
    """Janssen's wall-transfer rate alpha = 2 tan(delta) K / D (eq. janseneqn) [1/D].

    Parameters
    ----------
    phi, delta : float
        Internal and wall friction angles [deg].
    state : {"passive", "active"}
    width : float
        Bin width D (1 in non-dimensional units).
    """
    return 2.0 * np.tan(np.radians(delta)) * earth_pressure_ratio(phi, state) / width


def exp_divided_difference(*points: ArrayLike) -> NDArray[np.float64]:
    """Divided difference exp[x0, ..., xn] of the exponential, elementwise over arrays.

    Exact to rounding for coincident or nearly coincident points (then it is a derivative
    divided by a factorial): it is the (0, n) entry of ``expm`` of the upper bidiagonal
    matrix with the points on its diagonal and ones above it (Opitz 1964).
    """
    pts = np.broadcast_arrays(*[np.asarray(p, dtype=float) for p in points])
    n = len(pts)
    if n == 1:
        return np.exp(pts[0])
    if n == 2:
        a, b = pts
        # exp[a, b] = exp(b) * exprel(a - b); exprel is exact at 0.
        lo = np.minimum(a, b)
        return np.exp(np.maximum(a, b)) * scipy.special.exprel(lo - np.maximum(a, b))
    shape = pts[0].shape
    mats = np.zeros((*shape, n, n))
    for i, p in enumerate(pts):
        mats[..., i, i] = p
        if i + 1 < n:
            mats[..., i, i + 1] = 1.0
    if mats.ndim == 2:
        return np.asarray(scipy.linalg.expm(mats)[0, n - 1])
    flat = mats.reshape(-1, n, n)
    return scipy.linalg.expm(flat)[:, 0, n - 1].reshape(shape)


def mean_stress(
    y: ArrayLike,
    phi: float,
    delta: float,
    state: State = "passive",
    rho_g: float = 1.0,
    width: float = 1.0,
) -> NDArray[np.float64]:
    """Janssen mean vertical stress (eq. jansensoln).

    sigma_bar(y) = (rho g / alpha) (1 - exp(-alpha y)), written as rho g y exp[0, -alpha y]
    so that alpha -> 0 (no wall friction) gives the hydrostatic rho g y without 0/0.

    Parameters
    ----------
    y : array_like
        Depth below the fill surface [D].
    phi, delta : float
        Friction angles [deg].
    state : {"passive", "active"}
    rho_g : float
        Weight per unit volume (1 in non-dimensional units).
    width : float
        Width of the slot [D], as :func:`alpha` takes it; a cylinder of diameter 1 has the
        hydraulic radius of a slot of width 1/2 (A/U = D/4), so ``width=0.5`` gives its mean.
    """
    a = alpha(phi, delta, state, width)
    return _mean(np.asarray(y, dtype=float), a, rho_g)


def _mean(y: NDArray, a: float, rho_g: float) -> NDArray:
    return rho_g * y * scipy.special.exprel(-a * y)


def _variance(y: NDArray, a: float, eps_f: float, eps_d: float, rho_g: float) -> NDArray:
    """Exact Var(sigma_bar) at depth y for friction noise eps_f and density noise eps_d."""
    beta = 2.0 * a - eps_f**2
    var = np.zeros_like(y)
    if eps_f > 0:
        # eps_f^2 rho_g^2 int_0^y e^{-beta (y-s)} m(s)^2 ds = 2 y^3 exp[0, -a y, -2a y, -beta y]
        var = var + 2.0 * (eps_f * rho_g) ** 2 * y**3 * exp_divided_difference(
            0.0 * y, -a * y, -2.0 * a * y, -beta * y
        )
    if eps_d > 0:
        var = var + (eps_d * rho_g) ** 2 * y * scipy.special.exprel(-beta * y)
    return var


def _check_growth(a: float, eps_f: float) -> None:
    if eps_f > 0 and eps_f**2 >= 2 * a:
        warnings.warn(
            f"eps^2 = {eps_f**2:.4g} >= 2 alpha = {2 * a:.4g}: the second moment of the "
            "friction-noise SDE grows without bound with depth; the moments returned at "
            "finite depth are exact, but there is no saturated state",
            UnboundedMomentWarning,
            stacklevel=3,
        )


def stochastic_moments(
    y: ArrayLike,
    phi: float,
    delta: float,
    eps: float,
    noise: Noise = "friction",
    state: State = "passive",
    rho_g: float = 1.0,
) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
    """Exact mean and standard deviation of sigma_bar at depth y.

    Parameters
    ----------
    y : array_like
        Depth [D].
    phi, delta : float
        Friction angles [deg].
    eps : float
        Noise intensity epsilon.
    noise : {"friction", "density"}
        ``friction``: multiplicative noise, eq. (randomjansen); the second moment P solves
        P' = (eps^2 - 2 alpha) P + 2 m rho g exactly, with m(y) the Janssen mean.
        ``density``: additive noise, eq. (randomdensity); std = eps rho g (1 - e^{-2 alpha y})^{1/2}
        / sqrt(2 alpha), tending to eps rho g sqrt(y) as alpha -> 0.
    state : {"passive", "active"}
    rho_g : float

    Returns
    -------
    mean, std : ndarray
        Same shape as ``y``.

    Warns
    -----
    UnboundedMomentWarning
        Friction noise with eps^2 >= 2 alpha: no saturated state exists.
    """
    if noise not in ("friction", "density"):
        raise ValueError(f"noise = {noise!r}: must be 'friction' or 'density'")
    if eps < 0:
        raise ValueError(f"eps = {eps!r}: must be >= 0")
    yy = np.asarray(y, dtype=float)
    a = alpha(phi, delta, state)
    eps_f, eps_d = (eps, 0.0) if noise == "friction" else (0.0, eps)
    _check_growth(a, eps_f)
    return _mean(yy, a, rho_g), np.sqrt(_variance(yy, a, eps_f, eps_d, rho_g))


def moments(
    y: ArrayLike,
    a: float,
    eps_friction: float = 0.0,
    eps_density: float = 0.0,
    rho_g: float = 1.0,
) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
    """Exact mean and std for a given alpha with both noise terms (independent Wiener processes).

    The general form behind :func:`stochastic_moments`; ``a = alpha`` [1/D].
    """
    yy = np.asarray(y, dtype=float)
    _check_growth(a, eps_friction)
    return _mean(yy, a, rho_g), np.sqrt(_variance(yy, a, eps_friction, eps_density, rho_g))


def saturation_approximation_std(
    y: ArrayLike,
    phi: float,
    delta: float,
    eps: float,
    state: State = "passive",
    rho_g: float = 1.0,
) -> NDArray[np.float64]:
    """The paper's printed closed form for the friction-noise std (saturation approximation).

    P = 2 m rho g / (2 alpha - eps^2) [1 - exp(-(2 alpha - eps^2) y)] with m = m(y) inserted
    as though it were constant. Right once the stress has saturated (alpha y >> 1); near the
    top it overstates the standard deviation many times over (std ~ y instead of
    eps y^{3/2}/sqrt(3)). Provided for comparison only.
    """
    yy = np.asarray(y, dtype=float)
    a = alpha(phi, delta, state)
    m = _mean(yy, a, rho_g)
    p = 2.0 * m * rho_g * yy * scipy.special.exprel(-(2.0 * a - eps**2) * yy)
    return np.sqrt(np.maximum(p - m**2, 0.0))


def saturated_std(
    phi: float,
    delta: float,
    eps: float,
    noise: Noise = "friction",
    state: State = "passive",
    rho_g: float = 1.0,
) -> float:
    """Standard deviation of sigma_bar deep in the bin (y -> infinity).

    Friction noise: (eps rho g / alpha) / sqrt(2 alpha - eps^2), which the paper estimates as
    m eps / sqrt(2 alpha); density noise: eps rho g / sqrt(2 alpha).

    Raises
    ------
    ValueError
        Friction noise with eps^2 >= 2 alpha (the second moment grows without bound), or
        alpha = 0 (no wall friction: nothing saturates).
    """
    a = alpha(phi, delta, state)
    if a == 0:
        raise ValueError(f"delta = {delta!r}: with no wall friction the stress never saturates")
    if noise == "density":
        return eps * rho_g / np.sqrt(2 * a)
    if eps**2 >= 2 * a:
        raise ValueError(
            f"eps = {eps!r}: eps^2 = {eps**2:.4g} >= 2 alpha = {2 * a:.4g}, the second moment "
            "grows without bound and there is no saturated standard deviation"
        )
    return eps * rho_g / a / np.sqrt(2 * a - eps**2)


# --- correlated (Ornstein-Uhlenbeck) noise ---------------------------------------------------


def ou_integrated_variance(t: ArrayLike, ell: float) -> NDArray[np.float64]:
    """V(t) = Var int_0^t eta = t - ell (1 - exp(-t / ell)) for the Ornstein-Uhlenbeck eta of
    :mod:`pipeline.janssen.ou` (covariance exp(-|dy| / ell) / (2 ell)); V -> t as ell -> 0."""
    t = np.asarray(t, dtype=float)
    x = t / ell
    # V = ell g(x), g(x) = x - 1 + exp(-x): for small x the two terms cancel to x^2 / 2,
    # so below x = 0.1 the series V = (t x / 2) (1 - x/3 + x^2/12 - ...) replaces them (to
    # x^12: terms below 1e-19 of V), written so that t x / 2 does not underflow for ell
    # up to 1e300
    small = x < 0.1
    xs = np.where(small, x, 0.0)
    ratio = np.zeros_like(xs)
    term = np.ones_like(xs)
    for k in range(3, 15):
        ratio += term
        term = -term * xs / k
    with np.errstate(over="ignore", invalid="ignore"):
        direct = t + ell * np.expm1(-np.where(small, 1.0, x))
    return np.where(small, 0.5 * t * xs * ratio, direct)


def _gauss(b: NDArray, x: NDArray, w: NDArray, scale: float) -> tuple[NDArray, NDArray]:
    """Gauss-Legendre nodes and weights (reference nodes x, w) on [0, b] for every b at
    once, shape (len(b), 2 len(x)): graded, the first 12 scale lengths get their own panel
    (the integrands vary on the scale ell there); an empty panel gets zero weights."""
    b = np.asarray(b, dtype=float)[:, None]
    c = np.minimum(b, 12.0 * scale)
    nodes = np.concatenate([0.5 * c * (x + 1.0), c + 0.5 * (b - c) * (x + 1.0)], axis=1)
    weights = np.concatenate([0.5 * c * w + 0.0 * b, 0.5 * (b - c) * w], axis=1)
    return nodes, weights


def correlated_moments(
    y: ArrayLike,
    a: float,
    eps_friction: float = 0.0,
    ell_friction: float = 1.0,
    eps_density: float = 0.0,
    ell_density: float = 1.0,
    rho_g: float = 1.0,
    n: int = 64,
) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
    """Exact mean and std of sigma_bar(y) for Ornstein-Uhlenbeck noise (docs/janssen.md).

    With X(t) = int_(y - t)^y eta_f (Gaussian, variance V_f(t)) the solution is
    s(y) = rho g int_0^y exp(-alpha t - eps_f X(t)) (1 + eps_d eta_d(y - t)) dt, so

        E s   = rho g int_0^y exp(-alpha t + eps_f^2 V_f(t) / 2) dt,
        E s^2 = 2 (rho g)^2 int_0^y dt1 int_0^t1 dtau exp(-alpha (2 t1 - tau)
                 + eps_f^2 [2 V_f(t1) + 2 V_f(t1 - tau) - V_f(tau)] / 2)
                 (1 + eps_d^2 exp(-tau / ell_d) / (2 ell_d)),

    Gaussian integrals of the lognormal factor; evaluated by graded Gauss-Legendre
    quadrature (n nodes a panel; accurate to ~1e-12 relative for the scenes admitted,
    checked against adaptive quadrature in the tests).
    """
    yy = np.atleast_1d(np.asarray(y, dtype=float))
    ef2, ed2 = eps_friction**2, eps_density**2
    scale = min(ell_friction if eps_friction else np.inf, ell_density if eps_density else np.inf)
    scale = scale if np.isfinite(scale) else 1.0

    def vf(t):
        return ou_integrated_variance(t, ell_friction) if ef2 else 0.0 * t

    x, wx = np.polynomial.legendre.leggauss(n)
    mean = np.empty_like(yy)
    var = np.empty_like(yy)
    for i, yi in enumerate(yy):
        if yi <= 0:
            mean[i], var[i] = 0.0, 0.0
            continue
        t, w = (v[0] for v in _gauss(np.array([yi]), x, wx, scale))
        mean[i] = rho_g * np.sum(w * np.exp(-a * t + 0.5 * ef2 * vf(t)))
        # the inner integral over tau in [0, t1], for every outer node t1 at once
        t1 = t[:, None]
        tau, wt = _gauss(t, x, wx, scale)
        t2 = t1 - tau
        v1, v2 = vf(t1), vf(t2)
        # the variance itself, not E s^2 - (E s)^2 (which cancels to nothing when the noise
        # is weak, e.g. ell -> infinity): with Cov(X(t1), X(t2)) = (V1 + V2 - V(tau)) / 2,
        # E[s1 s2] - E s1 E s2 = f1 f2 (exp(eps^2 Cov) (1 + density term) - 1)
        cov = 0.5 * (v1 + v2 - vf(tau)) if ef2 else 0.0 * tau
        base = -a * (t1 + t2) + 0.5 * ef2 * (v1 + v2)
        dens = ed2 * np.exp(-tau / ell_density) / (2.0 * ell_density) if ed2 else 0.0 * tau
        excess = np.expm1(ef2 * cov) + np.exp(ef2 * cov) * dens
        total = float(np.sum(w * np.sum(wt * np.exp(base) * excess, axis=1)))
        var[i] = 2.0 * rho_g**2 * total
    return mean, np.sqrt(np.maximum(var, 0.0))


def stratonovich_mean(y: ArrayLike, a: float, eps_friction: float, rho_g: float = 1.0):
    """Mean of the Stratonovich friction-noise SDE ds = (rho g - alpha s) dy - eps s o dW: the
    Wong-Zakai limit ell -> 0 of the correlated model. Its Ito form has drift
    -(alpha - eps^2/2) s, so the mean is Janssen's with alpha - eps^2 / 2 (larger, and it
    saturates at rho g / (alpha - eps^2 / 2) instead of rho g / alpha)."""
    return _mean(np.asarray(y, dtype=float), a - 0.5 * eps_friction**2, rho_g)
