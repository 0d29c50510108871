"""The stochastic Janssen equations with correlated noise: Ornstein-Uhlenbeck in depth.

The white noise dW of eqs. (randomjansen) and (randomdensity) is replaced by eta dy, with eta
the stationary Ornstein-Uhlenbeck process of correlation length ell [D],

    E[eta(y) eta(y')] = exp(-|y - y'| / ell) / (2 ell),     so that  int eta -> W  as ell -> 0,

one independent process per noise term. The equation is then an ODE with random
coefficients,

    d s / dy = rho g (1 + eps_d eta_d) - (alpha + eps_f eta_f) s,

integrated by Heun's method (the explicit trapezoid rule) on the exact values of eta at the
step ends: eta is sampled exactly on any spacing by its AR(1) recursion
eta_(n+1) = a eta_n + sqrt((1 - a^2) / (2 ell)) z, a = exp(-h / ell), from a stationary
eta_0 ~ N(0, 1 / (2 ell)). The trapezoid rule on a path that is only Hoelder-1/2 makes the
scheme strong order 1 (measured, tests/test_sde_ou.py). As ell -> 0 the solutions converge
to the Stratonovich SDE (Wong-Zakai), not to the paper's Ito one: see
:func:`pipeline.janssen.closed_forms.correlated_moments` and docs/janssen.md.

Random numbers: z_k of fine step k (k = 0 is eta_0) is lane k % 2 of the normal pair with
counter (k // 2, 1, r, stream), streams STREAM_FRICTION_NOISE and STREAM_DENSITY_NOISE (the
white-noise kernel uses counter word 1 = 0), so realization r is the same path whatever the
batch.
"""

from __future__ import annotations

from dataclasses import dataclass

import numba
import numpy as np

from .. import typed  # noqa: F401  (numba typing of lit)
from ..precision import lit
from ..streams import normal_pair_of, split_seed
from .sde import STREAM_DENSITY_NOISE, STREAM_FRICTION_NOISE, check_finite, kept_levels


@dataclass(frozen=True)
class OuProblem:
    """One Janssen problem with Ornstein-Uhlenbeck noise, non-dimensional.

    Attributes
    ----------
    alpha : float
        Wall-transfer rate 2 tan(delta) K / D [1/D].
    eps_friction, eps_density : float
        Noise intensities (0: that term is off and draws nothing).
    ell_friction, ell_density : float
        Correlation lengths [D] (ignored for a term that is off).
    rho_g, s0 : float
        Weight per unit volume (1) and sigma_bar at y = 0.
    clip_friction : bool
        Keep the wall-transfer rate alpha + eps_f eta_f at or above 0 (a friction
        coefficient cannot be negative); each step that needed it is counted. Off: the
        linear equation of the exact moments.
    """

    alpha: float
    eps_friction: float = 0.0
    eps_density: float = 0.0
    ell_friction: float = 1.0
    ell_density: float = 1.0
    rho_g: float = 1.0
    s0: float = 0.0
    clip_friction: bool = False


@numba.njit(inline="always", nogil=True, cache=True)
def _next_normal(k, kept, r, stream, k0, k1, like):
    """(normal k of path r, the normal to keep for k + 1): normal k is normal k % 2 of
    Philox pair (k // 2, 1, r), and k runs 0, 1, 2, ..., so a pair is drawn on even k and
    its second normal, ``kept``, used on the odd k after it."""
    if k % 2 == 0:
        return normal_pair_of(k // 2, 1, r, stream, k0, k1, like)
    return kept, kept


@numba.njit(nogil=True, cache=True)
def _ou_kernel(out, keep, p, dy, nsteps, substeps, k0, k1, r0, clips):
    """Advance paths r0 .. r0+R-1 by Heun steps of dy on eta sampled every dy / substeps;
    out[j, r] = s at level keep[j]; clips[r] counts the clipped rates (p[7] > 0: clip).
    Returns (r, step) of a non-finite value, or (-1, -1)."""
    a, eps_f, eps_d, ell_f, ell_d, rho_g, s0 = p[0], p[1], p[2], p[3], p[4], p[5], p[6]
    clip = p[7] > 0.0
    n_real = out.shape[1]
    # the precision of p (grid.precision) throughout
    zero, half, one, two = lit(0.0, a), lit(0.5, a), lit(1.0, a), lit(2.0, a)
    dy = lit(dy, a)
    h = dy / lit(substeps, a)
    af, ad = np.exp(-h / ell_f), np.exp(-h / ell_d)
    cf, cd = np.sqrt((one - af * af) / (two * ell_f)), np.sqrt((one - ad * ad) / (two * ell_d))
    j = 0
    if keep[0] == 0:
        out[0, :] = s0
        j = 1
    for r in range(n_real):
        rr = r0 + r
        s = s0
        ef, ed, zf_next, zd_next = zero, zero, zero, zero
        if eps_f > 0:
            z0, zf_next = _next_normal(0, zero, rr, STREAM_FRICTION_NOISE, k0, k1, a)
            ef = z0 / np.sqrt(two * ell_f)
        if eps_d > 0:
            z0, zd_next = _next_normal(0, zero, rr, STREAM_DENSITY_NOISE, k0, k1, a)
            ed = z0 / np.sqrt(two * ell_d)
        jr = j
        for n in range(nsteps):
            ef1, ed1 = ef, ed
            for m in range(substeps):
                k = n * substeps + m + 1
                if eps_f > 0:
                    zf, zf_next = _next_normal(k, zf_next, rr, STREAM_FRICTION_NOISE, k0, k1, a)
                    ef1 = af * ef1 + cf * zf
                if eps_d > 0:
                    zd, zd_next = _next_normal(k, zd_next, rr, STREAM_DENSITY_NOISE, k0, k1, a)
                    ed1 = ad * ed1 + cd * zd
            ra, rb = a + eps_f * ef, a + eps_f * ef1
            if clip:
                clips[r] += (1.0 if ra < zero else 0.0) + (1.0 if rb < zero else 0.0)
                ra, rb = max(ra, zero), max(rb, zero)
            k1s = rho_g * (one + eps_d * ed) - ra * s
            pred = s + dy * k1s
            k2s = rho_g * (one + eps_d * ed1) - rb * pred
            s = s + half * dy * (k1s + k2s)
            ef, ed = ef1, ed1
            if not np.isfinite(s):
                return rr, n + 1
            if jr < keep.shape[0] and keep[jr] == n + 1:
                out[jr, r] = s
                jr += 1
    return -1, -1


def simulate_ou(
    problem: OuProblem,
    dy: float,
    nsteps: int,
    realizations: range,
    seed: int,
    keep: np.ndarray | None = None,
    substeps: int = 1,
    clips: np.ndarray | None = None,
    precision: str = "float64",
) -> np.ndarray:
    """Integrate a batch of paths; returns s at the kept levels, shape (len(keep), R).

    ``clips`` (R,), if given, receives the number of step ends whose friction rate was
    clipped at 0 (``problem.clip_friction``).

    ``substeps``: eta is sampled every dy / substeps and the step uses its values at the
    step ends, so runs with different dy see the same eta path (convergence studies).

    ``precision`` (grid.precision): the state, eta and the Box-Muller transform in that
    type; the clip counts in float64.

    Raises
    ------
    NonFiniteError
        Naming the realization and depth where the first NaN or inf appeared.
    """
    keep, out = kept_levels(keep, nsteps, realizations, precision)
    k0, k1 = split_seed(seed)
    pr = problem
    p = np.array(
        [pr.alpha, pr.eps_friction, pr.eps_density, pr.ell_friction, pr.ell_density,
         pr.rho_g, pr.s0, 1.0 if pr.clip_friction else 0.0],
        dtype=precision,
    )  # fmt: skip
    if clips is None:
        clips = np.zeros(len(realizations))
    r_bad, n_bad = _ou_kernel(out, keep, p, dy, nsteps, substeps, k0, k1, realizations.start, clips)
    check_finite(r_bad, n_bad, dy)
    return out
