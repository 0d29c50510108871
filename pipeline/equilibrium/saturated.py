"""The saturated state of a deep bin, computed without marching.

Deep in a bin the stresses stop changing with depth (d_y = 0), and the equilibrium
equations become ordinary differential equations across the bin.

Plane bin: d_x c = 1 and d_x a = 0, so c = x and a is constant across the bin, its value
set by the wall: a = c_w / t_w at c_w = 1/2, t_w = c/a of the wall reading.

Round bin (:mod:`.geometry`), 0 <= r <= 1/2:

    (1/r) d_r (r c) = 1            ->  c = s_rz = r / 2 (regular on the axis), c(1/2) = 1/4;
    d_r a = -(a - s_tt(a, b)) / r  ->  with a = a(c, b) on the cone,
    d_r b = [-(a - s_tt) / r - a_c / 2] / a_b,    (a_c, a_b) = (d a / d c, d a / d b),

integrated from the wall, where the wall reading fixes the state (c_w = 1/4 and
c_w = r_w b_w, r_w the wall's shear ratio sigma_xy / sigma_yy: on the Coulomb wall
a_w = 1 / (4 tan delta)), to the axis, where (a - s_tt)/r -> 0. solve_ivp (DOP853) to a
relative tolerance of 1e-13; the result is checked against its own residual in the tests.
"""

from __future__ import annotations

import numpy as np
from scipy.integrate import solve_ivp

from . import constitutive as mc
from . import geometry as geo
from . import pointwise as pw
from .problem import BinProblem


def wall_ratio(p: BinProblem) -> float:
    """r_w = sigma_xy / sigma_yy of the nominal wall state, capped as the march caps it."""
    s = np.sin(p.phi)
    r_w = pw.wall_ratio(s, np.sin(p.delta), np.cos(p.delta), pw.WALL_KINDS[p.wall], p.branch)
    g2 = p.branch * 2.0 * p.gamma
    c0 = np.cos(p.phi)
    t_cap = pw.cap_ratio(s, s * np.cos(g2) + c0 * np.sin(g2), c0 * np.cos(g2) - s * np.sin(g2))
    return float(min(r_w, t_cap))


def saturated_round(p: BinProblem, r=None):
    """(r, c, b, a, s_tt) of the saturated round bin at the radii r (default 2001 points on
    [0, 1/2]); c = s_rz, b = s_zz, a = s_rr."""
    s, br = np.sin(p.phi), p.branch
    q = 1.0 / (1.0 - s * s)
    b_w = 0.25 / wall_ratio(p)
    r = np.linspace(0.0, 0.5, 2001) if r is None else np.asarray(r, dtype=float)

    def rhs(x, y):
        c, b = 0.5 * x, y[0]
        a = pw.sigma_xx_q(c, b, s, q, br)
        a_c, a_b = pw.jacobian_d(c, b, s, q, br)
        geo_term = (a - geo.hoop_stress(a, b, s, br)) / x
        return [(-geo_term - 0.5 * a_c) / a_b]

    r_end = 1e-9
    sol = solve_ivp(rhs, (0.5, r_end), [b_w], method="DOP853", rtol=1e-13, atol=1e-15,
                    dense_output=True)  # fmt: skip
    if not sol.success:
        raise RuntimeError(f"saturated_round: {sol.message}")
    b = sol.sol(np.maximum(r, r_end))[0]
    c = 0.5 * r
    a = mc.sigma_xx(c, b, s, br)
    return r, c, b, a, geo.hoop_stress(a, b, s, br)


def saturated_plane(p: BinProblem, x=None):
    """(x, c, b, a) of the saturated plane bin: c = x, a = 1 / (2 t_w) with t_w = c/a at the
    wall, and b from the cone at each x (x in [0, 1/2] by symmetry)."""
    s, br = np.sin(p.phi), p.branch
    q = 1.0 / (1.0 - s * s)
    x = np.linspace(0.0, 0.5, 2001) if x is None else np.asarray(x, dtype=float)
    b_w = 0.5 / wall_ratio(p)
    a_w = pw.sigma_xx_q(0.5, b_w, s, q, br)
    # b from a = a_w at c = x: a is homogeneous of degree 1 in (c, b); solve by bisection-free
    # Newton on the smooth branch
    b = np.full_like(x, b_w)
    for _ in range(60):
        a = pw.sigma_xx_q(x, b, s, q, br)
        _, a_b = pw.jacobian_d(x, b, s, q, br)
        b = b - (a - a_w) / a_b
    return x, x.copy(), b, np.full_like(x, a_w)
