"""The march of the staggered central scheme, for every geometry and layout.

It is the algorithm of :mod:`pipeline.equilibrium.reference` (read that module's docstring for
the scheme), written once, :func:`march_block`, and compiled per geometry and layout from
compile-time arguments (numba prunes a branch on a None argument before typing, so a run
compiles only its own):

- ``plane``, ``geo``, one of them None: the plane slot (:data:`PLANE`), or the round bin's
  geometry as coefficient rows (a :class:`Round`; the plane's are built into its rows);
- ``by_rows``, ``by_nodes``, one of them None: realizations innermost (:data:`ROWS`: the
  rows of :mod:`.rows` and :mod:`.rows_round`, whose loops run over a block's realizations
  and vectorize there), or nodes innermost for a few realizations
  (:data:`.kernel_nodes.NODES`: its level functions, whose loops run over a level's nodes).

The random effects of a level are :mod:`.draws`. Working memory is O(nodes x
realizations); only the kept levels at the kept nodes are written out. Thin by design: no
validation, no labels, no I/O; the controller in :mod:`pipeline.equilibrium.solver` does that.
"""

from __future__ import annotations

from typing import NamedTuple

import numba
import numpy as np

from ..inner import inner
from . import kernel_nodes as nodes
from . import pointwise as pw
from . import rows
from . import rows_round as rnd
from .draws import ONE, ZERO, Sources, field_states, fill_line, sources, wall_ratios
from .rows import Edge, Step
from .rows_round import RoundEdge


class Physics(NamedTuple):
    """Scalars of the material and its random effects, as the kernel reads them."""

    phi: float  # nominal internal friction angle [rad]
    zeta_phi: float  # relative spread of phi (0: not random)
    zeta_rho: float  # relative spread of the density
    g2: float  # branch * 2 gamma: the cap's offset of phi [rad]
    branch: float  # +1 passive, -1 active
    delta: float  # nominal wall friction angle [rad]
    zeta_delta: float  # relative spread of delta


class Grid(NamedTuple):
    """Scalars of the discretization."""

    nx: int  # cells across the bin (nx + 1 nodes; nx when periodic)
    n_half: int  # staggered half steps to march
    dy: float  # depth step of a half step [D]
    theta: float  # limiter parameter (0: LxF, 1: minmod, 2: MC)
    conservative: bool  # conservative coupling (else coefficient)
    wall: int  # pointwise.WALL_COULOMB, WALL_PAPER or WALL_PERIODIC


class Correlation(NamedTuple):
    """Which random effects are correlated fields (pipeline.equilibrium.fields), and their
    coefficients: for a cell field (phi, rho) the AR(1) pairs (rho, sqrt(1 - rho^2)) across
    half-node points (x, dx/2), between node levels (y, 2 dy) and across cell centres (c,
    dx), and the bridge (a, b) of the half level between node levels (b); for the walls'
    field (delta) the AR(1) pair between half levels (y, dy)."""

    phi: bool
    phi_x: tuple[float, float]
    phi_y: tuple[float, float]
    phi_b: tuple[float, float]
    phi_c: tuple[float, float]
    rho: bool
    rho_x: tuple[float, float]
    rho_y: tuple[float, float]
    rho_b: tuple[float, float]
    rho_c: tuple[float, float]
    delta: bool
    delta_y: tuple[float, float]


class Streams(NamedTuple):
    """Where the block's random numbers come from (pipeline.streams)."""

    r0: int  # realization index of the block's first column
    k0: int  # Philox key, low 32 bits of the seed
    k1: int  # Philox key, high 32 bits


class Setup(NamedTuple):
    """What a march starts from and what it keeps."""

    init_c: np.ndarray  # (m_nodes,) sigma_xy at the nodes of y = 0, every realization
    init_b: np.ndarray  # (m_nodes,) sigma_yy there
    keep: np.ndarray  # (n_keep,) int: even half steps to store, ascending
    x_idx: np.ndarray  # (n_x,) int: the nodes to store


class Outputs(NamedTuple):
    """What a march writes, realizations last (a field not kept has length 0 in front)."""

    xy: np.ndarray  # (n_keep, n_x, R): sigma_xy
    yy: np.ndarray  # (n_keep, n_x, R): sigma_yy
    xx: np.ndarray  # (n_keep, n_x, R): sigma_xx
    f: np.ndarray  # (2, n_keep, n_x, R): phi [rad] and the density factor (effects.CELLS)
    fw: np.ndarray  # (n_keep, 2, R): delta [rad] at the left and right wall
    caps: np.ndarray  # (R,): return-map events of interior cells, added to
    caps_w: np.ndarray  # (R,): of wall states
    cfl_max: np.ndarray  # (R,): largest realized |lambda| dy/dx, maxed into
    load: np.ndarray  # (n_half + 1, R) or (0, R): width integral of sigma_yy per level
    wall_shear: np.ndarray  # (n_half, 2, R) or (0, 2, R): sigma_xy of the wall fluxes


class WallState(NamedTuple):
    """The wall's working rows of a block (made once a block, never swapped)."""

    rl: np.ndarray  # (R,) wall shear ratio r_w of the left wall
    rr: np.ndarray  # (R,) of the right wall
    xiw: np.ndarray  # (2, R) the wall friction's uniforms of the current level
    gw: np.ndarray  # (2, R) the state of a correlated wall field
    wl: np.ndarray  # (1,) int: the half level gw is at (-1: not started)


class FieldState(NamedTuple):
    """The states of the correlated cell fields of a block (pipeline.equilibrium.fields)."""

    gphi: np.ndarray  # (2 n_pts, R) or (0, R): the node level read now, and the next
    grho: np.ndarray  # (2 n_pts, R) or (0, R)
    wrow: np.ndarray  # (5, R) scratch rows


class EdgeWork(NamedTuple):
    """The working rows the corrector of a wall cell reads besides the two levels' states."""

    sc: np.ndarray  # limited slope of sigma_xy
    sb: np.ndarray  # of sigma_yy
    ch: np.ndarray  # predicted sigma_xy
    bh: np.ndarray  # predicted sigma_yy
    fa: np.ndarray  # sigma_xx of the predicted state
    fw_a: np.ndarray  # (2, R) flux sigma_xx of the wall states
    fw_c: np.ndarray  # (2, R) flux sigma_xy of the wall states


class RowsLayout(NamedTuple):
    """The realizations-innermost layout, as the march's ``by_rows``."""

    block_cells: int  # a block's realizations x nodes at most (block_size)


class Plane(NamedTuple):
    """The plane slot, as the march's ``plane``: its coefficient rows are ones and zeros,
    built into the plane rows."""

    width: float  # the bin's width [D]


PLANE = Plane(1.0)


class Round(NamedTuple):
    """The round bin's geometry as coefficient rows (geometry.kernel_coefficients), the
    ``aux`` arrays of a PyClaw solver: what the plane slot's are, ones and zeros, is built
    into the plane rows."""

    corr: np.ndarray  # (2, 8, nx + 1) in the compute type: CellCoefs of each level parity
    pred: np.ndarray  # (2, 2, nx + 1) in the compute type: (1/x, axis factor) of the predictor
    wts: np.ndarray  # (2, nx + 1) float64: the load's r-weights


class Context(NamedTuple):
    """What a store of a level reads besides the state (store_level)."""

    src: Sources  # the physics, its nominal angles' sines and cosines, the block's streams
    cor: Correlation | None
    grid: Grid
    ring: bool  # a round bin: the wall of a level is one ring (wall_ratios)


@numba.njit(inline="always")
def outputs_block(out, a, e):
    """The realizations a <= r < e of every output (views)."""
    return Outputs(
        out.xy[:, :, a:e],
        out.yy[:, :, a:e],
        out.xx[:, :, a:e],
        out.f[:, :, :, a:e],
        out.fw[:, :, a:e],
        out.caps[a:e],
        out.caps_w[a:e],
        out.cfl_max[a:e],
        out.load[:, a:e],
        out.wall_shear[:, :, a:e],
    )


# Realizations marched together: as many as keep a block's rows within 2^14 cells (in
# cache), at most 512; the sizes compared are in docs/performance-history.md.
BLOCK_CELLS = 1 << 14
BLOCK_MAX = 512
BLOCK_MIN = 32
ROWS = RowsLayout(BLOCK_CELLS)


@numba.njit(cache=True)
def block_size(n_rows):
    """Realizations per block for rows of n_rows nodes: a power of two."""
    b = BLOCK_MAX
    while b > BLOCK_MIN and b * n_rows > BLOCK_CELLS:
        b //= 2
    return b


@numba.njit(cache=True, nogil=True)
def work_rows(by_rows, by_nodes, m, n_real, like):
    """An (m, R) working array in the type of ``like``: realizations innermost (C order) or
    nodes innermost (Fortran order: a (R, m) array's memory). One layout is None."""
    if by_rows is not None:
        return np.empty((m, n_real), like.dtype)
    if by_nodes is not None:
        return np.empty((n_real, m), like.dtype).T
    raise ValueError("no layout")


@numba.njit(cache=True, nogil=True, error_model="numpy")
def march_block(prm, cor, plane, geo, by_rows, by_nodes, grid, streams, a, e, setup, outputs):
    """March one block of R realizations (columns) through the staggered scheme.

    The algorithm is :func:`pipeline.equilibrium.reference.march` (or, with ``geo``,
    :func:`.reference_round.march_round`), step for step: per half step, slopes and the
    predictor on the source grid, the wall states and their fluxes, the next level's random
    fields, the corrector on the destination grid (interior rows, then the two beside the
    walls), the return map, the non-finite check.

    Arguments
    ---------
    prm : Physics; cor : Correlation, or None without correlated fields; grid : Grid
        The scalars of the problem.
    plane : Plane, or None; geo : Round, or None
        The geometry, exactly one given: the plane slot, or the round bin's coefficient
        rows. Two arguments for the reason ``by_rows`` and ``by_nodes`` are two.
    by_rows : RowsLayout, or None; by_nodes : kernel_nodes.NodesLayout, or None
        The layout, exactly one given: realizations innermost (the rows of .rows, whose
        loops run over a block's realizations), or nodes innermost (the level functions of
        .kernel_nodes, whose loops run over a level's nodes, for a few realizations). Two
        arguments, each tested against None, so that numba prunes the other layout's code
        in both specializations (it prunes a branch only on an argument that is None).
        Every array is indexed [node, realization] in both; only its memory order differs.
    streams : Streams; a, e : int
        The block: realizations streams.r0 + r for a <= r < e (column r - a).
    setup : Setup
        The state of y = 0 (the same for every realization), the levels and nodes to keep.
    outputs : Outputs
        The stored fields and counters of every realization; the block writes its columns
        (views taken, and unpacked, at entry: the loops below see plain arrays).

    Working arrays (rows: nodes or cells of a level; columns: realizations)
    -----------------------------------------------------------------------
    c, b          sigma_xy, sigma_yy of the source level; c2, b2 of the destination level
    s, w, tc, q   sin(phi), density factor, cap ratio, 1/(1 - s^2) of the source level;
    s2, w2, tc2, q2   the same of the destination level (swapped each half step)
    sc, sb        limited slopes of c and b; sfa: of sigma_xx (conservative coupling)
    ch, bh        predicted (half-step) c and b; fa: sigma_xx of the predicted state
    ta, tb        Jacobian entries (a_c, a_b): of the row being predicted (1-D, realizations
                  innermost), of the level (nodes innermost)
    xi, xiw       uniforms of a level's nodes and of its two wall nodes
    gphi, grho, gw   states of correlated fields (half-node points; the two walls)
    rl, rr        wall shear ratios r_w of the left and right wall (the rows of rw)
    fw_a, fw_c    flux (sigma_xx, sigma_xy) of the wall states; row 0 left, 1 right
    nf            per realization: nonzero once a value is nan or inf

    Measured tricks to keep (docs/performance.md, "Rules"; tests/test_kernel_guards.py): row
    functions take 2-D arrays and row indices, never views, and wall arrays are indexed,
    never chosen by a condition (no incref/decref in the march loop); counters that gate a
    loop are integers (a float sum does not vectorize).
    """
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
    # the compute precision is the state's (grid.precision); counters, the load integral
    # and the correlated fields' states stay float64 (see docs/accuracy.md)
    ft = init_c.dtype
    one = pw.lit(1.0, dy)
    lam = dy * pw.lit(nx, dy)
    diag = load.shape[0] > 0
    mmax = nx + 1
    c = work_rows(by_rows, by_nodes, mmax, n_real, init_c)
    b = work_rows(by_rows, by_nodes, mmax, n_real, init_c)
    s = work_rows(by_rows, by_nodes, mmax, n_real, init_c)
    w = work_rows(by_rows, by_nodes, mmax, n_real, init_c)
    tc = work_rows(by_rows, by_nodes, mmax, n_real, init_c)
    q = work_rows(by_rows, by_nodes, mmax, n_real, init_c)
    c2 = work_rows(by_rows, by_nodes, mmax, n_real, init_c)
    b2 = work_rows(by_rows, by_nodes, mmax, n_real, init_c)
    s2 = work_rows(by_rows, by_nodes, mmax, n_real, init_c)
    w2 = work_rows(by_rows, by_nodes, mmax, n_real, init_c)
    tc2 = work_rows(by_rows, by_nodes, mmax, n_real, init_c)
    q2 = work_rows(by_rows, by_nodes, mmax, n_real, init_c)
    sc = work_rows(by_rows, by_nodes, mmax, n_real, init_c)
    sb = work_rows(by_rows, by_nodes, mmax, n_real, init_c)
    ch = work_rows(by_rows, by_nodes, mmax, n_real, init_c)
    bh = work_rows(by_rows, by_nodes, mmax, n_real, init_c)
    fa = work_rows(by_rows, by_nodes, mmax, n_real, init_c)
    sfa = work_rows(by_rows, by_nodes, mmax, n_real, init_c)
    xi = work_rows(by_rows, by_nodes, mmax, n_real, init_c)
    for v in (c, b, sc, sb):
        v[:] = 0.0
    if by_rows is not None:
        ta = np.empty(n_real, ft)
        tb = np.empty(n_real, ft)
    if by_nodes is not None:
        ta = work_rows(by_rows, by_nodes, mmax, n_real, init_c)
        tb = work_rows(by_rows, by_nodes, mmax, n_real, init_c)
    src = sources(prm, st)
    xiw = np.zeros((2, n_real), ft)
    rw = np.empty((2, n_real), ft)
    rl, rr = rw[0], rw[1]
    # wall fluxes, row 0 the left wall, 1 the right: one array each, indexed, since an array
    # chosen by a condition is a new reference (an atomic incref/decref pair per call)
    fw_a = np.empty((2, n_real), ft)
    fw_c = np.empty((2, n_real), ft)
    nf = np.zeros(n_real)
    gphi, grho = field_states(cor, nx, n_real)
    wrow = np.zeros((5, n_real))
    gw = np.zeros((2, n_real))
    wl = np.full(1, -1, dtype=np.int64)
    if plane is not None:
        ring = np.bool_(False)
    if geo is not None:
        ring = np.bool_(True)  # one wall friction a level
        # taken here: an array read from a tuple in the loop is a new reference
        wts, pred, corr = geo.wts, geo.pred, geo.corr
    # bundles of arrays that are never swapped, made once here: a tuple made in the loop
    # below would be refcounting there (tests/test_kernel_guards.py)
    ws = WallState(rl, rr, xiw, gw, wl)
    fst = FieldState(gphi, grho, wrow)
    wk = EdgeWork(sc, sb, ch, bh, fa, fw_a, fw_c)
    ctx = Context(src, cor, grid, ring)

    for k in range(m_nodes):
        c[k, :] = init_c[k]
        b[k, :] = init_b[k]
    # the depth-constant fields are filled once, into both buffers; random ones every level
    # fill_line's plane form, not fill_level itself: one caller kind (pipeline.inner)
    fill_line(s2, w2, tc2, q2, xi, mmax, ZERO, src, cor, fst, by_nodes, None)
    fill_line(s, w, tc, q, xi, m_nodes, ZERO, src, cor, fst, by_nodes, geo)
    j_keep = 0
    if keep.shape[0] > 0 and keep[0] == 0:
        store_level(ZERO, ZERO, c, b, s, tc, q, w, out, setup, ws, ctx)
        j_keep = 1
    if diag:
        if plane is not None:
            load_integral(load, ZERO, b, m_nodes, per, nx)
        if geo is not None:
            rnd.load_round(load, ZERO, b, wts, ZERO, m_nodes)

    on_nodes = np.bool_(True)
    for n in range(n_half):
        par = ONE - np.int64(on_nodes)  # the source level's parity, without a branch
        m_src = m_nodes if on_nodes else nx
        m_dst = nx if (on_nodes or per) else nx + 1

        # slopes, realized CFL, predictor: realizations innermost, one short loop per row
        # and quantity, so that each loop touches few arrays and LLVM vectorizes it
        if by_rows is not None:
            for k in range(m_src):
                km = k - 1 if k > 0 else (m_src - 1 if per else k)
                kp = k + 1 if k < m_src - 1 else (0 if per else k)
                if theta > 0.0 and (per or 0 < k < m_src - 1):
                    rows.slope2_row(sc, sb, c, b, k, km, kp, theta)
                else:
                    sc[k, :] = 0.0
                    sb[k, :] = 0.0
                rows.jac_row(ta, tb, c, b, s, q, k, br)
                if n > 0:
                    rows.cfl_row(cfl_max, ta, tb, lam)
                if not conservative:
                    if plane is not None:
                        rows.pred_coef_row(ch, bh, c, b, sc, sb, ta, tb, w, tc, k, (lam, dy))
                    if geo is not None:
                        gk = (pred[par, 0, k], pred[par, 1, k])
                        step3 = (lam, dy, br)
                        rnd.pred_coef_round_row(wk, c, b, s, w, tc, ta, tb, k, step3, gk)
            if conservative:
                for k in range(m_src):
                    rows.flux_row(fa, c, b, s, q, k, br)
                for k in range(m_src):
                    km = k - 1 if k > 0 else (m_src - 1 if per else k)
                    kp = k + 1 if k < m_src - 1 else (0 if per else k)
                    if theta > 0.0 and (per or 0 < k < m_src - 1):
                        rows.slope_row(sfa, fa, k, km, kp, theta)
                    else:
                        sfa[k, :] = 0.0
                for k in range(m_src):
                    if plane is not None:
                        rows.bh_row(bh, b, sc, w, k, lam, dy)
                        rows.ch_row(ch, c, sfa, bh, tc, k, lam)
                    if geo is not None:
                        gk = (pred[par, 0, k], pred[par, 1, k])
                        step3 = (lam, dy, br)
                        rnd.pred_cons_round_row(wk, c, b, s, w, tc, sfa, k, step3, gk)
        if by_nodes is not None:
            # nodes innermost: one call a level and quantity, its loop over the nodes
            nodes.slopes(sc, sb, c, b, m_src, per, theta)
            nodes.jacobian(ta, tb, c, b, s, q, m_src, br)
            if n > 0:
                nodes.cfl(cfl_max, ta, tb, m_src, lam)
            if not conservative:
                if plane is not None:
                    nodes.predict_coef(ch, bh, c, b, sc, sb, ta, tb, w, tc, m_src, (lam, dy))
                if geo is not None:
                    step3 = (lam, dy, br)
                    nodes.predict_coef_round(wk, c, b, s, w, tc, ta, tb, pred, par, m_src, step3)
            else:
                nodes.flux(fa, c, b, s, q, m_src, br)
                nodes.slope(sfa, fa, m_src, per, theta)
                if plane is not None:
                    nodes.predict_cons(ch, bh, c, b, sc, sfa, w, tc, m_src, lam, dy)
                if geo is not None:
                    step3 = (lam, dy, br)
                    nodes.predict_cons_round(wk, c, b, s, w, tc, sfa, pred, par, m_src, step3)
        shared = conservative or zphi == 0.0
        if shared:
            # one flux per predicted cell, used by both dst cells it borders
            if by_rows is not None:
                for k in range(m_src):
                    rows.flux_row(fa, ch, bh, s, q, k, br)
            if by_nodes is not None:
                nodes.flux(fa, ch, bh, s, q, m_src, br)

        if not per:
            wall_ratios(ws, n, s, tc, m_src - 1, src, wall, caps_w, cor, ring)
            # the round bin's wall cells take the wall state's flux themselves
            coef = ring or not shared
            rows.wall_flux_row(fw_a, fw_c, ZERO, ch, bh, s, q, ZERO, rl, -one, br, coef)
            rows.wall_flux_row(fw_a, fw_c, ONE, ch, bh, s, q, m_src - 1, rr, one, br, coef)
            if diag:
                for side in range(2):  # a loop: a slice assignment compiles numpy's error path
                    for r in range(n_real):
                        wall_shear[n, side, r] = fw_c[side, r]

        fill_line(s2, w2, tc2, q2, xi, m_dst, n + 1, src, cor, fst, by_nodes, geo)

        # corrector: the interior rows, then the two beside the walls
        step = Step(lam, dy, shared, br)
        if by_rows is not None:
            for j in range(m_dst):
                if per:
                    il = (j - (0 if on_nodes else 1)) % m_src
                    ir = (il + 1) % m_src
                elif j == 0 or j == m_dst - 1:
                    continue
                elif on_nodes:
                    il, ir = j, j + 1
                else:
                    il, ir = j - 1, j
                if plane is not None:
                    if shared:
                        rows.corr_c_row(c2, c, sc, fa, j, il, ir, lam)
                    else:
                        cell = (j, il, ir)
                        rows.corr_c_coef_row(c2, c, sc, ch, bh, s2, q2, tc2, cell, br, lam)
                    flag = rows.corr_b_row(b2, b, sb, ch, w2, j, il, ir, lam, dy, c2, tc2)
                if geo is not None:
                    cf = rnd.cell_coefs(corr, par, j, il, ir)
                    flag = rnd.corr_round_row(c2, b2, c, b, s, s2, q2, tc2, w2, wk, cf, step)
                if flag > 0:
                    rows.cap_apply(c2, b2, tc2, j, caps, nf)
        if by_nodes is not None:
            # interior cells (the rows' il, ir), unsigned (kernel_nodes.correct says why)
            off = 0 if on_nodes else -1
            if per:
                j0 = 0 if on_nodes else 1
                j1 = m_dst - 1 if on_nodes else m_dst
            else:
                j0, j1 = 1, m_dst - 1
            if plane is not None:
                flag = nodes.correct(c2, b2, c, b, s2, q2, tc2, w2, wk, (j0, j1, off), step)
            if geo is not None:
                cells = nodes.Cells(j0, j1, off, par)
                nodes.correct_c_round(c2, c, s, s2, q2, tc2, wk, cells, step, corr)
                flag = nodes.correct_b_round(b2, b, c2, tc2, w2, wk, cells, step, corr)
            if per:
                # the cell whose nodes wrap around: one row of the other layout's, over the
                # block's realizations
                jw = m_dst - 1 if on_nodes else 0
                il = (jw + off) % m_src
                ir = (il + 1) % m_src
                if shared:
                    rows.corr_c_row(c2, c, sc, fa, jw, il, ir, lam)
                else:
                    cell = (jw, il, ir)
                    rows.corr_c_coef_row(c2, c, sc, ch, bh, s2, q2, tc2, cell, br, lam)
                flag += rows.corr_b_row(b2, b, sb, ch, w2, jw, il, ir, lam, dy, c2, tc2)
            # every computed cell through the map: the identity where none is needed, as in
            # rows.cap_apply of a row where some realization needs it (the bounds first:
            # array arguments held across a conditional expression cost a refcount pair)
            ja = 0 if per else 1
            jb = m_dst if per else m_dst - 1
            if flag > 0:
                nodes.cap_apply(c2, b2, tc2, ja, jb, caps, nf)
        if not per:
            # the calls are straight-line code, so that no array reference is held across a
            # branch
            jr = m_dst - 1
            if plane is not None:
                # on nodes the wall node's own half cell enters whole (kw)
                kl, kwl = (ONE, ZERO) if on_nodes else (ZERO, ZERO)
                kr, kwr = (nx - 1, nx) if on_nodes else (nx - 1, nx - 1)
                lam_e = lam if on_nodes else pw.lit(2.0, lam) * lam
                e_step = Step(lam_e, dy, shared, br)
                left = Edge(ZERO, ZERO, kl, kwl, -one, on_nodes)
                right = Edge(ONE, jr, kr, kwr, one, on_nodes)
                rows.edge_row(c2, b2, c, b, s2, q2, tc2, w2, wk, left, e_step)
                rows.cap_row(c2, b2, tc2, ZERO, caps, nf)
                rows.edge_row(c2, b2, c, b, s2, q2, tc2, w2, wk, right, e_step)
                rows.cap_row(c2, b2, tc2, jr, caps, nf)
            if geo is not None:
                if on_nodes:
                    left = RoundEdge(ZERO, ZERO, ZERO, ONE, ONE, ZERO, np.bool_(True))
                    right = RoundEdge(ONE, jr, nx - 1, nx, nx - 1, nx, np.bool_(False))
                else:
                    left = RoundEdge(ZERO, ZERO, ZERO, ZERO, ZERO, ZERO, np.bool_(True))
                    right = RoundEdge(ONE, jr, nx - 1, nx - 1, nx - 1, nx - 1, np.bool_(False))
                cf_l = rnd.cell_coefs(corr, par, ZERO, ZERO, ZERO)
                cf_r = rnd.cell_coefs(corr, par, jr, ZERO, ZERO)
                rnd.edge_c_round_row(c2, c, s, q, s2, q2, tc2, wk, left, cf_l, step)
                rnd.edge_b_round_row(b2, b, w2, wk, left, cf_l, step)
                rows.cap_row(c2, b2, tc2, ZERO, caps, nf)
                rnd.edge_c_round_row(c2, c, s, q, s2, q2, tc2, wk, right, cf_r, step)
                rnd.edge_b_round_row(b2, b, w2, wk, right, cf_r, step)
                rows.cap_row(c2, b2, tc2, jr, caps, nf)
        if rows.any_nonzero(nf):
            # stop at the first non-finite value, saying where
            for j in range(m_dst):
                for r in range(n_real):
                    if not (np.isfinite(c2[j, r]) and np.isfinite(b2[j, r])):
                        return r0 + r, n + 1, j
        c, c2 = c2, c
        b, b2 = b2, b
        s, s2 = s2, s
        w, w2 = w2, w
        tc, tc2 = tc2, tc
        q, q2 = q2, q
        on_nodes = not on_nodes
        if diag:
            # a call of its own for each geometry, and no conditional expression among the
            # arguments: either leaves reference counting in the march loop
            if plane is not None:
                load_integral(load, n + 1, b, m_dst, per, nx)
            if geo is not None:
                rnd.load_round(load, n + 1, b, wts, ONE - par, m_dst)
        if on_nodes and j_keep < keep.shape[0] and keep[j_keep] == n + 1:
            store_level(j_keep, n + 1, c, b, s, tc, q, w, out, setup, ws, ctx)
            j_keep += 1
    return -1, -1, -1


@inner(error_model="numpy")
def load_integral(load, lev, b, m, per, nx):
    """The width integral of sigma_yy of level lev of the plane slot (the trapezoid rule on
    the nodes, the midpoint rule on the cells)."""
    n_real = load.shape[1]
    dx = 1.0 / nx
    for r in range(n_real):
        tot = 0.0
        for k in range(m):
            wk = 0.5 if (not per and m == nx + 1 and (k == 0 or k == m - 1)) else 1.0
            tot += wk * b[k, r]
        load[lev, r] = tot * dx


# a dispatcher, not an inner function: it and march_block both call wall_ratios, and an
# inner function is compiled once per distinct caller flags (a dispatcher's and an inner
# function's differ)
@numba.njit(cache=True, nogil=True, error_model="numpy")
def store_level(j, lev, c, b, s, tc, q, w, out, setup, ws, ctx):
    """Store level ``lev`` (the j-th kept) of the state (c, b) with its s, tc, q, w: the
    kept nodes' stresses (the wall nodes' as their wall states) and the random fields, into
    out (Outputs); ws: the block's WallState; ctx: Context."""
    src, cor, grid, ring = ctx.src, ctx.cor, ctx.grid, ctx.ring
    prm = src.prm
    out_xy, out_yy, out_xx, out_f, out_fw = out.xy, out.yy, out.xx, out.f, out.fw
    x_idx = setup.x_idx
    rl, rr, xiw = ws.rl, ws.rr, ws.xiw
    wall, br, nx = grid.wall, prm.branch, grid.nx
    per = wall == pw.WALL_PERIODIC
    m_nodes = nx if per else nx + 1
    n_real = c.shape[1]
    if not per:
        dummy = np.zeros(n_real)
        wall_ratios(ws, lev, s, tc, m_nodes - 1, src, wall, dummy, cor, ring)
        if out_fw.shape[0] > 0:
            for r in range(n_real):
                for side in range(2):
                    dz = prm.zeta_delta * xiw[side, r] if prm.zeta_delta > 0.0 else 0.0
                    out_fw[j, side, r] = prm.delta * (1.0 + dz)
    for iq in range(x_idx.shape[0]):
        k = x_idx[iq]
        if per and k == m_nodes:
            k = 0
        for r in range(n_real):
            cc, bb = c[k, r], b[k, r]
            if not per and k == 0:
                cc, bb = pw.wall_state(cc, bb, s[k, r], q[k, r], rl[r], -pw.lit(1.0, br), br)
            elif not per and k == m_nodes - 1:
                cc, bb = pw.wall_state(cc, bb, s[k, r], q[k, r], rr[r], pw.lit(1.0, br), br)
            if out_xy.shape[0] > 0:
                out_xy[j, iq, r] = cc
            if out_yy.shape[0] > 0:
                out_yy[j, iq, r] = bb
            if out_xx.shape[0] > 0:
                out_xx[j, iq, r] = pw.sigma_xx_q(cc, bb, s[k, r], q[k, r], br)
            if out_f.shape[0] > 0:
                out_f[0, j, iq, r] = np.arcsin(s[k, r])
                out_f[1, j, iq, r] = w[k, r]
