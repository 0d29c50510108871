"""The random effects of a level: what the march draws, in either layout.

The cells' internal friction and density (:func:`fill_line`: sin(phi), the density factor,
the cap ratio and 1/(1 - sin^2 phi) of each node or cell) and the walls' friction
(:func:`wall_ratios`: the wall shear ratio r_w of each wall, capped), each node-wise uniform
noise or a correlated field (:mod:`.fields`), from counter-based streams keyed by (seed,
realization), so that realization r is the same numbers in any block or layout. One
description serves both layouts: only the loops over a level's nodes differ
(:func:`.rows.friction_row` row by row, :func:`.kernel_nodes.friction` a level at once),
chosen by the march's ``by_nodes`` (None: realizations innermost) as a compile-time branch.
"""

from __future__ import annotations

from typing import NamedTuple

import numpy as np

from ..inner import inner
from ..streams import centered_uniform, philox4x32
from . import fields as fld
from . import kernel_nodes as nodes
from . import pointwise as pw
from . import rows
from . import rows_round as rnd
from .effects import (
    STREAM_DENSITY,
    STREAM_DENSITY_FIELD,
    STREAM_INTERNAL_FRICTION,
    STREAM_INTERNAL_FRICTION_FIELD,
    STREAM_WALL_FRICTION,
    STREAM_WALL_FRICTION_FIELD,
)
from .noise import fill_uniform, fill_uniform_nodes, short_offsets, sincos_offset_jit

# The stream numbers and the integers passed as constants, as numpy integers: numba types a
# Python int as a literal, and a literal argument compiles a specialization of its own (so
# does a default left out: the kernels pass every argument).
S_PHI, S_RHO, S_DELTA = (
    np.int64(v) for v in (STREAM_INTERNAL_FRICTION, STREAM_DENSITY, STREAM_WALL_FRICTION)
)
S_PHI_FIELD, S_RHO_FIELD, S_DELTA_FIELD = (
    np.int64(v)
    for v in (STREAM_INTERNAL_FRICTION_FIELD, STREAM_DENSITY_FIELD, STREAM_WALL_FRICTION_FIELD)
)
ZERO, ONE = np.int64(0), np.int64(1)


class Trig(NamedTuple):
    """Sines and cosines of the nominal angles, taken once a block (libm: the same values in
    every layout): phi, the branch's 2 gamma (g), phi + g, and the wall friction delta."""

    s0: float  # sin phi
    c0: float  # cos phi
    cg: float  # cos g
    sg: float  # sin g
    sp0: float  # sin(phi + g)
    cp0: float  # cos(phi + g)
    sd0: float  # sin delta
    cd0: float  # cos delta


class FieldCoefs(NamedTuple):
    """A cell field's AR(1) pairs (rho, sqrt(1 - rho^2)) (kernel.Correlation): across
    half-node points (x), between node levels (y), the bridge (b) and across cell centres
    (c)."""

    x: tuple[float, float]
    y: tuple[float, float]
    b: tuple[float, float]
    c: tuple[float, float]


class Sources(NamedTuple):
    """What a block's draws are made from, made once a block (:func:`sources`)."""

    prm: object  # kernel.Physics: the nominal angles and the zetas
    trig: Trig
    st: object  # kernel.Streams of the block


@inner()
def sources(prm, st):
    """The :class:`Sources` of a block: prm (kernel.Physics), its Trig, st (kernel.Streams)."""
    phi, g2, delta = prm.phi, prm.g2, prm.delta
    trig = Trig(np.sin(phi), np.cos(phi), np.cos(g2), np.sin(g2), np.sin(phi + g2),
                np.cos(phi + g2), np.sin(delta), np.cos(delta))  # fmt: skip
    return Sources(prm, trig, st)


@inner(error_model="numpy")
def advance_field(G, wrow, level, r0, stream, k0, k1, coef, m, like):
    """The field state G to half level ``level``; returns the first row of the line to read.

    G holds two lines of half-node points, rows [0, n) and [n, 2 n): node level 2j lives in
    line j % 2, so no line is ever copied. Level 0 is drawn afresh (so a repeat is harmless);
    an odd level 2j + 1 draws node level 2j + 2 into the other line, then its m cell centres
    by the bridge into line j % 2 (whose node values are not read again); an even level's
    line was drawn before. Any level but 0 is called once, in order. coef: the field's
    FieldCoefs; normals in the type of ``like``."""
    ax, ay, ab, ac = coef.x, coef.y, coef.b, coef.c
    n = G.shape[0] // 2
    line = n * ((level // 2) % 2)
    if level == 0:
        G[:] = 0.0
        fld.advance_rows(G, wrow, ZERO, ZERO, ZERO, r0, stream, k0, k1, ax, (0.0, 1.0), like)
    elif level % 2 == 1:
        fld.advance_rows(G, wrow, line, n - line, level + 1, r0, stream, k0, k1, ax, ay, like)
        fld.bridge(G, wrow, level, r0, stream, k0, k1, m, ab, ac, line, like)
    return line


@inner(error_model="numpy")
def fill_level(s, w, tc, q, xi, m, level, src, cor, fst, by_nodes):
    """sin(phi), density factor, cap ratio and 1/(1 - sin^2 phi) of the m cells of a level
    (src: Sources; cor: Correlation or None, with fst the fields' states; by_nodes: the
    nodes layout, or None)."""
    prm, trig = src.prm, src.trig
    r0, k0, k1 = src.st
    gphi, grho, wrow = fst
    phi, zphi, zrho = prm.phi, prm.zeta_phi, prm.zeta_rho
    s0, c0 = trig.s0, trig.c0
    parity = level % 2
    if zphi > 0.0:
        if cor is not None and cor.phi:
            coef = FieldCoefs(cor.phi_x, cor.phi_y, cor.phi_b, cor.phi_c)
            line = advance_field(gphi, wrow, level, r0, S_PHI_FIELD, k0, k1, coef, m, xi)
            fld.read(xi, gphi, line + parity, m, 1.0, 0.0)
        else:
            if by_nodes is None:
                fill_uniform(xi[:m], level, r0, S_PHI, k0, k1, 1.0, 0.0)
            else:
                fill_uniform_nodes(xi, m, level, r0, S_PHI, k0, k1, 1.0, 0.0)
        h, sp0, cp0 = phi * zphi, trig.sp0, trig.cp0
        if by_nodes is None:
            for k in range(m):
                rows.friction_row(s, tc, q, xi, k, s0, c0, h, sp0, cp0)
        else:
            nodes.friction(s, tc, q, xi, m, s0, c0, h, sp0, cp0)
    elif level == 0:
        # constant in depth: filled once, both buffers (they alternate)
        s[:] = s0
        tc[:] = pw.cap_ratio(s0, s0 * trig.cg + c0 * trig.sg, c0 * trig.cg - s0 * trig.sg)
        q[:] = 1.0 / (1.0 - s0 * s0)
    if zrho > 0.0:
        if cor is not None and cor.rho:
            coef = FieldCoefs(cor.rho_x, cor.rho_y, cor.rho_b, cor.rho_c)
            line = advance_field(grho, wrow, level, r0, S_RHO_FIELD, k0, k1, coef, m, w)
            fld.read(w, grho, line + parity, m, zrho, 1.0)
        else:
            if by_nodes is None:
                fill_uniform(w[:m], level, r0, S_RHO, k0, k1, zrho, 1.0)
            else:
                fill_uniform_nodes(w, m, level, r0, S_RHO, k0, k1, zrho, 1.0)
    elif level == 0:
        w[:] = 1.0


@inner(error_model="numpy")
def wall_ratios(ws, level, s, tc, kr, src, wall, caps_w, cor, ring):
    """Wall shear ratios of the wall nodes 0 and kr (rows of s, tc) into ws.rl, ws.rr,
    capped, counting caps (src: Sources).

    A correlated wall field (cor.delta) is a state, ws.gw, at half level ws.wl[0]: it is
    moved on to ``level`` here (the store of a level and the step from it both ask for it).
    ``ring`` (a round bin): the wall of a level is one ring, so the right
    wall takes the left wall's draw."""
    rl, rr, xiw, gw, wl = ws
    prm = src.prm
    r0, k0, k1 = src.st
    delta, zdel, br = prm.delta, prm.zeta_delta, prm.branch
    n_real = rl.shape[0]
    sd0, cd0 = src.trig.sd0, src.trig.cd0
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
            # noise.fill_uniform's numbers for the two wall nodes, without its scratch rows
            for r in range(n_real):
                x0, x1, _, _ = philox4x32(ZERO, level, r0 + r, S_DELTA, k0, k1)
                xiw[0, r] = 0.0 + 1.0 * centered_uniform(x0)
                xiw[1, r] = 0.0 + 1.0 * centered_uniform(x1)
        if ring:
            for r in range(n_real):
                xiw[1, r] = xiw[0, r]
    short = short_offsets(delta * zdel)
    for r in range(n_real):
        if zdel > 0.0:
            sdl, cdl = sincos_offset_jit(sd0, cd0, delta * zdel * xiw[0, r], short)
            sdr, cdr = sincos_offset_jit(sd0, cd0, delta * zdel * xiw[1, r], short)
        else:
            sdl, cdl, sdr, cdr = sd0, cd0, sd0, cd0
        a = pw.wall_ratio(s[0, r], sdl, cdl, wall, br)
        b = pw.wall_ratio(s[kr, r], sdr, cdr, wall, br)
        if a > tc[0, r]:
            a = tc[0, r]
            caps_w[r] += 1.0
        if b > tc[kr, r]:
            b = tc[kr, r]
            caps_w[r] += 1.0
        rl[r] = a
        rr[r] = b


@inner(error_model="numpy")
def fill_line(s, w, tc, q, xi, m, level, src, cor, fst, by_nodes, geo):
    """fill_level of the m rows of a level. A round bin's random line (geo not None) is
    drawn and evaluated on its left half and the axis, then mirrored: the numbers of the
    rows drawn are those of a whole line (counter streams)."""
    if geo is None:
        fill_level(s, w, tc, q, xi, m, level, src, cor, fst, by_nodes)
    else:
        fill_level(s, w, tc, q, xi, (m + 1) // 2, level, src, cor, fst, by_nodes)
        rnd.mirror_line(s, w, tc, q, m, src.prm)


@inner()
def field_states(cor, nx, n_real):
    """The states of the correlated cell fields of phi and rho (fields.py: two lines of
    half-node points, the node level and the next; no rows for an effect that is not a
    field). ``cor`` None: no correlated field, and the fields' code is not compiled (numba
    prunes a branch on a None argument before typing)."""
    n_pts = 2 * (4 * ((2 * nx + 1 + 3) // 4))
    n_phi = n_rho = 0
    if cor is not None:
        n_phi = n_pts if cor.phi else 0
        n_rho = n_pts if cor.rho else 0
    return np.zeros((n_phi, n_real)), np.zeros((n_rho, n_real))
