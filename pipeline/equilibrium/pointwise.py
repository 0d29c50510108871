"""The pointwise formulas of the scheme, written once.

Each function is arithmetic on the state of one node: scalars inside the numba kernel
(:mod:`.kernel` registers them as jitable and inlines them), arrays in the numpy reference
(:mod:`.reference`) and in :mod:`.walls`. ``fmin``/``fmax`` are ``np.minimum``/``np.maximum``
here; the kernel maps them to the builtin ``min``/``max``, which compile to single vector
instructions (the two agree for every finite value; non-finite states are caught and
reported where they arise). No numba here: scenes are validated with these bounds without
loading the kernel.

Precision. Every constant is written ``lit(value, x)``: the value in the floating type of x
(:mod:`pipeline.precision`). A bare literal is float64 in numba and would promote a float32
kernel (``grid.precision``) to double arithmetic. In float64 it is the literal itself.

Symbols (non-dimensional, stress by rho g D): c = sigma_xy, b = sigma_yy, s = sin(phi),
q = 1 / (1 - s^2), br = +1 passive / -1 active, t = c / b.
"""

from __future__ import annotations

import numpy as np

from ..precision import lit, tiny

__all__ = ["lit", "tiny"]  # the kernels take them from here

# wall kinds, as the kernel receives them
WALL_COULOMB = 0
WALL_PAPER = 1
WALL_PERIODIC = 2
WALL_KINDS = {"coulomb": WALL_COULOMB, "paper": WALL_PAPER, "periodic": WALL_PERIODIC}


def fmin(a, b):
    return np.minimum(a, b)


def fmax(a, b):
    return np.maximum(a, b)


def clamp_shear(c, b, t_cap):
    """The return map onto the capped cone |c| <= t_cap b at fixed b (the vertical load):
    sigma_xy clamped to +-t_cap max(b, 0)."""
    lim = t_cap * fmax(b, lit(0.0, b))
    return fmin(fmax(c, -lim), lim)


def cone_root(c, b, s2):
    """sqrt(s^2 b^2 - (1 - s^2) c^2), the root of the Mohr-Coulomb quadratic (0 at the cone
    edge and outside it: callers keep states inside, so the clamp absorbs rounding)."""
    return np.sqrt(fmax(s2 * b * b - (lit(1.0, s2) - s2) * c * c, lit(0.0, s2)))


def sigma_xx_q(c, b, s, q, br):
    """sigma_xx = [(1 + s^2) b + br 2 sqrt(s^2 b^2 - (1 - s^2) c^2)] q on the cone (the
    passive root, br = +1, or the active one; constitutive.sigma_xx with q given)."""
    s2 = s * s
    return ((lit(1.0, s2) + s2) * b + br * lit(2.0, s2) * cone_root(c, b, s2)) * q


def coupled_flux_jump(c_l, b_l, c_r, b_r, s2, t_cap, q, br):
    """sigma_xx(c_r, b_r) - sigma_xx(c_l, b_l) of two states by one law (s2 = s^2, q) and one
    capped cone (t_cap): the flux difference of the coefficient coupling, where a cell takes
    both its source nodes' fluxes with its own law."""
    one, two = lit(1.0, s2), lit(2.0, s2)
    root_r = cone_root(clamp_shear(c_r, b_r, t_cap), b_r, s2)
    root_l = cone_root(clamp_shear(c_l, b_l, t_cap), b_l, s2)
    return ((one + s2) * (b_r - b_l) + br * two * (root_r - root_l)) * q


def predicted(v, flux_slope, lam):
    """v half a step down, v - (lam / 2) f_x: the predictor of the staggered scheme (lam =
    dy / dx; f_x dx the limited slope of v's flux)."""
    return v - lit(0.5, lam) * lam * flux_slope


def predicted_b(b, sc, w, lam, dy):
    """sigma_yy half a step down: its flux is sigma_xy (slope sc), its source the weight w,
    b - (lam / 2) sc + (dy / 2) w."""
    return predicted(b, sc, lam) + lit(0.5, lam) * dy * w


def predicted_round(c, b, s, a, sc, c_flux_slope, w, inv_x, axis, lam, dy, br):
    """(sigma_xy, sigma_yy) half a step down in the round bin: the plane predictor with the
    geometric source g = ((a - s_tt) / x, c / x + axis c'), a = sigma_rr of the state (the
    flux of c), s_tt = (a + b)(1 + br s) / 2 the hoop stress, inv_x = 1/x off the axis and
    0 on it, where axis = 1 takes c / x as its limit c' (sc, the limited slope)."""
    half, one = lit(0.5, lam), lit(1.0, lam)
    g_c = (a - half * (a + b) * (one + br * s)) * inv_x
    g_b = c * inv_x + axis * sc
    y = predicted_b(b, sc, w, lam, dy) - half * dy * g_b
    x = predicted(c, c_flux_slope, lam) - half * dy * g_c
    return x, y


def corrected(v_l, s_l, v_r, s_r, f_l, f_r, lam):
    """The plane corrector of a cell without its source: the staggered average of the left
    and right reconstructions less lam (f_r - f_l), the flux difference of the predicted
    states (Nessyahu-Tadmor)."""
    return staggered(v_l, s_l, v_r, s_r) - lam * (f_r - f_l)


def corrected_round(v_l, s_l, v_r, s_r, f_l, f_r, a_l, a_r, rho, lam):
    """The round bin's corrector of a cell without its source terms: the parts a_l = (alpha,
    beta) and a_r of the left and right reconstructions (values v, slopes s) and the flux
    difference through the edges at radii rho = (rho_l, rho_r), (alpha_l v_l + beta_l s_l) +
    (alpha_r v_r + beta_r s_r) - lam (rho_r f_r - rho_l f_l) (geometry.kernel_coefficients)."""
    return ((a_l[0] * v_l + a_l[1] * s_l) + (a_r[0] * v_r + a_r[1] * s_r)) - lam * (
        rho[1] * f_r - rho[0] * f_l
    )


def staggered(v_l, s_l, v_r, s_r):
    """The average over the cell between nodes l and r of their linear reconstructions
    (values v, limited slopes s times dx): (v_l + s_l / 4 + v_r - s_r / 4) / 2."""
    half, quarter = lit(0.5, v_l), lit(0.25, v_l)
    return half * ((v_l + quarter * s_l) + (v_r - quarter * s_r))


def jacobian_d(c, b, s, q, br):
    """Flux Jacobian entries (a_c, a_b) = (d sigma_xx / d c, d sigma_xx / d b) from
    D = sqrt(s^2 b^2 - (1 - s^2) c^2): one division, no c / b. At a stress-free state
    (b = c = 0) a_b is not the limit K; the callers say why that does not matter to them."""
    s2 = s * s
    one, two = lit(1.0, s2), lit(2.0, s2)
    inv_d = one / np.sqrt(fmax(s2 * b * b - (one - s2) * c * c, tiny(s2)))
    return -br * two * c * inv_d, ((one + s2) + br * two * s2 * b * inv_d) * q


def max_speed_d(a_c, a_b):
    """Largest characteristic speed |lambda| = (|a_c| + sqrt(a_c^2 + 4 a_b)) / 2."""
    return lit(0.5, a_c) * (np.abs(a_c) + np.sqrt(a_c * a_c + lit(4.0, a_c) * a_b))


def wall_ratio(s, sd, cd, wall, br):
    """r_w = sigma_xy / sigma_yy at a wall node with sin(phi) = s and wall friction
    sin, cos (sd, cd), without inverse trigonometry (walls.py derives both readings):
    coulomb 2 psi_w = omega + br delta with sin(omega) = sd / s; paper 2 psi_w = 2 delta."""
    if wall == WALL_PAPER:
        s2p = lit(2.0, sd) * sd * cd
        c2p = cd * cd - sd * sd
    else:
        one = lit(1.0, sd)
        so = fmin(sd / s, one)
        co = np.sqrt(fmax(one - so * so, lit(0.0, sd)))
        s2p = so * cd + br * co * sd
        c2p = co * cd - br * so * sd
    return s * s2p / (lit(1.0, s) - br * s * c2p)


def wall_state(c, b, s, q, r_w, side, br):
    """The wall state: the interior state (c, b) moved along the entering characteristic
    onto sigma_xy = side r_w sigma_yy (side -1 at x = -1/2, +1 at x = +1/2).

    One condition per wall: u_w = u_I + beta r_in with r_in = (lambda_in, 1) the right
    eigenvector of the entering family (lambda_+ on the left, lambda_- on the right), so
    the outgoing characteristic variable keeps its interior value and beta solves the
    linear wall condition exactly. lambda_in - side r_w never vanishes. At b = c = 0 (the
    top) the speed differs from its limit, but beta = 0 there.
    """
    a_c, a_b = jacobian_d(c, b, s, q, br)
    lam_in = lit(0.5, a_c) * (a_c - side * np.sqrt(a_c * a_c + lit(4.0, a_c) * a_b))
    beta = -(c - side * r_w * b) / (lam_in - side * r_w)
    b_w = fmax(b + beta, lit(0.0, b))
    return side * r_w * b_w, b_w


def cap_ratio(s, sin_pg, cos_pg):
    """Largest |t| on the capped cone: s cos(phi + g) / (1 - s sin(phi + g)), g = br 2 gamma
    (the shear ratio of the principal angle mu - gamma, constitutive.cap_ratio), from
    sin, cos of phi + g."""
    return s * cos_pg / (lit(1.0, s) - s * sin_pg)
