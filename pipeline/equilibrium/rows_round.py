"""The row functions of the round (axisymmetric) bin, realizations innermost.

Where the round bin's half step differs from the plane one (read :mod:`.geometry` for the
equations and the cells, :mod:`.reference_round` for the scheme): the predictor with the
geometric source g, the corrector with the r-weighted parts, edge radii and hoop source of
:func:`.geometry.kernel_coefficients` (a :class:`CellCoefs` per cell), and the r-weighted
load. Every other step is a plane row (:mod:`.rows`); :mod:`.kernel` marches both.

Compiled without FMA contraction: the corrector mixes a cell's left and right neighbours,
and a fused a b - c d is not the negative of the fused c d - a b, so contraction would break
the scheme's exact mirror symmetry (c = 0 on the axis bit for bit).
"""

from __future__ import annotations

from typing import NamedTuple

from ..inner import inner
from . import pointwise as pw
from .rows import map_flags


class CellCoefs(NamedTuple):
    """One cell of the corrector: the destination row j and its source rows il, ir, and its
    coefficients (geometry.kernel_coefficients): parts of the left and right source rows
    (alpha value, beta slope), edge radii rho and hoop weights eta."""

    j: int
    il: int
    ir: int
    alpha_l: float
    beta_l: float
    alpha_r: float
    beta_r: float
    rho_l: float
    rho_r: float
    eta_l: float
    eta_r: float


class RoundEdge(NamedTuple):
    """Where the corrector of a wall cell reads (edge_round_row): parts from rows kl, kr (a
    missing part has alpha = beta = 0), the wall state iw made at the wall point kw at the
    outer edge, the predicted row ke at the inner one."""

    iw: int
    j: int
    kl: int
    kr: int
    ke: int
    kw: int
    wall_left: bool


_exact = inner(error_model="numpy")


@inner(error_model="numpy")
def cell_coefs(corr, par, j, il, ir):
    """The CellCoefs of cell j (from rows il, ir) of a level of parity par (0 nodes, 1
    cells)."""
    return CellCoefs(
        j, il, ir, corr[par, 0, j], corr[par, 1, j], corr[par, 2, j], corr[par, 3, j],
        corr[par, 4, j], corr[par, 5, j], corr[par, 6, j], corr[par, 7, j],
    )  # fmt: skip


@_exact
def pred_coef_round_row(wk, c, b, s, w, tc, ac, ab, k, step, gk):
    """rows.pred_coef_row with the geometric source g = ((a - s_tt)/x, c/x) of row k;
    step = (lam, dy, br), gk = (1/x, the factor of c' on the axis). a is homogeneous of
    degree one in (c, b), so a = a_c c + a_b b (Euler): the Jacobian the predictor has
    already gives it without a square root. wk: kernel.EdgeWork (its slopes and predicted
    rows)."""
    sc, sb, ch, bh = wk.sc, wk.sb, wk.ch, wk.bh
    lam, dy, br = step
    inv_x, axis = gk
    for r in range(ch.shape[1]):
        ck, bk = c[k, r], b[k, r]
        a = ac[r] * ck + ab[r] * bk
        fx = ac[r] * sc[k, r] + ab[r] * sb[k, r]
        x, y = pw.predicted_round(ck, bk, s[k, r], a, sc[k, r], fx, w[k, r], inv_x, axis, lam,
                                  dy, br)  # fmt: skip
        bh[k, r] = y
        ch[k, r] = pw.clamp_shear(x, y, tc[k, r])


@_exact
def pred_cons_round_row(wk, c, b, s, w, tc, sfa, k, step, gk):
    """The conservative coupling's predictor (rows.bh_row, ch_row) with g of row k, its a =
    fa[k] the source state's flux (wk.fa); wk, step and gk as pred_coef_round_row's."""
    sc, ch, bh, fa = wk.sc, wk.ch, wk.bh, wk.fa
    lam, dy, br = step
    inv_x, axis = gk
    for r in range(ch.shape[1]):
        x, y = pw.predicted_round(c[k, r], b[k, r], s[k, r], fa[k, r], sc[k, r], sfa[k, r],
                                  w[k, r], inv_x, axis, lam, dy, br)  # fmt: skip
        bh[k, r] = y
        ch[k, r] = pw.clamp_shear(x, y, tc[k, r])


@_exact
def corr_round_row(c2, b2, c, b, s, s2, q2, tc2, w2, wk, cf, step):
    """The corrector of interior cell cf.j from source rows cf.il, cf.ir with the
    coefficients cf (CellCoefs); step: rows.Step (shared: the fluxes are wk.fa, the
    source laws; else each is taken with row j's law and capped cone). Returns the count of
    cells the return map must move or that are not finite (rows.corr_b_row's). c, b, s are
    the source level's; s2, q2, tc2, w2 the destination's."""
    sc, sb, ch, bh, fa = wk.sc, wk.sb, wk.ch, wk.bh, wk.fa
    j, il, ir = cf.j, cf.il, cf.ir
    a_l, a_r, rho = (cf.alpha_l, cf.beta_l), (cf.alpha_r, cf.beta_r), (cf.rho_l, cf.rho_r)
    el, er = cf.eta_l, cf.eta_r
    shared, br, lam, dy = step.shared, step.br, step.lam, step.dy
    half, one = pw.lit(0.5, lam), pw.lit(1.0, lam)
    if shared:
        for r in range(c2.shape[1]):
            fl, fr = fa[il, r], fa[ir, r]
            tl = half * (fl + bh[il, r]) * (one + br * s[il, r])
            tr = half * (fr + bh[ir, r]) * (one + br * s[ir, r])
            cc = pw.corrected_round(c[il, r], sc[il, r], c[ir, r], sc[ir, r], fl, fr, a_l, a_r,
                                    rho, lam)  # fmt: skip
            c2[j, r] = cc + lam * (el * tl + er * tr)
    else:
        for r in range(c2.shape[1]):
            sj, qj, tj = s2[j, r], q2[j, r], tc2[j, r]
            bhl, bhr = bh[il, r], bh[ir, r]
            fl = pw.sigma_xx_q(pw.clamp_shear(ch[il, r], bhl, tj), bhl, sj, qj, br)
            fr = pw.sigma_xx_q(pw.clamp_shear(ch[ir, r], bhr, tj), bhr, sj, qj, br)
            law = one + br * sj
            cc = pw.corrected_round(c[il, r], sc[il, r], c[ir, r], sc[ir, r], fl, fr, a_l, a_r,
                                    rho, lam)  # fmt: skip
            c2[j, r] = cc + lam * (el * (half * (fl + bhl) * law) + er * (half * (fr + bhr) * law))
    flag = 0
    for r in range(c2.shape[1]):
        y = pw.corrected_round(b[il, r], sb[il, r], b[ir, r], sb[ir, r], ch[il, r], ch[ir, r],
                               a_l, a_r, rho, lam) + dy * w2[j, r]  # fmt: skip
        b2[j, r] = y
        flag += map_flags(c2[j, r], y, tc2[j, r])
    return flag


@_exact
def edge_c_round_row(c2, c, s, q, s2, q2, tc2, wk, at, cf, step):
    """The sigma_xy corrector of the cell at.j beside a wall (at: RoundEdge; wk.fw_a holds
    the wall state's sigma_yy, wk.fw_c its sigma_xy); c, s, q of the source level, s2, q2,
    tc2 of the destination, cf and step as corr_round_row's."""
    sc, ch, bh, fa, fw_a, fw_c = wk.sc, wk.ch, wk.bh, wk.fa, wk.fw_a, wk.fw_c
    iw, j, kl, kr, ke, kw = at.iw, at.j, at.kl, at.kr, at.ke, at.kw
    a_l, a_r, rho = (cf.alpha_l, cf.beta_l), (cf.alpha_r, cf.beta_r), (cf.rho_l, cf.rho_r)
    el, er = cf.eta_l, cf.eta_r
    shared, br, lam = step.shared, step.br, step.lam
    half, one = pw.lit(0.5, lam), pw.lit(1.0, lam)
    for r in range(c2.shape[1]):
        cw, bw, ci, bi = fw_c[iw, r], fw_a[iw, r], ch[ke, r], bh[ke, r]
        if shared:
            fi = fa[ke, r]
            ti = half * (fi + bi) * (one + br * s[ke, r])
            fw = pw.sigma_xx_q(cw, bw, s[kw, r], q[kw, r], br)
            tw = half * (fw + bw) * (one + br * s[kw, r])
        else:
            sj, qj, tj = s2[j, r], q2[j, r], tc2[j, r]
            law = one + br * sj
            fi = pw.sigma_xx_q(pw.clamp_shear(ci, bi, tj), bi, sj, qj, br)
            fw = pw.sigma_xx_q(pw.clamp_shear(cw, bw, tj), bw, sj, qj, br)
            ti = half * (fi + bi) * law
            tw = half * (fw + bw) * law
        if at.wall_left:
            f_l, t_l, f_r, t_r = fw, tw, fi, ti
        else:
            f_l, t_l, f_r, t_r = fi, ti, fw, tw
        cc = pw.corrected_round(c[kl, r], sc[kl, r], c[kr, r], sc[kr, r], f_l, f_r, a_l, a_r,
                                rho, lam)  # fmt: skip
        c2[j, r] = cc + lam * (el * t_l + er * t_r)


@_exact
def edge_b_round_row(b2, b, w2, wk, at, cf, step):
    """The sigma_yy corrector of the cell at.j beside a wall (edge_c_round_row's)."""
    sb, ch, fw_c = wk.sb, wk.ch, wk.fw_c
    iw, j, kl, kr, ke = at.iw, at.j, at.kl, at.kr, at.ke
    a_l, a_r, rho = (cf.alpha_l, cf.beta_l), (cf.alpha_r, cf.beta_r), (cf.rho_l, cf.rho_r)
    lam, dy = step.lam, step.dy
    for r in range(b2.shape[1]):
        cw, ci = fw_c[iw, r], ch[ke, r]
        if at.wall_left:
            k_l, k_r = cw, ci
        else:
            k_l, k_r = ci, cw
        bb = pw.corrected_round(b[kl, r], sb[kl, r], b[kr, r], sb[kr, r], k_l, k_r, a_l, a_r,
                                rho, lam)  # fmt: skip
        b2[j, r] = bb + dy * w2[j, r]


@_exact
def mirror_rows(v, m):
    """Rows m - 1 - k := rows k (k < m / 2): a line of rings."""
    for k in range(m // 2):
        for r in range(v.shape[1]):
            v[m - 1 - k, r] = v[k, r]


@inner(error_model="numpy")
def mirror_line(s, w, tc, q, m, prm):
    """A level's random cell rows (sin phi, density factor, cap ratio, 1/(1 - s^2)) drawn on
    the left half and the axis, mirrored onto the right half; a line of no random effect is
    filled whole and left alone."""
    if prm.zeta_phi > 0.0 or prm.zeta_rho > 0.0:
        mirror_rows(s, m)
        mirror_rows(w, m)
        mirror_rows(tc, m)
        mirror_rows(q, m)


@inner(error_model="numpy")
def load_round(load, lev, b, wts, par, m):
    """The r-weighted content int |x| sigma_yy dx of level lev (par: 0 nodes, 1 cells)."""
    for r in range(load.shape[1]):
        tot = 0.0
        for k in range(m):
            tot += wts[par, k] * b[k, r]
        load[lev, r] = tot
