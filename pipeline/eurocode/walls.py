"""Pressures on the vertical walls: filling and discharge (EN 1991-4:2006, 5.2 and 5.3).

Symbols: z depth below the equivalent surface [m], gamma unit weight [kN m-3], K lateral
pressure ratio, mu wall friction coefficient, A/U hydraulic radius [m], h_c height of the
vertical wall to the equivalent surface [m], d_c characteristic dimension [m]. Pressures in
kPa, the vertical wall force n_zSk in kN per metre of circumference.

Signs: p_h (normal) presses on the wall, outwards; p_w (frictional traction) drags the wall
downwards; n_zSk is the compressive vertical force in the wall from the friction above z.
"""

from __future__ import annotations

import math

import numpy as np


def janssen_depth(r_h: float, k: float, mu: float) -> float:
    """z_o = (1 / (K mu)) (A/U) [m], the Janssen characteristic depth (5.5)."""
    return r_h / (k * mu)


def slender_filling(z, gamma: float, k: float, mu: float, r_h: float) -> dict:
    """Filling pressures of a slender silo (5.2.1.1): p_hf = p_ho Y_J (5.1), p_wf = mu p_ho
    Y_J (5.2), p_vf = (p_ho / K) Y_J (5.3), p_ho = gamma K z_o (5.4), Y_J = 1 - e^(-z/z_o)
    (5.6), and n_zSk = mu p_ho (z - z_o Y_J) (5.7)."""
    z = np.asarray(z, dtype=float)
    z_o = janssen_depth(r_h, k, mu)
    p_ho = gamma * k * z_o
    y_j = -np.expm1(-z / z_o)
    p_hf = p_ho * y_j
    return {
        "z_o": z_o,
        "p_ho": p_ho,
        "Y": y_j,
        "p_hf": p_hf,
        "p_wf": mu * p_hf,
        "p_vf": p_hf / k,
        "n_zSk_f": mu * p_ho * (z - z_o * y_j),
    }


def pile_depth(shape: str, d_c: float, phi_r_deg: float) -> float:
    """h_o [m]: depth below the equivalent surface of the highest solid-wall contact for a
    symmetrical filling pile at the angle of repose phi_r (5.3.1.1): a cone (circular silo)
    holds a third of its cylinder, h_o = (d_c / 6) tan phi_r; a ridge across d_c
    (rectangular, plane) half of its prism, h_o = (d_c / 4) tan phi_r."""
    t = math.tan(math.radians(phi_r_deg))
    return d_c * t / (6.0 if shape == "circular" else 4.0)


def pile_height(d_c: float, phi_r_deg: float) -> float:
    """h_tp [m]: height of the filling pile, wall contact to apex, (d_c / 2) tan phi_r."""
    return 0.5 * d_c * math.tan(math.radians(phi_r_deg))


def squat_filling(
    z, gamma: float, k: float, mu: float, r_h: float, h_o: float, phi_r_deg: float
) -> dict:
    """Filling pressures of an intermediate or squat silo (5.3.1.1), for z >= h_o:

    p_hf = p_ho Y_R, Y_R = 1 - ((z - h_o) / (z_o - h_o) + 1)^n,
    n = -(1 + tan phi_r)(1 - h_o / z_o), p_wf = mu p_hf, p_vf = gamma z_V,
    z_V = h_o - (z_o - h_o - (z + z_o - 2 h_o)^(n+1) / (z_o - h_o)^n) / (n + 1).

    Above the highest wall contact (z < h_o) the wall carries nothing (p_hf = p_wf = 0) and
    p_vf = gamma z, the geostatic stress, which the code does not give (it meets gamma z_V
    at h_o, where z_V = h_o). The vertical wall force is n_zSk = mu p_ho (z - z_V) =
    (A/U)(gamma z - p_vf), the weight the walls carry (it equals the integral of p_wf,
    since dz_V/dz = 1 - Y_R; tested). Needs z_o > h_o (refused before, by the caller)."""
    z = np.asarray(z, dtype=float)
    z_o = janssen_depth(r_h, k, mu)
    p_ho = gamma * k * z_o
    n = -(1.0 + math.tan(math.radians(phi_r_deg))) * (1.0 - h_o / z_o)
    below = z >= h_o
    zz = np.where(below, z, h_o)
    base = (zz - h_o) / (z_o - h_o) + 1.0
    y_r = np.where(below, 1.0 - base**n, 0.0)
    z_v = h_o - (z_o - h_o - (zz + z_o - 2.0 * h_o) ** (n + 1.0) / (z_o - h_o) ** n) / (n + 1.0)
    p_vf = np.where(below, gamma * z_v, gamma * z)
    p_hf = p_ho * y_r
    return {
        "z_o": z_o,
        "p_ho": p_ho,
        "n": n,
        "Y": y_r,
        "z_V": np.where(below, z_v, z),
        "p_hf": p_hf,
        "p_wf": mu * p_hf,
        "p_vf": p_vf,
        "n_zSk_f": np.where(below, mu * p_ho * (z - z_v), 0.0),
    }


def discharge_factors(
    slenderness: str, action_class: int, aspect: float, e_over_dc: float, c_op: float
) -> tuple[float, float, str, str]:
    """(C_h, C_w, formula, clause) of the discharge pressures p_he = C_h p_hf (5.16),
    p_we = C_w p_wf (5.17).

    Slender silos: C_h = 1.15, C_w = 1.10 in action classes 2 and 3 (5.18, 5.19); in class 1,
    with no patch load, C_h = 1.15 + 1.5 (1 + 0.4 e/d_c) C_op (5.20) and C_w = 1.4 (1 + 0.4
    e/d_c) (5.21), e = max(e_f, e_o) (5.22). Intermediate silos (1 < h_c/d_c < 2): C_h = 1 +
    0.15 C_S, C_w = 1 + 0.1 C_S, C_S = h_c/d_c - 1 (5.3.2.2); squat (h_c/d_c <= 1): 1 and 1.
    The intermediate values meet the slender class 2-3 values at h_c/d_c = 2 and the squat
    ones at 1 (tested)."""
    if slenderness == "slender":
        if action_class == 1:
            f = 1.0 + 0.4 * e_over_dc
            return (
                1.15 + 1.5 * f * c_op,
                1.4 * f,
                "C_h = 1.15 + 1.5 (1 + 0.4 e/d_c) C_op, C_w = 1.4 (1 + 0.4 e/d_c)",
                "5.2.2.1 (5.20), (5.21): action class 1",
            )
        return 1.15, 1.10, "C_h = 1.15, C_w = 1.10", "5.2.2.1 (5.18), (5.19)"
    if slenderness == "intermediate":
        c_s = aspect - 1.0
        return (
            1.0 + 0.15 * c_s,
            1.0 + 0.1 * c_s,
            f"C_S = h_c/d_c - 1 = {c_s:.4g}; C_h = 1 + 0.15 C_S, C_w = 1 + 0.1 C_S",
            "5.3.2.2",
        )
    return 1.0, 1.0, "C_h = C_w = 1 (squat)", "5.3.2.2"
