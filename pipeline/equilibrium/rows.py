"""The row functions of the realizations-innermost layout: one row (a node or cell of a
level), every realization of a block.

Each loop runs over the realization axis, contiguous, so that it vectorizes. These are the
pointwise steps of the staggered scheme of :mod:`.reference` (slopes, Jacobian and realized
CFL, predictor, fluxes, corrector, wall fluxes, return map); :mod:`.kernel` marches them.
Thin by design: no validation, no allocation.
"""

from __future__ import annotations

from typing import NamedTuple

import numba
from numba.extending import overload, register_jitable

from .. import typed  # noqa: F401  (numba typing of lit, tiny)
from ..inner import inner
from . import pointwise as pw
from .noise import short_offsets, sin_sincos_offset

_jit = numba.njit(inline="always", cache=True, nogil=True, error_model="numpy")

# The pointwise formulas (pointwise.py) compiled into the kernel and inlined. fmin/fmax
# become the builtin min/max: one vector instruction each where np.minimum/np.maximum
# would add NaN selects (the kernel detects non-finite states itself).
for _f in (
    pw.clamp_shear,
    pw.cone_root,
    pw.corrected,
    pw.corrected_round,
    pw.coupled_flux_jump,
    pw.predicted,
    pw.predicted_b,
    pw.predicted_round,
    pw.staggered,
    pw.sigma_xx_q,
    pw.jacobian_d,
    pw.max_speed_d,
    pw.wall_ratio,
    pw.wall_state,
    pw.cap_ratio,
):
    register_jitable(_f)


class Step(NamedTuple):
    """The scalars of a corrector: lam = dy/dx (of a wall cell's half width, beside a wall
    on the cells), the depth step, whether the fluxes are shared (the source's laws) and the
    branch."""

    lam: float
    dy: float
    shared: bool
    br: float


class Edge(NamedTuple):
    """Where the corrector of a wall cell reads (edge_row)."""

    iw: int  # row of the wall state in fw_a, fw_c: 0 left, 1 right
    j: int  # the destination cell
    k: int  # the interior node whose reconstruction enters
    kw: int  # the wall node
    side: float  # -1 left, +1 right
    half: bool  # the wall node's own half cell enters (destination on the nodes)


@overload(pw.fmin, inline="always")
def _ov_fmin(a, b):
    return lambda a, b: min(a, b)


@overload(pw.fmax, inline="always")
def _ov_fmax(a, b):
    return lambda a, b: max(a, b)


# contract: fused multiply-adds (rounding differs from the reference at the 1e-16 level only).
# Row functions take the 2-D arrays and row indices, not views: a view made inside
# march_block costs an atomic incref/decref pair that LLVM does not prune there
# (docs/equilibrium.md). Their loops are short on purpose: a loop that mixes a square
# root or division with much other work can run slower than two loops.
_row = inner(error_model="numpy", fastmath={"contract"})


@_row
def friction_row(s, tc, q, xi, k, s0, c0, h_scale, sp0, cp0):
    """sin(phi), cap ratio and 1/(1 - sin^2 phi) of phi (1 + zeta xi), for row k.

    The cap ratio sin(phi) cos(phi + g) / (1 - sin(phi) sin(phi + g)) (g = branch 2 gamma)
    takes sin and cos of phi + g by the same offset from (sp0, cp0) = sin, cos (phi_0 + g)
    as sin(phi) from (s0, c0): cos(phi) itself is never needed (fewer multiplies than
    forming phi + g from sin, cos phi)."""
    short = short_offsets(h_scale)
    one = pw.lit(1.0, s0)
    for r in range(s.shape[1]):
        sk, spk, cpk = sin_sincos_offset(s0, c0, sp0, cp0, h_scale * xi[k, r], short)
        s[k, r] = sk
        one_m = one - sk * sk
        den = one - sk * spk
        inv = one / (one_m * den)  # one division for both quotients
        tc[k, r] = sk * cpk * one_m * inv
        q[k, r] = den * inv


@_row
def wall_flux_row(fa, fc, iw, c, b, s, q, k, r_w, side, br, coef):
    """The wall state made from row k (pointwise.wall_state) into row iw: its sigma_xy into
    fc, and into fa its flux sigma_xx at the source's law, or with the coefficient coupling
    (``coef``) its sigma_yy, from which edge_row takes sigma_xx with the law and capped
    cone of the cell the flux enters, like every other flux of that update (a wall flux at
    the source's sin(phi) broke delta = 0 hydrostatics). Done there, where that cell's
    coefficients are loaded anyway, rather than in a pass of its own after the level's
    fields (slower: docs/equilibrium.md)."""
    for r in range(fa.shape[1]):
        cw, bw = pw.wall_state(c[k, r], b[k, r], s[k, r], q[k, r], r_w[r], side, br)
        fa[iw, r] = bw if coef else pw.sigma_xx_q(cw, bw, s[k, r], q[k, r], br)
        fc[iw, r] = cw


@_jit
def minmod(dm, dp):
    zero = pw.lit(0.0, dm)
    return max(min(dm, dp), zero) + min(max(dm, dp), zero)


@_jit
def gminmod(dm, dp, theta):
    a, b, c = theta * dm, pw.lit(0.5, dm) * (dm + dp), theta * dp
    zero = pw.lit(0.0, dm)
    return max(min(a, b, c), zero) + min(max(a, b, c), zero)


@_row
def slope_row(out, v, k, km, kp, theta):
    """Row k of minmod(theta d-, (d- + d+)/2, theta d+), branch-free. For theta = 1 (the
    minmod limiter) the mean lies between d- and d+ (rounding is monotone), so the
    two-argument form gives the same numbers with a third of the work."""
    if theta == 1.0:
        for r in range(out.shape[1]):
            out[k, r] = minmod(v[k, r] - v[km, r], v[kp, r] - v[k, r])
        return
    for r in range(out.shape[1]):
        out[k, r] = gminmod(v[k, r] - v[km, r], v[kp, r] - v[k, r], theta)


@_row
def slope2_row(oc, ob, c, b, k, km, kp, theta):
    """slope_row of both stresses in one pass. Its loops are written here rather than as
    two slope_row calls: arrays passed on to another function get an atomic incref/decref
    pair each on every call, which a run of few realizations feels (docs/equilibrium.md)."""
    if theta == 1.0:
        for r in range(oc.shape[1]):
            oc[k, r] = minmod(c[k, r] - c[km, r], c[kp, r] - c[k, r])
            ob[k, r] = minmod(b[k, r] - b[km, r], b[kp, r] - b[k, r])
        return
    for r in range(oc.shape[1]):
        oc[k, r] = gminmod(c[k, r] - c[km, r], c[kp, r] - c[k, r], theta)
        ob[k, r] = gminmod(b[k, r] - b[km, r], b[kp, r] - b[k, r], theta)


@_row
def jac_row(ac, ab, c, b, s, q, k, br):
    """_jac_d of row k into 1-D rows (the predictor uses them at once). A stress-free node
    only occurs at y = 0, where all slopes vanish and the realized CFL is not taken."""
    for r in range(ac.shape[0]):
        ac[r], ab[r] = pw.jacobian_d(c[k, r], b[k, r], s[k, r], q[k, r], br)


@_jit
def cfl_new(m, ac, ab, lam, lam2):
    """Whether lam rho may exceed m, rho = (|a_c| + sqrt(a_c^2 + 4 a_b)) / 2: rho is the
    larger root of rho^2 - |a_c| rho - a_b, so m >= lam rho exactly when m (m - lam |a_c|)
    - lam^2 a_b >= 0 and m >= lam |a_c| / 2 (m is past the vertex). No square root."""
    return (m * (m - lam * abs(ac)) - lam2 * ab < pw.lit(0.0, m)) | (
        pw.lit(2.0, m) * m < lam * abs(ac)
    )


@_row
def cfl_row(cf, ac, ab, lam):
    """cf[r] = max(cf[r], lam rho) with rho the row's largest characteristic speed, for
    the realizations where cfl_new says it may be larger: the square roots are taken only
    for a row where some realization sets a new maximum, which after the first levels is
    rare (a record of a stationary sequence). Each column's value depends on its own rows
    only, so that the node-innermost layout (kernel_nodes.py) gives the same."""
    lam2 = lam * lam
    new = 0  # an integer count: a float sum would not vectorize (no reassociation)
    for r in range(cf.shape[0]):
        new += 1 if cfl_new(cf[r], ac[r], ab[r], lam, lam2) else 0
    if new == 0:
        return
    for r in range(cf.shape[0]):
        m = cf[r]
        v = max(m, lam * pw.max_speed_d(ac[r], ab[r]))
        # "+ 0.0" makes the stored value a new one, so the store is unconditional: LLVM
        # turns a conditional store into a masked store, which some CPUs microcode
        cf[r] = (v if cfl_new(m, ac[r], ab[r], lam, lam2) else m) + pw.lit(0.0, m)


@_row
def flux_row(fa, c, b, s, q, k, br):
    """Row k of sigma_xx on the cone (passive br = +1, active -1)."""
    for r in range(fa.shape[1]):
        fa[k, r] = pw.sigma_xx_q(c[k, r], b[k, r], s[k, r], q[k, r], br)


@_row
def corr_c_coef_row(out, c, sc, ch, bh, s, q, tc, cell, br, lam):
    """corr_c_row with both fluxes those of the destination node's law and capped cone
    (coefficient coupling): one pass, the node's coefficients loaded once; cell = (j, il,
    ir), the destination row and the source rows either side."""
    j, il, ir = cell
    for r in range(out.shape[1]):
        s2 = s[j, r] * s[j, r]
        jump = pw.coupled_flux_jump(ch[il, r], bh[il, r], ch[ir, r], bh[ir, r], s2, tc[j, r],
                                    q[j, r], br)  # fmt: skip
        out[j, r] = pw.staggered(c[il, r], sc[il, r], c[ir, r], sc[ir, r]) - lam * jump


@_row
def edge_row(c2, b2, c, b, s, q, tc, w, wk, at, step):
    """Corrector of the cell j beside a wall (side -1 left, +1 right): the interior half
    from node k's reconstruction, the wall half from the wall flux (wk.fw_a, wk.fw_c)[iw];
    ``half``: the wall node kw's own half cell enters too (destination on the nodes).

    at: :class:`Edge`; step: :class:`Step` (its lam that of the wall cell); wk: EdgeWork. c2, b2
    are the destination level's state, c, b the source's; s, q, tc, w the destination's."""
    sc, sb, ch, bh, fa, fw_a, fw_c = wk
    iw, j, k, kw, side, half = at.iw, at.j, at.k, at.kw, at.side, at.half
    lam_e, dy, shared, br = step.lam, step.dy, step.shared, step.br
    h, quarter = pw.lit(0.5, dy), pw.lit(0.25, dy)
    for r in range(c2.shape[1]):
        rc = c[k, r] + side * quarter * sc[k, r]
        rb = b[k, r] + side * quarter * sb[k, r]
        if half:
            rc = h * (c[kw, r] + rc)
            rb = h * (b[kw, r] + rb)
        if shared:
            fin = fa[k, r]
            fwall = fw_a[iw, r]
        else:
            cc_ = pw.clamp_shear(ch[k, r], bh[k, r], tc[j, r])
            fin = pw.sigma_xx_q(cc_, bh[k, r], s[j, r], q[j, r], br)
            # the wall state's (c, b) is (fw_c, fw_a) here: its flux with this cell's law
            cw, bw = fw_c[iw, r], fw_a[iw, r]
            fwall = pw.sigma_xx_q(pw.clamp_shear(cw, bw, tc[j, r]), bw, s[j, r], q[j, r], br)
        c2[j, r] = rc + side * lam_e * (fin - fwall)
        b2[j, r] = rb + side * lam_e * (ch[k, r] - fw_c[iw, r]) + dy * w[j, r]


@_row
def bh_row(bh, b, sc, w, k, lam, dy):
    for r in range(bh.shape[1]):
        bh[k, r] = pw.predicted_b(b[k, r], sc[k, r], w[k, r], lam, dy)


@_row
def pred_coef_row(ch, bh, c, b, sc, sb, ac, ab, w, tc, k, step):
    """Predictor of the quasi-linear form, f' = A u' with A the node's Jacobian;
    step = (lam, dy)."""
    lam, dy = step
    for r in range(ch.shape[1]):
        y = pw.predicted_b(b[k, r], sc[k, r], w[k, r], lam, dy)
        x = pw.predicted(c[k, r], ac[r] * sc[k, r] + ab[r] * sb[k, r], lam)
        bh[k, r] = y
        ch[k, r] = pw.clamp_shear(x, y, tc[k, r])


@_row
def ch_row(ch, c, sfa, bh, tc, k, lam):
    for r in range(ch.shape[1]):
        ch[k, r] = pw.clamp_shear(pw.predicted(c[k, r], sfa[k, r], lam), bh[k, r], tc[k, r])


@_row
def corr_c_row(out, c, sc, fa, j, il, ir, lam):
    for r in range(out.shape[1]):
        f_l, f_r = fa[il, r], fa[ir, r]
        out[j, r] = pw.corrected(c[il, r], sc[il, r], c[ir, r], sc[ir, r], f_l, f_r, lam)


@_jit
def map_flags(x, y, tc):
    """1 if the return map must move c = x of a cell with b = y (cap ratio tc), plus 1 if
    either is nan or inf (x - x is 0 for every finite x): integers, since a float count
    would not vectorize (no reassociation)."""
    zero = pw.lit(0.0, y)
    lim = tc * max(y, zero)
    return (1 if abs(x) > lim else 0) + (1 if (x - x) + (y - y) != zero else 0)


@_row
def corr_b_row(out, b, sb, ch, w, j, il, ir, lam, dy, c2, tc):
    """The b corrector of row j; returns the number of cells of row j that the return map
    must move or that are not finite (the test of cap_row, on c2 already corrected)."""
    flag = 0
    for r in range(out.shape[1]):
        f_l, f_r = ch[il, r], ch[ir, r]
        y = pw.corrected(b[il, r], sb[il, r], b[ir, r], sb[ir, r], f_l, f_r, lam) + dy * w[j, r]
        out[j, r] = y
        flag += map_flags(c2[j, r], y, tc[j, r])
    return flag


@_row
def cap_row(c, b, tc, j, caps, nf):
    """Return map of row j onto the capped cone, counting the cells it moved; nf[r] stays
    0 unless a value of realization r is nan or inf. A first pass only reads: in most
    rows no cell moves and none is bad, and then nothing is written (stores are the
    scarce resource here, one per cycle)."""
    flag = 0
    for r in range(c.shape[1]):
        flag += map_flags(c[j, r], b[j, r], tc[j, r])
    if flag > 0:
        cap_apply(c, b, tc, j, caps, nf)


# a dispatcher: march_block and cap_row both call it (pipeline.inner: one caller kind)
@numba.njit(cache=True, nogil=True, error_model="numpy", fastmath={"contract"})
def cap_apply(c, b, tc, j, caps, nf):
    for r in range(c.shape[1]):
        x = c[j, r]
        y = pw.clamp_shear(x, b[j, r], tc[j, r])
        caps[r] += 1.0 if y != x else 0.0
        nf[r] += (x - x) + (b[j, r] - b[j, r])
        c[j, r] = y


@_row
def any_nonzero(v):
    for r in range(v.shape[0]):
        if v[r] != 0.0:
            return True
    return False
