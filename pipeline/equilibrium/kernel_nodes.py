"""The kernel for few realizations: nodes innermost.

:mod:`pipeline.equilibrium.kernel` keeps realizations innermost, (nodes, R) arrays, so
its inner loops are as long as the block: one element for a single realization, where the
loop and call overhead of every row is paid for one cell. This module marches the same
scheme on (R, nodes) arrays, so the O(nodes) loops of a half step (slopes, Jacobian and
CFL, predictor, fluxes, friction, corrector, return map) run over a level's nodes and
vectorize there, and one call per level serves the block's realizations.

Same numbers, bit for bit (``tests/test_layout.py``): every formula is the expression of
rows.py's row functions, compiled with the same flags, and the O(1)-per-level work (wall
states and fluxes, the two cells beside the walls, stores, the load, the field random
numbers) calls the functions of rows.py and kernel.py on the transposed (nodes, R) views of
the same memory: a scalar rewrite of those, or the node loops inlined into the march, would contract
other multiply-adds and change the last bits. The solver picks the layout by ensemble size
(:data:`NODES_UP_TO`; the crossover is in docs/performance-history.md).
"""

from __future__ import annotations

import numba
import numpy as np

from ..streams import (
    centered_uniform,
    philox4x32,
)
from . import fields as fld
from . import pointwise as pw
from .kernel import (
    ONE,
    S_DELTA,
    S_DELTA_FIELD,
    S_PHI,
    S_PHI_FIELD,
    S_RHO,
    S_RHO_FIELD,
    ZERO,
    Context,
    EdgeWork,
    FieldState,
    Streams,
    WallState,
    advance_field,
    field_states,
    load_integral,
    outputs_block,
    store_level,
)
from .noise import fill_uniform_nodes, short_offsets, sin_sincos_offset, sincos_offset_jit
from .rows import (
    Edge,
    Step,
    any_nonzero,
    cap_row,
    capped_root,
    cfl_new,
    edge_row,
    gminmod,
    map_flags,
    minmod,
    wall_flux_row,
)

# Ensembles of at most this many realizations run here: the crossover of the two layouts on
# the work-precision problem (docs/performance-history.md, "Few realizations").
NODES_UP_TO = 20

# the flags of rows.py's row functions, so that every expression contracts alike
_nodes = numba.njit(
    cache=True, nogil=True, error_model="numpy", inline="never", fastmath={"contract"}
)


@_nodes
def _slopes(sc, sb, c, b, m, per, theta):
    """Limited slopes of c and b at the m nodes of a level (rows.slope2_row)."""
    zero = pw.lit(0.0, theta)
    for r in range(c.shape[0]):
        if theta <= zero:
            sc[r, :m] = zero
            sb[r, :m] = zero
            continue
        if theta == 1.0:
            for k in range(1, m - 1):
                sc[r, k] = minmod(c[r, k] - c[r, k - 1], c[r, k + 1] - c[r, k])
                sb[r, k] = minmod(b[r, k] - b[r, k - 1], b[r, k + 1] - b[r, k])
        else:
            for k in range(1, m - 1):
                sc[r, k] = gminmod(c[r, k] - c[r, k - 1], c[r, k + 1] - c[r, k], theta)
                sb[r, k] = gminmod(b[r, k] - b[r, k - 1], b[r, k + 1] - b[r, k], theta)
        if per:
            for k, km, kp in ((0, m - 1, 1), (m - 1, m - 2, 0)):
                if theta == 1.0:
                    sc[r, k] = minmod(c[r, k] - c[r, km], c[r, kp] - c[r, k])
                    sb[r, k] = minmod(b[r, k] - b[r, km], b[r, kp] - b[r, k])
                else:
                    sc[r, k] = gminmod(c[r, k] - c[r, km], c[r, kp] - c[r, k], theta)
                    sb[r, k] = gminmod(b[r, k] - b[r, km], b[r, kp] - b[r, k], theta)
        else:
            sc[r, 0] = sb[r, 0] = sc[r, m - 1] = sb[r, m - 1] = zero


@_nodes
def _slope(out, v, m, per, theta):
    """Limited slope of one quantity (rows.slope_row)."""
    zero = pw.lit(0.0, theta)
    for r in range(v.shape[0]):
        if theta <= zero:
            out[r, :m] = zero
            continue
        if theta == 1.0:
            for k in range(1, m - 1):
                out[r, k] = minmod(v[r, k] - v[r, k - 1], v[r, k + 1] - v[r, k])
        else:
            for k in range(1, m - 1):
                out[r, k] = gminmod(v[r, k] - v[r, k - 1], v[r, k + 1] - v[r, k], theta)
        if per:
            for k, km, kp in ((0, m - 1, 1), (m - 1, m - 2, 0)):
                if theta == 1.0:
                    out[r, k] = minmod(v[r, k] - v[r, km], v[r, kp] - v[r, k])
                else:
                    out[r, k] = gminmod(v[r, k] - v[r, km], v[r, kp] - v[r, k], theta)
        else:
            out[r, 0] = out[r, m - 1] = zero


@_nodes
def _jacobian(ta, tb, c, b, s, q, m, br):
    for r in range(c.shape[0]):
        for k in range(m):
            ta[r, k], tb[r, k] = pw.jacobian_d(c[r, k], b[r, k], s[r, k], q[r, k], br)


@_nodes
def _cfl(cf, ta, tb, m, lam):
    """rows.cfl_row of the m rows, in row order, for realization r. A first pass asks
    whether any row may set a new maximum (none, after the first levels, mostly): it reads
    the maximum it started from, and a row that is not new against that is new against no
    later maximum either, so the sequential pass runs only when needed."""
    lam2 = lam * lam
    for r in range(ta.shape[0]):
        mx = cf[r]
        new = 0
        for k in range(m):
            new += 1 if cfl_new(mx, ta[r, k], tb[r, k], lam, lam2) else 0
        if new == 0:
            continue
        for k in range(m):
            if cfl_new(mx, ta[r, k], tb[r, k], lam, lam2):
                mx = max(mx, lam * pw.max_speed_d(ta[r, k], tb[r, k])) + pw.lit(0.0, lam)
        cf[r] = mx


@_nodes
def _predict_coef(ch, bh, c, b, sc, sb, ta, tb, w, tc, m, step):
    lam, dy = step
    half = pw.lit(0.5, lam)
    for r in range(c.shape[0]):
        for k in range(m):
            y = b[r, k] - half * lam * sc[r, k] + half * dy * w[r, k]
            x = c[r, k] - half * lam * (ta[r, k] * sc[r, k] + tb[r, k] * sb[r, k])
            bh[r, k] = y
            ch[r, k] = pw.clamp_shear(x, y, tc[r, k])


@_nodes
def _flux(fa, c, b, s, q, m, br):
    for r in range(c.shape[0]):
        for k in range(m):
            fa[r, k] = pw.sigma_xx_q(c[r, k], b[r, k], s[r, k], q[r, k], br)


@_nodes
def _predict_cons(ch, bh, c, b, sc, sfa, w, tc, m, lam, dy):
    half = pw.lit(0.5, lam)
    for r in range(c.shape[0]):
        for k in range(m):
            bh[r, k] = b[r, k] - half * lam * sc[r, k] + half * dy * w[r, k]
        for k in range(m):
            ch[r, k] = pw.clamp_shear(c[r, k] - half * lam * sfa[r, k], bh[r, k], tc[r, k])


@_nodes
def _friction(s, tc, q, xi, m, s0, c0, h_scale, sp0, cp0):
    """rows.friction_row of the m rows."""
    one = pw.lit(1.0, s0)
    short = short_offsets(h_scale)
    for r in range(s.shape[0]):
        for k in range(m):
            sk, spk, cpk = sin_sincos_offset(s0, c0, sp0, cp0, h_scale * xi[r, k], short)
            s[r, k] = sk
            one_m = one - sk * sk
            den = one - sk * spk
            inv = one / (one_m * den)
            tc[r, k] = sk * cpk * one_m * inv
            q[r, k] = den * inv


@numba.njit(cache=True, nogil=True, error_model="numpy")
def fill_level(s, w, tc, q, xi, xi_v, w_v, m, level, fst, phys, cor):
    """kernel.fill_level for realizations st.r0, st.r0 + 1, ... (xi_v, w_v: the (nodes, R)
    views of xi, w that the field functions take; fst: kernel.FieldState; phys = (Physics,
    trig, Streams of the block), trig: sin, cos of phi, of g and of phi + g, taken once a
    run; cor: Correlation, or None without correlated fields)."""
    gphi, grho, wrow = fst
    prm, trig, st = phys
    r0, k0, k1 = st
    phi, zphi, zrho = prm.phi, prm.zeta_phi, prm.zeta_rho
    s0, c0, cg, sg, sp0, cp0 = trig
    parity = level % 2
    if zphi > 0.0:
        if cor is not None and cor.phi:
            coef = (cor.phi_x, cor.phi_y, cor.phi_b, cor.phi_c)
            line = advance_field(gphi, wrow, level, r0, S_PHI_FIELD, k0, k1, coef, m, xi_v)
            fld.read(xi_v, gphi, line + parity, m, 1.0, 0.0)
        else:
            fill_uniform_nodes(xi, m, level, r0, S_PHI, k0, k1, 1.0, 0.0)
        _friction(s, tc, q, xi, m, s0, c0, phi * zphi, sp0, cp0)
    elif level == 0:
        t0 = pw.cap_ratio(s0, s0 * cg + c0 * sg, c0 * cg - s0 * sg)
        s[:] = s0
        tc[:] = t0
        q[:] = 1.0 / (1.0 - s0 * s0)
    if zrho > 0.0:
        if cor is not None and cor.rho:
            coef = (cor.rho_x, cor.rho_y, cor.rho_b, cor.rho_c)
            line = advance_field(grho, wrow, level, r0, S_RHO_FIELD, k0, k1, coef, m, w_v)
            fld.read(w_v, grho, line + parity, m, zrho, 1.0)
        else:
            fill_uniform_nodes(w, m, level, r0, S_RHO, k0, k1, zrho, 1.0)
    elif level == 0:
        w[:] = 1.0


@_nodes
def _correct(c2, b2, c, b, s2, q2, tc2, w2, wk, cells, step):
    """The corrector of cells j0 <= j < j1, fed by nodes il = j + off and ir = il + 1
    (rows.corr_c_row or corr_c_coef_row, then corr_b_row); returns the count of
    cells the return map must move or that are not finite. The indices are unsigned: a
    signed index that the compiler cannot prove non-negative (j from a range with a
    run-time start, il = j + off) gets numba's negative-index wraparound, a select that
    turns the loops' contiguous loads and stores into gathers and scatters
    (docs/performance-history.md).

    wk: kernel.EdgeWork (its slopes, predicted state and flux rows); cells = (j0, j1, off);
    step = (shared, br, lam, dy)."""
    sc, sb, ch, bh, fa = wk.sc, wk.sb, wk.ch, wk.bh, wk.fa
    j0, j1, off = cells
    shared, br, lam, dy = step
    one, two = pw.lit(1.0, lam), pw.lit(2.0, lam)
    half, quarter = pw.lit(0.5, lam), pw.lit(0.25, lam)
    flag = 0
    for r in range(c.shape[0]):
        if shared:
            for jj in range(j0, j1):
                j = np.uint64(jj)
                il = np.uint64(jj + off)
                ir = il + np.uint64(1)
                c2[r, j] = half * (
                    (c[r, il] + quarter * sc[r, il]) + (c[r, ir] - quarter * sc[r, ir])
                ) - lam * (fa[r, ir] - fa[r, il])
        else:
            for jj in range(j0, j1):
                j = np.uint64(jj)
                il = np.uint64(jj + off)
                ir = il + np.uint64(1)
                sj2 = s2[r, j] * s2[r, j]
                a = one + sj2
                bhr, bhl = bh[r, ir], bh[r, il]
                root_r = capped_root(ch[r, ir], bhr, sj2, tc2[r, j])
                root_l = capped_root(ch[r, il], bhl, sj2, tc2[r, j])
                diff = (a * (bhr - bhl) + br * two * (root_r - root_l)) * q2[r, j]
                c2[r, j] = (
                    half * ((c[r, il] + quarter * sc[r, il]) + (c[r, ir] - quarter * sc[r, ir]))
                    - lam * diff
                )
        for jj in range(j0, j1):
            j = np.uint64(jj)
            il = np.uint64(jj + off)
            ir = il + np.uint64(1)
            y = (
                half * ((b[r, il] + quarter * sb[r, il]) + (b[r, ir] - quarter * sb[r, ir]))
                - lam * (ch[r, ir] - ch[r, il])
                + dy * w2[r, j]
            )
            b2[r, j] = y
            flag += map_flags(c2[r, j], y, tc2[r, j])
    return flag


@_nodes
def _correct_wrapped(c2, b2, c, b, s2, q2, tc2, w2, wk, cell, step):
    """One periodic cell whose nodes wrap around: _correct's formulas at cell = (j, il, ir)
    (wk and step as _correct's)."""
    sc, sb, ch, bh, fa = wk.sc, wk.sb, wk.ch, wk.bh, wk.fa
    j, il, ir = cell
    shared, br, lam, dy = step
    one, two = pw.lit(1.0, lam), pw.lit(2.0, lam)
    half, quarter = pw.lit(0.5, lam), pw.lit(0.25, lam)
    flag = 0
    for r in range(c.shape[0]):
        if shared:
            c2[r, j] = half * (
                (c[r, il] + quarter * sc[r, il]) + (c[r, ir] - quarter * sc[r, ir])
            ) - lam * (fa[r, ir] - fa[r, il])
        else:
            sj2 = s2[r, j] * s2[r, j]
            a = one + sj2
            bhr, bhl = bh[r, ir], bh[r, il]
            root_r = capped_root(ch[r, ir], bhr, sj2, tc2[r, j])
            root_l = capped_root(ch[r, il], bhl, sj2, tc2[r, j])
            diff = (a * (bhr - bhl) + br * two * (root_r - root_l)) * q2[r, j]
            c2[r, j] = (
                half * ((c[r, il] + quarter * sc[r, il]) + (c[r, ir] - quarter * sc[r, ir]))
                - lam * diff
            )
        y = (
            half * ((b[r, il] + quarter * sb[r, il]) + (b[r, ir] - quarter * sb[r, ir]))
            - lam * (ch[r, ir] - ch[r, il])
            + dy * w2[r, j]
        )
        b2[r, j] = y
        flag += map_flags(c2[r, j], y, tc2[r, j])
    return flag


@_nodes
def cap_apply(c, b, tc, j0, j1, caps, nf):
    """rows.cap_apply of the cells j0 <= j < j1 (integer counts, so that the loop
    vectorizes)."""
    for r in range(c.shape[0]):
        n = 0
        bad = 0
        for jj in range(j0, j1):
            j = np.uint64(jj)  # unsigned: no wraparound select (_correct says why)
            x = c[r, j]
            y = pw.clamp_shear(x, b[r, j], tc[r, j])
            n += 1 if y != x else 0
            bad += 1 if (x - x) + (b[r, j] - b[r, j]) != pw.lit(0.0, x) else 0
            c[r, j] = y
        caps[r] += float(n)
        nf[r] += float(bad)


@numba.njit(cache=True, nogil=True, error_model="numpy")
def _walls(rw, ws, level, s, tc, kr, st, prm, wall, caps_w, cor, trig):
    """kernel.wall_ratios for realizations st.r0, st.r0 + 1, ..., into rw = (left, right)
    rows (ws: the block's kernel.WallState, whose rl, rr are rw's rows); trig = (sin, cos)
    of the nominal delta, taken once a run."""
    xiw, gw, wl = ws.xiw, ws.gw, ws.wl
    r0, k0, k1 = st
    delta, zdel, br = prm.delta, prm.zeta_delta, prm.branch
    sd0, cd0 = trig
    if zdel > 0.0:
        if cor is not None and cor.delta:
            ay = cor.delta_y
            if wl[0] < 0:
                fld.advance_walls(gw, ZERO, r0, S_DELTA_FIELD, k0, k1, 0.0, 1.0, xiw)
                wl[0] = 0
            while wl[0] < level:
                wl[0] += 1
                fld.advance_walls(gw, wl[0], r0, S_DELTA_FIELD, k0, k1, ay[0], ay[1], xiw)
            fld.read_walls(xiw, gw)
        else:
            for r in range(xiw.shape[1]):
                x0, x1, _, _ = philox4x32(0, level, r0 + r, S_DELTA, k0, k1)
                xiw[0, r] = 0.0 + 1.0 * centered_uniform(x0)
                xiw[1, r] = 0.0 + 1.0 * centered_uniform(x1)
    short = short_offsets(delta * zdel)
    for r in range(xiw.shape[1]):
        if zdel > 0.0:
            sdl, cdl = sincos_offset_jit(sd0, cd0, delta * zdel * xiw[0, r], short)
            sdr, cdr = sincos_offset_jit(sd0, cd0, delta * zdel * xiw[1, r], short)
        else:
            sdl, cdl, sdr, cdr = sd0, cd0, sd0, cd0
        a = pw.wall_ratio(s[r, 0], sdl, cdl, wall, br)
        b = pw.wall_ratio(s[r, kr], sdr, cdr, wall, br)
        if a > tc[r, 0]:
            a = tc[r, 0]
            caps_w[r] += 1.0
        if b > tc[r, kr]:
            b = tc[r, kr]
            caps_w[r] += 1.0
        rw[0, r] = a
        rw[1, r] = b


# realizations marched together here: enough to share a level's calls, few enough that
# the block's rows stay in cache
NODE_BLOCK = 32


@numba.njit(cache=True, nogil=True, error_model="numpy")
def march_block(prm, cor, grid, streams, a, e, setup, outputs):
    """kernel.march_block's steps, in its order, on (R, nodes) arrays: the node loops run
    here; the wall cells, stores and load go to rows.py's row functions through the
    transposed (nodes, R) views (the suffix T), which are those functions' layout."""
    out = outputs_block(outputs, a, e)
    nx, n_half, dy, theta, conservative, wall = grid
    init_c, init_b, keep = setup.init_c, setup.init_b, setup.keep
    caps, caps_w, cfl_max, load, wall_shear = (
        out.caps,
        out.caps_w,
        out.cfl_max,
        out.load,
        out.wall_shear,
    )
    r0, k0, k1 = streams.r0 + a, streams.k0, streams.k1
    st = Streams(r0, k0, k1)
    n_real = caps.shape[0]
    br = prm.branch
    zphi = prm.zeta_phi
    per = wall == pw.WALL_PERIODIC
    m_nodes = nx if per else nx + 1
    ft = init_c.dtype  # the compute precision (kernel.march_block says what stays float64)
    one = pw.lit(1.0, dy)
    lam = dy * pw.lit(nx, dy)
    diag = load.shape[0] > 0
    mmax = nx + 1
    shape = (n_real, mmax)

    c = np.zeros(shape, ft)
    b = np.zeros(shape, ft)
    c2 = np.empty(shape, ft)
    b2 = np.empty(shape, ft)
    s = np.empty(shape, ft)
    w = np.empty(shape, ft)
    tc = np.empty(shape, ft)
    q = np.empty(shape, ft)
    s2 = np.empty(shape, ft)
    w2 = np.empty(shape, ft)
    tc2 = np.empty(shape, ft)
    q2 = np.empty(shape, ft)
    sc = np.zeros(shape, ft)
    sb = np.zeros(shape, ft)
    ch = np.empty(shape, ft)
    bh = np.empty(shape, ft)
    fa = np.empty(shape, ft)
    sfa = np.empty(shape, ft)
    ta = np.empty(shape, ft)
    tb = np.empty(shape, ft)
    xi = np.empty(shape, ft)
    cT, bT, c2T, b2T = c.T, b.T, c2.T, b2.T
    sT, wT, tcT, qT = s.T, w.T, tc.T, q.T
    s2T, w2T, tc2T, q2T = s2.T, w2.T, tc2.T, q2.T
    scT, sbT, chT, bhT, faT, xiT = sc.T, sb.T, ch.T, bh.T, fa.T, xi.T
    xiw = np.zeros((2, n_real), ft)
    rw = np.empty((2, n_real), ft)
    rl, rr = rw[0], rw[1]
    fw_a = np.empty((2, n_real), ft)
    fw_c = np.empty((2, n_real), ft)
    nf = np.zeros(n_real)
    gphi, grho = field_states(cor, nx, n_real)
    wrow = np.zeros((5, n_real))
    gw = np.zeros((2, n_real))
    wl = np.full(1, -1, dtype=np.int64)
    phi, g2 = prm.phi, prm.g2
    trig = (np.sin(phi), np.cos(phi), np.cos(g2), np.sin(g2), np.sin(phi + g2), np.cos(phi + g2))
    trig_w = (np.sin(prm.delta), np.cos(prm.delta))
    # bundles of arrays that are never swapped, made once here (kernel.march_block says why)
    ws = WallState(rl, rr, xiw, gw, wl)
    fst = FieldState(gphi, grho, wrow)
    wk = EdgeWork(sc, sb, ch, bh, fa, fw_a, fw_c)
    wkT = EdgeWork(scT, sbT, chT, bhT, faT, fw_a, fw_c)
    phys = (prm, trig, st)
    ctx = Context(prm, cor, grid, st, np.bool_(False))

    for r in range(n_real):
        for k in range(m_nodes):
            c[r, k] = init_c[k]
            b[r, k] = init_b[k]
    fill_level(s2, w2, tc2, q2, xi, xiT, w2T, mmax, ZERO, fst, phys, cor)
    fill_level(s, w, tc, q, xi, xiT, wT, m_nodes, ZERO, fst, phys, cor)
    j_keep = 0
    if keep.shape[0] > 0 and keep[0] == 0:
        store_level(ZERO, ZERO, cT, bT, sT, tcT, qT, wT, out, setup, ws, ctx)
        j_keep = 1
    if diag:
        load_integral(load, ZERO, bT, m_nodes, per, nx)

    on_nodes = np.bool_(True)
    for n in range(n_half):
        m_src = m_nodes if on_nodes else nx
        m_dst = nx if (on_nodes or per) else nx + 1

        _slopes(sc, sb, c, b, m_src, per, theta)
        _jacobian(ta, tb, c, b, s, q, m_src, br)
        if n > 0:
            _cfl(cfl_max, ta, tb, m_src, lam)
        if not conservative:
            _predict_coef(ch, bh, c, b, sc, sb, ta, tb, w, tc, m_src, (lam, dy))
        else:
            _flux(fa, c, b, s, q, m_src, br)
            _slope(sfa, fa, m_src, per, theta)
            _predict_cons(ch, bh, c, b, sc, sfa, w, tc, m_src, lam, dy)
        shared = conservative or zphi == 0.0
        if shared:
            _flux(fa, ch, bh, s, q, m_src, br)

        if not per:
            _walls(rw, ws, n, s, tc, m_src - 1, st, prm, wall, caps_w, cor, trig_w)
            coef = not shared
            wall_flux_row(fw_a, fw_c, ZERO, chT, bhT, sT, qT, ZERO, rl, -one, br, coef)
            wall_flux_row(fw_a, fw_c, ONE, chT, bhT, sT, qT, m_src - 1, rr, one, br, coef)
            if diag:
                for side in range(2):  # a loop: a slice assignment compiles numpy's error path
                    for r in range(n_real):
                        wall_shear[n, side, r] = fw_c[side, r]

        fill_level(s2, w2, tc2, q2, xi, xiT, w2T, m_dst, n + 1, fst, phys, cor)

        # corrector: interior cells (kernel.march_block's il, ir), then the wall cells
        off = 0 if on_nodes else -1
        if per:
            j0 = 0 if on_nodes else 1
            j1 = m_dst - 1 if on_nodes else m_dst
        else:
            j0, j1 = 1, m_dst - 1
        step = (shared, br, lam, dy)
        flag = _correct(c2, b2, c, b, s2, q2, tc2, w2, wk, (j0, j1, off), step)
        if per:
            jw = m_dst - 1 if on_nodes else 0
            il = (jw + off) % m_src
            cell = (jw, il, (il + 1) % m_src)
            flag += _correct_wrapped(c2, b2, c, b, s2, q2, tc2, w2, wk, cell, step)
        # every computed cell through the map: the identity where none is needed, as in
        # rows.cap_apply of a row where some realization needs it (the bounds first: array
        # arguments held across a conditional expression cost a refcount pair)
        ja = 0 if per else 1
        jb = m_dst if per else m_dst - 1
        if flag > 0:
            cap_apply(c2, b2, tc2, ja, jb, caps, nf)
        if not per:
            jr = m_dst - 1
            kl, kwl = (ONE, ZERO) if on_nodes else (ZERO, ZERO)
            kr, kwr = (nx - 1, nx) if on_nodes else (nx - 1, nx - 1)
            lam_e = lam if on_nodes else pw.lit(2.0, lam) * lam
            edge = Step(lam_e, dy, shared, br)
            left = Edge(ZERO, ZERO, kl, kwl, -one, on_nodes)
            edge_row(c2T, b2T, cT, bT, s2T, q2T, tc2T, w2T, wkT, left, edge)
            cap_row(c2T, b2T, tc2T, ZERO, caps, nf)
            right = Edge(ONE, jr, kr, kwr, one, on_nodes)
            edge_row(c2T, b2T, cT, bT, s2T, q2T, tc2T, w2T, wkT, right, edge)
            cap_row(c2T, b2T, tc2T, jr, caps, nf)
        if any_nonzero(nf):
            for j in range(m_dst):
                for r in range(n_real):
                    if not (np.isfinite(c2[r, j]) and np.isfinite(b2[r, j])):
                        return r0 + r, n + 1, j
        c, c2 = c2, c
        b, b2 = b2, b
        s, s2 = s2, s
        w, w2 = w2, w
        tc, tc2 = tc2, tc
        q, q2 = q2, q
        cT, c2T = c2T, cT
        bT, b2T = b2T, bT
        sT, s2T = s2T, sT
        wT, w2T = w2T, wT
        tcT, tc2T = tc2T, tcT
        qT, q2T = q2T, qT
        on_nodes = not on_nodes
        if diag:
            load_integral(load, n + 1, bT, m_dst, per, nx)
        if on_nodes and j_keep < keep.shape[0] and keep[j_keep] == n + 1:
            store_level(j_keep, n + 1, cT, bT, sT, tcT, qT, wT, out, setup, ws, ctx)
            j_keep += 1
    return -1, -1, -1
