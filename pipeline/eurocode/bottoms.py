"""Hoppers and flat bottoms (EN 1991-4:2006, Section 6).

Hopper symbols: beta the apex half-angle, x the height above the apex [m] (x = h_h at the
transition to the vertical wall, x = x_o at the outlet), S = 2 for a conical hopper (circular
silo) and 1 for a wedge (plane silo), mu_h the hopper wall friction, F the ratio of the wall
normal pressure to the mean vertical stress, b = 0.2 (6.3.2). Pressures in kPa.

Signs: p_n presses on the hopper wall, normal to it and outwards; p_t drags the hopper wall
down its slope, towards the outlet; p_v is the mean vertical stress in the solid.
"""

from __future__ import annotations

import math

import numpy as np

B_FILLING = 0.2  # 6.3.2 (3): the empirical b of F_f


def hopper_geometry(d_c: float, outlet: float, height: float) -> tuple[float, float, float]:
    """(beta [rad], h_h, x_o [m]) of a hopper of vertical height ``height`` from the transition
    (width d_c) to the outlet (width ``outlet``): tan beta = (d_c - outlet) / (2 height); the
    apex lies h_h = (d_c / 2) / tan beta below the transition (similar triangles), the
    outlet at x_o = (outlet / 2) / tan beta above the apex."""
    tb = (d_c - outlet) / (2.0 * height)
    return math.atan(tb), 0.5 * d_c / tb, 0.5 * outlet / tb


def steep_limit(k: float, mu_h: float) -> float:
    """(1 - K) / (2 mu_h): a hopper is steep if tan beta is below it (6.1 (3))."""
    return (1.0 - k) / (2.0 * mu_h)


def effective_friction(beta: float, k: float, mu_h: float, steep: bool) -> float:
    """mu_heff: mu_h in a steep hopper; (1 - K) / (2 tan beta) in a shallow one (6.3.3),
    which is below mu_h there (the solid does not slide on the whole wall)."""
    return mu_h if steep else (1.0 - k) / (2.0 * math.tan(beta))


def filling_ratio(beta: float, mu: float, b: float = B_FILLING) -> float:
    """F_f = 1 - b / (1 + tan beta / mu) (6.3.2, 6.3.3)."""
    return 1.0 - b / (1.0 + math.tan(beta) / mu)


def discharge_ratio(beta: float, phi_i: float, mu_h: float) -> tuple[float, float, float]:
    """(F_e, epsilon, phi_wh) of a steep hopper in discharge (6.3.3):
    F_e = (1 + sin phi_i cos eps) / (1 - sin phi_i cos(2 beta + eps)),
    eps = phi_wh + arcsin(sin phi_wh / sin phi_i), phi_wh = arctan mu_h [rad]; phi_wh is
    taken at most phi_i (a wall rougher than the solid shears the solid, not the wall)."""
    phi_wh = min(math.atan(mu_h), phi_i)
    eps = phi_wh + math.asin(min(1.0, math.sin(phi_wh) / math.sin(phi_i)))
    s = math.sin(phi_i)
    return (1.0 + s * math.cos(eps)) / (1.0 - s * math.cos(2.0 * beta + eps)), eps, phi_wh


def exponent(shape_s: int, f: float, mu: float, beta: float) -> float:
    """n = S (F mu cot beta + F - 1): the exponent of p_v, from the vertical equilibrium of a
    horizontal slice (docs/loads.md). For a cone (S = 2) it is the code's S (F mu cot beta +
    F) - 2 (6.3); with F = F_f it is the code's S (1 - b) mu cot beta (6.3.2) for both
    shapes. (For a wedge the form S (F mu cot beta + F) - 2 would differ by 1 from both:
    check your copy.)"""
    return shape_s * (f * mu / math.tan(beta) + f - 1.0)


def vertical_stress(x, gamma: float, h_h: float, n: float, p_vft: float):
    """p_v(x) = (gamma h_h / (n - 1)) ((x/h_h) - (x/h_h)^n) + p_vft (x/h_h)^n (6.2), x the
    height above the apex; at n = 1 its limit -gamma x ln(x/h_h) (no division there)."""
    xi = np.asarray(x, dtype=float) / h_h
    with np.errstate(divide="ignore"):
        ln = np.log(xi)
    m = n - 1.0
    # xi - xi^n = -xi expm1((n - 1) ln xi); divided by (n - 1), its limit -xi ln xi at n = 1
    ratio = np.where(abs(m) > 1e-12, -np.expm1(m * ln) / (m if m != 0.0 else 1.0), -ln)
    ratio = np.where(xi > 0.0, ratio, 0.0)
    return gamma * h_h * xi * ratio + p_vft * xi**n


def default_bottom_magnifier(action_class: int) -> float:
    """C_b: 1.3 in action class 1, 1.0 in classes 2 and 3 (6.1.2 (3)); where the solid may
    load the bottom dynamically the code asks 1.6 and 1.2 (give silo.hopper.C_b)."""
    return 1.3 if action_class == 1 else 1.0


def squat_flat_bottom(
    p_vb: float, gamma: float, aspect: float, h_tp: float, h_o: float, d_c: float
) -> dict:
    """Vertical pressure on the flat bottom of an intermediate or squat silo (6.2.3):
    p_vsq = p_vb + Delta p_sq (2 - h_c/d_c) / (2 - h_tp/d_c), Delta p_sq = p_vtp - p_vho,
    p_vtp = gamma h_tp, p_vho = gamma h_o: the pile's excess weight under its apex, in full
    where the wall is as low as the pile and fading to nothing at h_c/d_c = 2, where p_vsq
    meets p_vb."""
    p_vtp, p_vho = gamma * h_tp, gamma * h_o
    dp = p_vtp - p_vho
    w = (2.0 - aspect) / (2.0 - h_tp / d_c)
    return {"p_vtp": p_vtp, "p_vho": p_vho, "Delta_p_sq": dp, "weight": w, "p_vsq": p_vb + dp * w}
