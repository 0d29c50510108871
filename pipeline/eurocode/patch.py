"""Patch loads on the vertical walls (EN 1991-4:2006, 5.2.1.2-5.2.2.4 and 5.3.2.3).

A patch load is a local horizontal pressure p_p = C_p p_h that represents the unsymmetrical
pressures of real fillings and flows; it acts outwards. In a circular silo it acts over a
band of height s = pi d_c / 16 (5.11): on a thick wall on two opposite squares of side s,
on a thin wall (d_c / t > 200) around the whole circumference as p_p cos(theta) (5.12), with
the horizontal force F_p = (pi / 2) s d_c p_p (5.13). Eccentricities: E = 2 e / d_c with
e = e_f for filling (5.10) and e = max(e_f, e_o) for discharge.
"""

from __future__ import annotations

import math

THIN_WALL_DC_OVER_T = 200.0  # 1.5: a thin-walled circular silo has d_c / t > 200


def filling_factor(c_op: float, aspect: float, e_f_ratio: float) -> float:
    """C_pf = 0.21 C_op (1 + 2 E^2)(1 - e^(-1.5 (h_c/d_c - 1))), E = 2 e_f / d_c, at least 0
    (5.9): nothing at h_c/d_c <= 1."""
    return max(
        0.0,
        0.21 * c_op * (1.0 + 2.0 * e_f_ratio**2) * -math.expm1(-1.5 * (aspect - 1.0)),
    )


def discharge_factor(c_op: float, aspect: float, e_ratio: float) -> tuple[float, str, str]:
    """(C_pe, formula, clause): 0.42 C_op (1 + 2 E^2)(1 - e^(-1.5 (h_c/d_c - 1))) above
    h_c/d_c = 1.2 (5.2.2.2, 5.3.2.3); the low-aspect form 0.272 C_op (h_c/d_c - 1 + E) at or
    below 1.2 (5.3.2.3); at least 0. The two do not meet at 1.2 (0.109 against 0.054 C_op
    at E = 0): a step of the code as recalled, said in docs/loads.md."""
    if aspect > 1.2:
        v = 0.42 * c_op * (1.0 + 2.0 * e_ratio**2) * -math.expm1(-1.5 * (aspect - 1.0))
        f, c = "0.42 C_op (1 + 2E^2)(1 - e^(-1.5 (h_c/d_c - 1)))", "5.2.2.2 (5.24)"
    else:
        v = 0.272 * c_op * (aspect - 1.0 + e_ratio)
        f, c = "0.272 C_op (h_c/d_c - 1 + E)", "5.3.2.3 (h_c/d_c <= 1.2)"
    return max(0.0, v), f, c


def band_height(d_c: float) -> float:
    """s = pi d_c / 16 [m], the height of the patch (5.11)."""
    return math.pi * d_c / 16.0


def thin_wall_force(s: float, d_c: float, p_p: float) -> float:
    """F_p = (pi / 2) s d_c p_p [kN], the resultant horizontal force of the cos(theta) patch
    on a thin-walled circular silo (5.13)."""
    return 0.5 * math.pi * s * d_c * p_p


def thick_wall_force(s: float, p_p: float) -> float:
    """s^2 p_p [kN]: the force on each of the two opposite s x s squares of a thick wall."""
    return s * s * p_p


def patch_depth(z_o: float, h_c: float) -> float:
    """z_p = min(z_o, h_c / 2) [m]: where the simplified method places the patch of a thin
    wall (5.2.1.3 (3), action class 2)."""
    return min(z_o, 0.5 * h_c)


def uniform_increase_factor(r: float, t: float) -> float:
    """zeta = 1 + 0.01 r / t, of the uniform increase p_h,u = p_h (1 + zeta C_p) that may
    replace the patch load in action class 2 (5.2.1.4 as recalled: check it against your
    copy of the code before use)."""
    return 1.0 + 0.01 * r / t
