"""Correlated random fields of the equilibrium problem, sampled exactly, level by level.

A random effect with a correlation length ell = (ell_x, ell_y) [D] has the relative offset

    u(x, y) = Phi(g(x, y)) - 1/2,    E[g(x, y) g(x', y')] = exp(-|x - x'|/ell_x - |y - y'|/ell_y)

with g a unit-variance Gaussian field and Phi the standard normal CDF, so that u keeps the
paper's uniform marginal on (-1/2, 1/2) and ``zeta`` its meaning, phi (1 + zeta u).

Exact sampling. The scheme reads a level's nodes (x = k dx) on even half steps and its cell
centres (x = (k + 1/2) dx) on odd ones. g is kept on the 2 nx + 1 half-node points
x_i = i dx/2 of the node levels y_2k only, advanced a whole node level at a time:

    G_0 = W_0,    G_2k+2 = rho^2 G_2k + sqrt(1 - rho^4) W_2k+2,    rho = exp(-dy/ell_y)
    W(0) = z_0,   W(i) = rho_x W(i-1) + sqrt(1 - rho_x^2) z_i,    rho_x = exp(-dx/(2 ell_x))

and the cell centres of the half level between are drawn from the exponential bridge,

    H_2k+1 = a (G_2k + G_2k+2) + b V,   a = rho / (1 + rho^2),   b^2 = (1 - rho^2)/(1 + rho^2),

at the centres only, V an AR(1) line at spacing dx (rho_c = exp(-dx/ell_x)) of nx normals
(z independent standard normals throughout). Exact: the separable exponential field is Markov
in y, and the conditional law of one level's points given the two levels around it is the
tensor product of the bridge in y and the field's own correlation in x (docs/fields.md has the
proof). So every point visited has the field's joint law, whatever dx and dy: no
interpolation, O(nodes) memory, 3 nx + 1 normals per 2 nx + 1 points read (the sampler before
drew 2 (2 nx + 1)). ell_y far beyond the depth gives rho -> 1, a -> 1/2, b -> 0, one value per
realization, with no special case. A wall's friction is the 1-D field in y,
G_n = rho G_(n-1) + sqrt(1 - rho^2) z_n per half level, one per wall, the two independent.

Random numbers. z_i of level n, realization r, comes from the Philox block with counter
(i // 4, n, r, stream), Box-Muller on its words (0, 1) and (2, 3): lanes 4b .. 4b+3 are
(rad0 cos a0, rad0 sin a0, rad1 cos a1, rad1 sin a1) with rad = sqrt(-2 log u),
u = (word + 1/2) 2^-32, a = 2 pi ((word + 1/2) 2^-32 - 1/2). 32-bit words bound |z| by
sqrt(66 ln 2) = 6.76 (a normal beyond that has probability 1.4e-11). The wall field uses
block 0: lane 0 the left wall, lane 1 the right.

Everything here vectorizes over realizations: log, sin, cos, exp and Phi are polynomials
(libm calls would be scalar), each checked against numpy/scipy in the tests (the numpy
oracle :mod:`pipeline.equilibrium.reference` uses libm and scipy's ndtr).
"""

from __future__ import annotations

import math

import numba
import numpy as np
from numba.extending import overload

from ..inner import inner
from ..streams import centered_uniform, philox4x32
from ..typed import float_type
from ..vecmath import (
    F32,
    HALF32,
    ONE32,
    SQRT_HALF,
    SQRT_HALF32,
    TWO32,
    exp32,
    exp_neg,
    fma,
    log_unit,
    log_unit32,
    sincos_2pi,
    sincos_2pi32,
)

_jit = numba.njit(inline="always", cache=True, nogil=True, error_model="numpy")
_loop = inner(error_model="numpy")


# Phi(g) - 1/2 is computed to 1e-8 absolute (docs/accuracy.md, "Elementary functions": it
# moves a field's phi by 1e-8 zeta phi, far below any Monte Carlo error). z = |g|/sqrt 2 is
# clamped at 4: erfc(4)/2 = 7.7e-9, so Phi(g) - 1/2 is within that of +-1/2 beyond it.
Z_CLAMP = 4.0
# log erfcx(z) on [0, 4] as P(s), s = z/2 - 1, P(s) = (s + 1) q(s) with q of degree 7: the
# weighted minimax fit (Lawson's iteration, weight erfc(z)/2, the error it makes in Phi) of
# benchmarks/bench_elementary.py, in monomial form. P(-1) = 0, so Phi(0) = 1/2 exactly.
_ERFC_POLY = (
    -1.3649425549783205,
    -0.8362939245691612,
    0.30537130604136464,
    -0.13056883544515974,
    0.056355333740959135,
    -0.034286637594718394,
    -0.01474515793322384,
    -0.024859517996056457,
    -0.0080478424758752,
)


@_jit
def log_erfcx(z):
    """log erfcx(z) for z in [0, 4] (:data:`_ERFC_POLY`, weighted error below 8e-9), by
    Estrin's scheme (a shallower dependency chain than Horner)."""
    s = fma(z, 0.5, -1.0)
    c = _ERFC_POLY
    s2 = s * s
    s4 = s2 * s2
    b0 = fma(fma(c[3], s, c[2]), s2, fma(c[1], s, c[0]))
    b1 = fma(fma(c[7], s, c[6]), s2, fma(c[5], s, c[4]))
    return fma(c[8], s4 * s4, fma(b1, s4, b0))


@_jit
def centered_cdf(g):
    """Phi(g) - 1/2 = sign(g) (1 - erfc(|g|/sqrt 2)) / 2, with erfc(z) = exp(P(z) - z^2),
    P the fit of log erfcx (absolute error below 1e-8 over the whole line)."""
    z = min(abs(g) * SQRT_HALF, Z_CLAMP)
    half = 0.5 - 0.5 * exp_neg(log_erfcx(z) - z * z)
    # the sign as a factor, not a conditional expression: the same bits, and no branch
    # variable for numba's IR inlining to trip over (the field loops inline this twice)
    return (np.float64(g >= 0.0) * 2.0 - 1.0) * half


@_jit
def normal4(block, level, rr, stream, k0, k1):
    """Four independent standard normals of Philox block (block, level, rr, stream)."""
    x0, x1, x2, x3 = philox4x32(block, level, rr, stream, k0, k1)
    rad0 = np.sqrt(-2.0 * log_unit(centered_uniform(x0) + 0.5))
    rad1 = np.sqrt(-2.0 * log_unit(centered_uniform(x2) + 0.5))
    s0, c0 = sincos_2pi(centered_uniform(x1))
    s1, c1 = sincos_2pi(centered_uniform(x3))
    return rad0 * c0, rad0 * s0, rad1 * c1, rad1 * s1


# --- single precision (grid.precision = float32) ---------------------------------------------
# The normals and Phi of a float32 run are computed in float32 (twice the vector lanes,
# about half the terms); the field states G and the AR(1) recursions stay in float64 (rho_y
# is within 1e-5 of 1 at large ell, where float32 would misplace 1 - rho_y by 0.6%).
# Accuracy (tests): log and sin/cos within 3e-7 relative/absolute, Phi - 1/2 within 1.5e-7
# absolute. The uniforms are the float64 twin's, rounded, so a float32 realization draws its
# float64 twin's normals to within float32 rounding.

# Abramowitz & Stegun 7.1.26 (Hastings): erf z = 1 - t P(t) exp(-z^2), t = 1/(1 + p z),
# |error| <= 1.5e-7 for z >= 0
_AS_P32 = F32(0.3275911)
_AS32 = tuple(F32(c) for c in (0.254829592, -0.284496736, 1.421413741, -1.453152027, 1.061405429))


@_jit
def centered_cdf32(g):
    """Phi(g) - 1/2 in float32 (absolute error below 1.5e-7): erf(|g|/sqrt 2)/2 by
    Abramowitz & Stegun 7.1.26, the sign of g."""
    z = abs(g) * SQRT_HALF32
    t = ONE32 / fma(_AS_P32, z, ONE32)
    a = _AS32
    p = fma(fma(fma(fma(a[4], t, a[3]), t, a[2]), t, a[1]), t, a[0]) * t
    half = HALF32 - HALF32 * p * exp32(-(z * z))
    return (F32(g >= F32(0.0)) * TWO32 - ONE32) * half


@_jit
def normal4_32(block, level, rr, stream, k0, k1):
    """:func:`normal4` in float32 arithmetic, from the same words (uniforms rounded)."""
    x0, x1, x2, x3 = philox4x32(block, level, rr, stream, k0, k1)
    rad0 = np.sqrt(F32(-2.0) * log_unit32(F32(centered_uniform(x0) + 0.5)))
    rad1 = np.sqrt(F32(-2.0) * log_unit32(F32(centered_uniform(x2) + 0.5)))
    s0, c0 = sincos_2pi32(F32(centered_uniform(x1)))
    s1, c1 = sincos_2pi32(F32(centered_uniform(x3)))
    return rad0 * c0, rad0 * s0, rad1 * c1, rad1 * s1


def normal4_of(block, level, rr, stream, k0, k1, like):
    """:func:`normal4`, or :func:`normal4_32` when ``like`` (an array or scalar of the
    compute type) is float32: chosen when numba compiles the caller."""
    return normal4(block, level, rr, stream, k0, k1)


def centered_cdf_of(g, like):
    """:func:`centered_cdf`, or :func:`centered_cdf32` of float32(g) when ``like`` is
    float32."""
    return centered_cdf(g)


def _is_f32(like) -> bool:
    return float_type(like) is np.float32


@overload(normal4_of, inline="always")
def _ov_normal4_of(block, level, rr, stream, k0, k1, like):
    fn = normal4_32 if _is_f32(like) else normal4

    def impl(block, level, rr, stream, k0, k1, like):
        return fn(block, level, rr, stream, k0, k1)

    return impl


@overload(centered_cdf_of, inline="always")
def _ov_centered_cdf_of(g, like):
    if _is_f32(like):

        def impl32(g, like):
            return centered_cdf32(F32(g))

        return impl32

    def impl(g, like):
        return centered_cdf(g)

    return impl


def ar1(spacing: float, ell: float) -> tuple[float, float]:
    """(rho, sqrt(1 - rho^2)) of an exponential correlation exp(-h/ell) at spacing h; the
    second by expm1, so that ell far beyond h keeps its digits."""
    return math.exp(-spacing / ell), math.sqrt(-math.expm1(-2.0 * spacing / ell))


def n_points(nx: int) -> int:
    """Rows of one line of the field state: the 2 nx + 1 half-node points, rounded up to
    whole blocks (the state holds two lines: the node level read now and the next)."""
    return 4 * ((2 * nx + 1 + 3) // 4)


def bridge_coefficients(dy: float, ell: float) -> tuple[tuple[float, float], tuple[float, float]]:
    """((rho^2, sqrt(1 - rho^4)), (a, b)) of a field with ell_y = ``ell`` for half steps dy:
    the step between node levels (2 dy) and the bridge of the half level between them,
    rho = exp(-dy / ell), a = rho / (1 + rho^2), b = sqrt((1 - rho^2) / (1 + rho^2)) (by
    expm1, so that ell far beyond dy keeps its digits)."""
    rho = math.exp(-dy / ell)
    one_m = -math.expm1(-2.0 * dy / ell)  # 1 - rho^2
    node = (rho * rho, math.sqrt(-math.expm1(-4.0 * dy / ell)))
    return node, (rho / (1.0 + rho * rho), math.sqrt(one_m / (1.0 + rho * rho)))


@_loop
def advance_rows(G, Z, src, dst, level, r0, stream, k0, k1, ax, ay, like):
    """G[dst + i] <- ry G[src + i] + sy W_i, i < n = G.shape[0] // 2: one line of the field
    at the half-node points from another, W the line's AR(1) in x, ax = (rx, sx), from the
    normals of counter ``level``; ay = (ry, sy), (0, 1) with G[src:] zero for the first line.

    G : (2 n, R), rows [0, n) the line read now, [n, 2 n) the next node level; Z : (5, R)
    scratch, the block's normals and (row 4) the line's AR(1) W; ``like``: anything of the
    compute type. In float32 the normals are made in float32 (:func:`normal4_32`) into a
    float32 scratch of their own, so that their loop is all float32 (twice the lanes); the
    recursion stays in float64. The normals are made in a loop of their own: fused with the
    recursion the loop runs slower (docs/performance-history.md).
    """
    rx, sx = ax
    ry, sy = ay
    n_real = G.shape[1]
    n = G.shape[0] // 2
    N = normal_scratch(Z, like)
    for b in range(n // 4):
        i = 4 * b
        normals_of(N, b, level, r0, stream, k0, k1)
        if b == 0:
            for r in range(n_real):
                Z[4, r] = np.float64(N[0, r])
                G[dst, r] = fma(ry, G[src, r], sy * np.float64(N[0, r]))
        else:
            for r in range(n_real):
                w = fma(rx, Z[4, r], sx * np.float64(N[0, r]))
                Z[4, r] = w
                G[dst + i, r] = fma(ry, G[src + i, r], sy * w)
        for r in range(n_real):
            w = fma(rx, Z[4, r], sx * np.float64(N[1, r]))
            G[dst + i + 1, r] = fma(ry, G[src + i + 1, r], sy * w)
            w = fma(rx, w, sx * np.float64(N[2, r]))
            G[dst + i + 2, r] = fma(ry, G[src + i + 2, r], sy * w)
            w = fma(rx, w, sx * np.float64(N[3, r]))
            G[dst + i + 3, r] = fma(ry, G[src + i + 3, r], sy * w)
            Z[4, r] = w


@_loop
def bridge(G, Z, level, r0, stream, k0, k1, m, ab, ac, above, like):
    """The cell centres of the half level between two node levels, from the exponential
    bridge: G[u + 2i + 1] <- a (G[u + 2i + 1] + G[d + 2i + 1]) + b V_i for the m centres,
    u = ``above`` the first row of the node level above (0 or n), d the other line's (the
    level below), ab = (a, b), and V the centres' AR(1) line in x, ac = (rx, sx) at spacing
    dx, from the normals of counter ``level`` (docs/fields.md: exact, since the separable
    exponential field is Markov in y and its conditional law is a tensor product)."""
    a, bb = ab
    rx, sx = ac
    n_real = G.shape[1]
    n = G.shape[0] // 2
    below = n - above
    N = normal_scratch(Z, like)
    for blk in range((m + 3) // 4):
        normals_of(N, blk, level, r0, stream, k0, k1)
        for lane in range(4):
            i = 4 * blk + lane
            if i >= m:
                break
            row = above + 2 * i + 1
            for r in range(n_real):
                z = np.float64(N[lane, r])
                v = z if i == 0 else fma(rx, Z[4, r], sx * z)
                Z[4, r] = v
                G[row, r] = fma(a, G[row, r] + G[below + 2 * i + 1, r], bb * v)


@_loop
def read(out, G, parity, m, scale, offset):
    """out[k, r] = offset + scale (Phi(G[2k + parity, r]) - 1/2) for the m rows of a level
    (parity 0: nodes, 1: cell centres; plus the first row of the line read, which is even);
    Phi in out's type (:func:`read64`, :func:`read32`)."""
    read_of(out, G, parity, m, scale, offset)


@_loop
def read64(out, G, parity, m, scale, offset):
    for k in range(m):
        i = 2 * k + parity
        for r in range(out.shape[1]):
            out[k, r] = fma(scale, centered_cdf(G[i, r]), offset)


@_loop
def read32(out, G, parity, m, scale, offset):
    """:func:`read64` in float32: a row of G rounded into a scratch first, so that the loop
    of Phi is all float32 (twice the lanes)."""
    sc, of = F32(scale), F32(offset)
    g = np.empty(out.shape[1], np.float32)
    for k in range(m):
        i = 2 * k + parity
        for r in range(out.shape[1]):
            g[r] = F32(G[i, r])
        for r in range(out.shape[1]):
            out[k, r] = fma(sc, centered_cdf32(g[r]), of)


@_loop
def normals64(N, b, level, r0, stream, k0, k1):
    """N[0:4] <- the four normals of Philox block b of every realization: :func:`normal4`'s
    numbers, its uniforms made in a loop of their own first (into the same rows), then
    Box-Muller: two loops are faster than the one (docs/fields.md, "Cost")."""
    n_real = N.shape[1]
    for r in range(n_real):
        x0, x1, x2, x3 = philox4x32(b, level, r0 + r, stream, k0, k1)
        N[0, r] = centered_uniform(x0) + 0.5
        N[1, r] = centered_uniform(x1)
        N[2, r] = centered_uniform(x2) + 0.5
        N[3, r] = centered_uniform(x3)
    for r in range(n_real):
        rad0 = np.sqrt(-2.0 * log_unit(N[0, r]))
        rad1 = np.sqrt(-2.0 * log_unit(N[2, r]))
        s0, c0 = sincos_2pi(N[1, r])
        s1, c1 = sincos_2pi(N[3, r])
        N[0, r], N[1, r], N[2, r], N[3, r] = rad0 * c0, rad0 * s0, rad1 * c1, rad1 * s1


@_loop
def normals32(N, b, level, r0, stream, k0, k1):
    """:func:`normals64` in float32, N (8, R): the uniforms (rows 4-7, the float64 twin's
    rounded) in one loop with the 64-bit products of Philox, then Box-Muller in a loop
    that is all float32, twice the lanes."""
    n_real = N.shape[1]
    for r in range(n_real):
        x0, x1, x2, x3 = philox4x32(b, level, r0 + r, stream, k0, k1)
        N[4, r] = F32(centered_uniform(x0) + 0.5)
        N[5, r] = F32(centered_uniform(x1))
        N[6, r] = F32(centered_uniform(x2) + 0.5)
        N[7, r] = F32(centered_uniform(x3))
    for r in range(n_real):
        rad0 = np.sqrt(F32(-2.0) * log_unit32(N[4, r]))
        rad1 = np.sqrt(F32(-2.0) * log_unit32(N[6, r]))
        s0, c0 = sincos_2pi32(N[5, r])
        s1, c1 = sincos_2pi32(N[7, r])
        N[0, r], N[1, r], N[2, r], N[3, r] = rad0 * c0, rad0 * s0, rad1 * c1, rad1 * s1


def normal_scratch(Z, like):
    """Where :func:`advance` makes its normals: Z's rows 0-3 in float64, a float32 array
    of its own in float32 (with room for the uniforms)."""
    return Z


@overload(normal_scratch)
def _ov_normal_scratch(Z, like):
    if _is_f32(like):
        return lambda Z, like: np.empty((8, Z.shape[1]), np.float32)
    return lambda Z, like: Z


def normals_of(N, b, level, r0, stream, k0, k1):
    """:func:`normals64` or :func:`normals32`, by the type of ``N``."""
    return normals64(N, b, level, r0, stream, k0, k1)


@overload(normals_of)
def _ov_normals_of(N, b, level, r0, stream, k0, k1):
    fn = normals32 if _is_f32(N) else normals64
    return lambda N, b, level, r0, stream, k0, k1: fn(N, b, level, r0, stream, k0, k1)


def read_of(out, G, parity, m, scale, offset):
    """:func:`read64` or :func:`read32`, by the type of ``out``."""
    return read64(out, G, parity, m, scale, offset)


@overload(read_of)
def _ov_read_of(out, G, parity, m, scale, offset):
    fn = read32 if _is_f32(out) else read64
    return lambda out, G, parity, m, scale, offset: fn(out, G, parity, m, scale, offset)


@_loop
def advance_walls(gw, level, r0, stream, k0, k1, ry, sy, like):
    """The two walls' fields, gw (2, R): one half level on (ry = 0, sy = 1: the first);
    normals in the type of ``like``."""
    for r in range(gw.shape[1]):
        z0, z1, _, _ = normal4_of(0, level, r0 + r, stream, k0, k1, like)
        gw[0, r] = fma(ry, gw[0, r], sy * z0)
        gw[1, r] = fma(ry, gw[1, r], sy * z1)


@_loop
def read_walls(xiw, gw):
    for r in range(gw.shape[1]):
        xiw[0, r] = centered_cdf_of(gw[0, r], xiw)
        xiw[1, r] = centered_cdf_of(gw[1, r], xiw)


# --- numpy forms, for the oracle and the tests --------------------------------------------


@numba.njit(cache=True)
def _cdf_array(g, out):
    for i in range(g.size):
        out.flat[i] = centered_cdf(g.flat[i])


def centered_cdf_array(g: np.ndarray) -> np.ndarray:
    """:func:`centered_cdf` of an array (for tests)."""
    g = np.ascontiguousarray(g, dtype=float)
    out = np.empty_like(g)
    _cdf_array(g, out)
    return out
