"""The random effects of a level, realizations innermost: what the march draws.

The cells' internal friction and density (:func:`fill_level`: sin(phi), the density factor,
the cap ratio and 1/(1 - sin^2 phi) of each node or cell) and the walls' friction
(:func:`wall_ratios`: the wall shear ratio r_w of each wall, capped), each node-wise uniform
noise or a correlated field (:mod:`.fields`), from counter-based streams keyed by (seed,
realization), so that realization r is the same numbers in any block or layout.
"""

from __future__ import annotations

import numpy as np

from ..inner import inner
from . import fields as fld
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
from .noise import fill_uniform, short_offsets, sincos_offset_jit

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


@inner(error_model="numpy")
def advance_field(G, wrow, level, r0, stream, k0, k1, coef, m, like):
    """The field state G to half level ``level``; returns the first row of the line to read.

    G holds two lines of half-node points, rows [0, n) and [n, 2 n): node level 2j lives in
    line j % 2, so no line is ever copied. Level 0 is drawn afresh (so a repeat is harmless);
    an odd level 2j + 1 draws node level 2j + 2 into the other line, then its m cell centres
    by the bridge into line j % 2 (whose node values are not read again); an even level's
    line was drawn before. Any level but 0 is called once, in order. coef = (x, y, b, c):
    Correlation's pairs of the field; normals in the type of ``like``."""
    ax, ay, ab, ac = coef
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
def fill_level(s, w, tc, q, xi, m, level, st, prm, cor, fst):
    """sin(phi), density factor, cap ratio and 1/(1 - sin^2 phi) of the m cells of a level
    (st: Streams of the block; prm: Physics; cor: Correlation or None, with fst the fields'
    states)."""
    r0, k0, k1 = st
    gphi, grho, wrow = fst
    phi, zphi, zrho, g2 = prm.phi, prm.zeta_phi, prm.zeta_rho, prm.g2
    s0, c0 = np.sin(phi), np.cos(phi)
    cg, sg = np.cos(g2), np.sin(g2)
    parity = level % 2
    if zphi > 0.0:
        if cor is not None and cor.phi:
            coef = (cor.phi_x, cor.phi_y, cor.phi_b, cor.phi_c)
            line = advance_field(gphi, wrow, level, r0, S_PHI_FIELD, k0, k1, coef, m, xi)
            fld.read(xi, gphi, line + parity, m, 1.0, 0.0)
        else:
            fill_uniform(xi[:m], level, r0, S_PHI, k0, k1, 1.0, 0.0)
        sp0, cp0 = np.sin(phi + g2), np.cos(phi + g2)
        for k in range(m):
            rows.friction_row(s, tc, q, xi, k, s0, c0, phi * zphi, sp0, cp0)
    elif level == 0:
        # constant in depth: filled once, both buffers (they alternate)
        t0 = pw.cap_ratio(s0, s0 * cg + c0 * sg, c0 * cg - s0 * sg)
        s[:] = s0
        tc[:] = t0
        q[:] = 1.0 / (1.0 - s0 * s0)
    if zrho > 0.0:
        if cor is not None and cor.rho:
            coef = (cor.rho_x, cor.rho_y, cor.rho_b, cor.rho_c)
            line = advance_field(grho, wrow, level, r0, S_RHO_FIELD, k0, k1, coef, m, w)
            fld.read(w, grho, line + parity, m, zrho, 1.0)
        else:
            fill_uniform(w[:m], level, r0, S_RHO, k0, k1, zrho, 1.0)
    elif level == 0:
        w[:] = 1.0


@inner(error_model="numpy")
def wall_ratios(ws, level, s, tc, kl, kr, st, prm, wall, caps_w, cor, ring):
    """Wall shear ratios of the wall nodes kl, kr (rows of s, tc) into ws.rl, ws.rr, capped,
    counting caps.

    A correlated wall field (cor.delta) is a state, ws.gw, at half level ws.wl[0]: it is
    moved on to ``level`` here (the store of a level and the step from it both ask for it).
    ``ring`` (a round bin): the wall of a level is one ring, so the right
    wall takes the left wall's draw."""
    rl, rr, xiw, gw, wl = ws
    r0, k0, k1 = st
    delta, zdel, br = prm.delta, prm.zeta_delta, prm.branch
    n_real = rl.shape[0]
    sd0, cd0 = np.sin(delta), np.cos(delta)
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
            fill_uniform(xiw, level, r0, S_DELTA, k0, k1, 1.0, 0.0)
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
        a = pw.wall_ratio(s[kl, r], sdl, cdl, wall, br)
        b = pw.wall_ratio(s[kr, r], sdr, cdr, wall, br)
        if a > tc[kl, r]:
            a = tc[kl, r]
            caps_w[r] += 1.0
        if b > tc[kr, r]:
            b = tc[kr, r]
            caps_w[r] += 1.0
        rl[r] = a
        rr[r] = b


@inner(error_model="numpy")
def fill_line(s, w, tc, q, xi, m, level, st, prm, cor, fst, geo):
    """fill_level of the m rows of a level. A round bin's random line (geo not None) is
    drawn and evaluated on its left half and the axis, then mirrored: the numbers of the
    rows drawn are those of a whole line (counter streams)."""
    if geo is None:
        fill_level(s, w, tc, q, xi, m, level, st, prm, cor, fst)
    else:
        fill_level(s, w, tc, q, xi, (m + 1) // 2, level, st, prm, cor, fst)
        rnd.mirror_line(s, w, tc, q, m, prm)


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
