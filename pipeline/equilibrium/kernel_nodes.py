"""The level functions of the nodes-innermost layout, for few realizations.

Realizations innermost (:mod:`.rows`), a row's loop is as long as the block: one element for
a single realization, where the loop and call overhead of every row is paid for one cell.
The functions here do a whole level's step (slopes, Jacobian and CFL, predictor, fluxes,
friction, corrector, return map) with the nodes innermost, so their loops run over a level's
nodes and vectorize there, and one call per level serves the block's realizations. The march
is :func:`.kernel.march_block` (``lay``: :data:`NODES`); its arrays are indexed [node,
realization] as everywhere, held in Fortran order (a realization's nodes contiguous).

Same numbers, bit for bit (``tests/test_layout.py``): every formula is the expression of
rows.py's row functions, compiled with the same flags, and the O(1)-per-level work (wall
fluxes, the two cells beside the walls, a periodic bin's cell whose nodes wrap around, stores,
the load) and a level's draws (:mod:`.draws`, one description for both layouts) are the
march's own, on the same arrays: a scalar rewrite of those, or the node loops inlined into
the march, would contract other multiply-adds and change the last bits. The solver picks the
layout by ensemble size (:data:`NODES_UP_TO`; the crossover is in
docs/performance-history.md).
"""

from __future__ import annotations

from typing import NamedTuple

import numpy as np

from ..inner import inner
from . import pointwise as pw
from .noise import short_offsets, sin_sincos_offset
from .rows import cfl_new, gminmod, map_flags, minmod

# Ensembles of at most this many realizations run here: the crossover of the two layouts on
# the work-precision problem (docs/performance-history.md, "Few realizations").
NODES_UP_TO = 20

# the flags of rows.py's row functions, so that every expression contracts alike
_nodes = inner(error_model="numpy", fastmath={"contract"})


@_nodes
def slopes(sc, sb, c, b, m, per, theta):
    """Limited slopes of c and b at the m nodes of a level (rows.slope2_row)."""
    zero = pw.lit(0.0, theta)
    for r in range(c.shape[1]):
        if theta <= zero:
            sc[:m, r] = zero
            sb[:m, r] = zero
            continue
        if theta == 1.0:
            for k in range(1, m - 1):
                sc[k, r] = minmod(c[k, r] - c[k - 1, r], c[k + 1, r] - c[k, r])
                sb[k, r] = minmod(b[k, r] - b[k - 1, r], b[k + 1, r] - b[k, r])
        else:
            for k in range(1, m - 1):
                sc[k, r] = gminmod(c[k, r] - c[k - 1, r], c[k + 1, r] - c[k, r], theta)
                sb[k, r] = gminmod(b[k, r] - b[k - 1, r], b[k + 1, r] - b[k, r], theta)
        if per:
            for k, km, kp in ((0, m - 1, 1), (m - 1, m - 2, 0)):
                if theta == 1.0:
                    sc[k, r] = minmod(c[k, r] - c[km, r], c[kp, r] - c[k, r])
                    sb[k, r] = minmod(b[k, r] - b[km, r], b[kp, r] - b[k, r])
                else:
                    sc[k, r] = gminmod(c[k, r] - c[km, r], c[kp, r] - c[k, r], theta)
                    sb[k, r] = gminmod(b[k, r] - b[km, r], b[kp, r] - b[k, r], theta)
        else:
            sc[0, r] = sb[0, r] = sc[m - 1, r] = sb[m - 1, r] = zero


@_nodes
def slope(out, v, m, per, theta):
    """Limited slope of one quantity (rows.slope_row)."""
    zero = pw.lit(0.0, theta)
    for r in range(v.shape[1]):
        if theta <= zero:
            out[:m, r] = zero
            continue
        if theta == 1.0:
            for k in range(1, m - 1):
                out[k, r] = minmod(v[k, r] - v[k - 1, r], v[k + 1, r] - v[k, r])
        else:
            for k in range(1, m - 1):
                out[k, r] = gminmod(v[k, r] - v[k - 1, r], v[k + 1, r] - v[k, r], theta)
        if per:
            for k, km, kp in ((0, m - 1, 1), (m - 1, m - 2, 0)):
                if theta == 1.0:
                    out[k, r] = minmod(v[k, r] - v[km, r], v[kp, r] - v[k, r])
                else:
                    out[k, r] = gminmod(v[k, r] - v[km, r], v[kp, r] - v[k, r], theta)
        else:
            out[0, r] = out[m - 1, r] = zero


@_nodes
def jacobian(ta, tb, c, b, s, q, m, br):
    for r in range(c.shape[1]):
        for k in range(m):
            ta[k, r], tb[k, r] = pw.jacobian_d(c[k, r], b[k, r], s[k, r], q[k, r], br)


@_nodes
def cfl(cf, ta, tb, m, lam):
    """rows.cfl_row of the m rows, in row order, for realization r. A first pass asks
    whether any row may set a new maximum (none, after the first levels, mostly): it reads
    the maximum it started from, and a row that is not new against that is new against no
    later maximum either, so the sequential pass runs only when needed."""
    lam2 = lam * lam
    for r in range(ta.shape[1]):
        mx = cf[r]
        new = 0
        for k in range(m):
            new += 1 if cfl_new(mx, ta[k, r], tb[k, r], lam, lam2) else 0
        if new == 0:
            continue
        for k in range(m):
            if cfl_new(mx, ta[k, r], tb[k, r], lam, lam2):
                mx = max(mx, lam * pw.max_speed_d(ta[k, r], tb[k, r])) + pw.lit(0.0, lam)
        cf[r] = mx


@_nodes
def predict_coef(ch, bh, c, b, sc, sb, ta, tb, w, tc, m, step):
    lam, dy = step
    for r in range(c.shape[1]):
        for k in range(m):
            y = pw.predicted_b(b[k, r], sc[k, r], w[k, r], lam, dy)
            x = pw.predicted(c[k, r], ta[k, r] * sc[k, r] + tb[k, r] * sb[k, r], lam)
            bh[k, r] = y
            ch[k, r] = pw.clamp_shear(x, y, tc[k, r])


@_nodes
def flux(fa, c, b, s, q, m, br):
    for r in range(c.shape[1]):
        for k in range(m):
            fa[k, r] = pw.sigma_xx_q(c[k, r], b[k, r], s[k, r], q[k, r], br)


@_nodes
def predict_cons(ch, bh, c, b, sc, sfa, w, tc, m, lam, dy):
    for r in range(c.shape[1]):
        for k in range(m):
            bh[k, r] = pw.predicted_b(b[k, r], sc[k, r], w[k, r], lam, dy)
        for k in range(m):
            ch[k, r] = pw.clamp_shear(pw.predicted(c[k, r], sfa[k, r], lam), bh[k, r], tc[k, r])


@_nodes
def friction(s, tc, q, xi, m, s0, c0, h_scale, sp0, cp0):
    """rows.friction_row of the m rows."""
    one = pw.lit(1.0, s0)
    short = short_offsets(h_scale)
    for r in range(s.shape[1]):
        for k in range(m):
            sk, spk, cpk = sin_sincos_offset(s0, c0, sp0, cp0, h_scale * xi[k, r], short)
            s[k, r] = sk
            one_m = one - sk * sk
            den = one - sk * spk
            inv = one / (one_m * den)
            tc[k, r] = sk * cpk * one_m * inv
            q[k, r] = den * inv


@_nodes
def correct(c2, b2, c, b, s2, q2, tc2, w2, wk, cells, step):
    """The corrector of cells j0 <= j < j1, fed by nodes il = j + off and ir = il + 1
    (rows.corr_c_row or corr_c_coef_row, then corr_b_row); returns the count of
    cells the return map must move or that are not finite. The indices are unsigned: a
    signed index that the compiler cannot prove non-negative (j from a range with a
    run-time start, il = j + off) gets numba's negative-index wraparound, a select that
    turns the loops' contiguous loads and stores into gathers and scatters
    (docs/performance-history.md).

    wk: kernel.EdgeWork (its slopes, predicted state and flux rows); cells = (j0, j1, off);
    step: rows.Step."""
    sc, sb, ch, bh, fa = wk.sc, wk.sb, wk.ch, wk.bh, wk.fa
    j0, j1, off = cells
    shared, br, lam, dy = step.shared, step.br, step.lam, step.dy
    flag = 0
    for r in range(c.shape[1]):
        if shared:
            for jj in range(j0, j1):
                j = np.uint64(jj)
                il = np.uint64(jj + off)
                ir = il + np.uint64(1)
                f_l, f_r = fa[il, r], fa[ir, r]
                c2[j, r] = pw.corrected(c[il, r], sc[il, r], c[ir, r], sc[ir, r], f_l, f_r, lam)
        else:
            for jj in range(j0, j1):
                j = np.uint64(jj)
                il = np.uint64(jj + off)
                ir = il + np.uint64(1)
                sj2 = s2[j, r] * s2[j, r]
                jump = pw.coupled_flux_jump(ch[il, r], bh[il, r], ch[ir, r], bh[ir, r], sj2,
                                            tc2[j, r], q2[j, r], br)  # fmt: skip
                c2[j, r] = pw.staggered(c[il, r], sc[il, r], c[ir, r], sc[ir, r]) - lam * jump
        for jj in range(j0, j1):
            j = np.uint64(jj)
            il = np.uint64(jj + off)
            ir = il + np.uint64(1)
            f_l, f_r, w_j = ch[il, r], ch[ir, r], w2[j, r]
            y = pw.corrected(b[il, r], sb[il, r], b[ir, r], sb[ir, r], f_l, f_r, lam) + dy * w_j
            b2[j, r] = y
            flag += map_flags(c2[j, r], y, tc2[j, r])
    return flag


@_nodes
def cap_apply(c, b, tc, j0, j1, caps, nf):
    """rows.cap_apply of the cells j0 <= j < j1 (integer counts, so that the loop
    vectorizes)."""
    for r in range(c.shape[1]):
        n = 0
        bad = 0
        for jj in range(j0, j1):
            j = np.uint64(jj)  # unsigned: no wraparound select (correct says why)
            x = c[j, r]
            y = pw.clamp_shear(x, b[j, r], tc[j, r])
            n += 1 if y != x else 0
            bad += 1 if (x - x) + (b[j, r] - b[j, r]) != pw.lit(0.0, x) else 0
            c[j, r] = y
        caps[r] += float(n)
        nf[r] += float(bad)


# the round bin's level functions: compiled without contraction, like rows_round.py's rows
# (its mirror symmetry, c = 0 on the axis, holds bit for bit only so)
_nodes_exact = inner(error_model="numpy")


class Cells(NamedTuple):
    """The interior cells j0 <= j < j1 of a level, fed by nodes il = j + off, ir = il + 1,
    and the parity of the level they are fed from (0 nodes, 1 cells)."""

    j0: int
    j1: int
    off: int
    par: int


@_nodes_exact
def predict_coef_round(wk, c, b, s, w, tc, ta, tb, pred, par, m, step):
    """rows_round.pred_coef_round_row of the m rows of a level (pred: kernel.Round.pred,
    par: the level's parity; step = (lam, dy, br))."""
    sc, sb, ch, bh = wk.sc, wk.sb, wk.ch, wk.bh
    lam, dy, br = step
    for r in range(c.shape[1]):
        for k in range(m):
            ck, bk = c[k, r], b[k, r]
            a = ta[k, r] * ck + tb[k, r] * bk
            fx = ta[k, r] * sc[k, r] + tb[k, r] * sb[k, r]
            x, y = pw.predicted_round(ck, bk, s[k, r], a, sc[k, r], fx, w[k, r], pred[par, 0, k],
                                      pred[par, 1, k], lam, dy, br)  # fmt: skip
            bh[k, r] = y
            ch[k, r] = pw.clamp_shear(x, y, tc[k, r])


@_nodes_exact
def predict_cons_round(wk, c, b, s, w, tc, sfa, pred, par, m, step):
    """rows_round.pred_cons_round_row of the m rows of a level (as predict_coef_round)."""
    sc, ch, bh, fa = wk.sc, wk.ch, wk.bh, wk.fa
    lam, dy, br = step
    for r in range(c.shape[1]):
        for k in range(m):
            inv_x, axis = pred[par, 0, k], pred[par, 1, k]
            x, y = pw.predicted_round(c[k, r], b[k, r], s[k, r], fa[k, r], sc[k, r], sfa[k, r],
                                      w[k, r], inv_x, axis, lam, dy, br)  # fmt: skip
            bh[k, r] = y
            ch[k, r] = pw.clamp_shear(x, y, tc[k, r])


@_nodes_exact
def correct_c_round(c2, c, s, s2, q2, tc2, wk, cells, step, corr):
    """The sigma_xy part of rows_round.corr_round_row for the interior cells ``cells``
    (corr: kernel.Round.corr; indices unsigned, as correct's)."""
    sc, ch, bh, fa = wk.sc, wk.ch, wk.bh, wk.fa
    shared, br, lam = step.shared, step.br, step.lam
    half, one = pw.lit(0.5, lam), pw.lit(1.0, lam)
    p = cells.par
    for r in range(c.shape[1]):
        for jj in range(cells.j0, cells.j1):
            j = np.uint64(jj)
            il = np.uint64(jj + cells.off)
            ir = il + np.uint64(1)
            a_l, a_r = (corr[p, 0, j], corr[p, 1, j]), (corr[p, 2, j], corr[p, 3, j])
            rho, el, er = (corr[p, 4, j], corr[p, 5, j]), corr[p, 6, j], corr[p, 7, j]
            if shared:
                fl, fr = fa[il, r], fa[ir, r]
                tl = half * (fl + bh[il, r]) * (one + br * s[il, r])
                tr = half * (fr + bh[ir, r]) * (one + br * s[ir, r])
            else:
                sj, qj, tj = s2[j, r], q2[j, r], tc2[j, r]
                bhl, bhr = bh[il, r], bh[ir, r]
                fl = pw.sigma_xx_q(pw.clamp_shear(ch[il, r], bhl, tj), bhl, sj, qj, br)
                fr = pw.sigma_xx_q(pw.clamp_shear(ch[ir, r], bhr, tj), bhr, sj, qj, br)
                law = one + br * sj
                tl, tr = half * (fl + bhl) * law, half * (fr + bhr) * law
            cc = pw.corrected_round(c[il, r], sc[il, r], c[ir, r], sc[ir, r], fl, fr, a_l, a_r,
                                    rho, lam)  # fmt: skip
            c2[j, r] = cc + lam * (el * tl + er * tr)


@_nodes_exact
def correct_b_round(b2, b, c2, tc2, w2, wk, cells, step, corr):
    """The sigma_yy part of rows_round.corr_round_row for ``cells``, after correct_c_round;
    returns the count of cells the return map must move or that are not finite."""
    sb, ch = wk.sb, wk.ch
    lam, dy = step.lam, step.dy
    p = cells.par
    flag = 0
    for r in range(b.shape[1]):
        for jj in range(cells.j0, cells.j1):
            j = np.uint64(jj)
            il = np.uint64(jj + cells.off)
            ir = il + np.uint64(1)
            a_l, a_r = (corr[p, 0, j], corr[p, 1, j]), (corr[p, 2, j], corr[p, 3, j])
            rho = (corr[p, 4, j], corr[p, 5, j])
            y = pw.corrected_round(b[il, r], sb[il, r], b[ir, r], sb[ir, r], ch[il, r], ch[ir, r],
                                   a_l, a_r, rho, lam) + dy * w2[j, r]  # fmt: skip
            b2[j, r] = y
            flag += map_flags(c2[j, r], y, tc2[j, r])
    return flag


class NodesLayout(NamedTuple):
    """The nodes-innermost layout, as the march's ``lay`` (kernel.march_block)."""

    block: int  # realizations marched together: enough to share a level's calls, few
    # enough that the block's rows stay in cache


NODES = NodesLayout(32)
NODE_BLOCK = NODES.block
