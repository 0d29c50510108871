"""Random fields of the equilibrium problem, drawn from the counter-based streams.

xi at node k of level n of realization r is lane k % 4 of the Philox block with counter
(k // 4, n, r, stream), centred uniform on (-1/2, 1/2). The wall friction of level n uses
node index 0 (left wall) and 1 (right wall) of its own stream.

The random friction angle phi (1 + zeta xi) enters only through its sine (and cosine); since
it varies over a narrow band around phi, sin and cos are evaluated by the angle-addition
formula with Taylor polynomials in the offset h = phi zeta xi (|h| <= 0.8 rad for every
scene the validation admits; truncation error below 1e-11 there), which vectorizes where
a libm call per node would not.
"""

from __future__ import annotations

import numba
import numpy as np

from .. import typed  # noqa: F401  (numba typing of lit)
from ..inner import entry, inner
from ..streams import centered_uniform, philox4x32
from .pointwise import lit


@inner()
def _philox_rows(out, k, block, level, r0, stream, k0, k1, scale, offset):
    # rows k .. k+3 from one block each, no reads: a loop LLVM vectorizes
    for r in range(out.shape[1]):
        x0, x1, x2, x3 = philox4x32(block, level, r0 + r, stream, k0, k1)
        out[k, r] = offset + scale * centered_uniform(x0)
        out[k + 1, r] = offset + scale * centered_uniform(x1)
        out[k + 2, r] = offset + scale * centered_uniform(x2)
        out[k + 3, r] = offset + scale * centered_uniform(x3)


@inner()
def fill_uniform(out, level, r0, stream, k0, k1, scale=1.0, offset=0.0):
    """out[k, r] = offset + scale xi of node k, level ``level``, realization r0 + r.

    The affine map lets a caller that needs 1 + zeta xi (the density factor) write it in
    the same pass. A last block of fewer than four nodes is generated whole into scratch
    rows, so that it too runs in the vectorized loop (a scalar tail cost as much as the
    whole level for the two wall nodes).
    """
    n_nodes, n_real = out.shape
    full = n_nodes - n_nodes % 4
    for kb in range(0, full, 4):
        _philox_rows(out, kb, kb // 4, level, r0, stream, k0, k1, scale, offset)
    if full < n_nodes:
        lanes = np.empty((4, n_real), out.dtype)
        _philox_rows(lanes, np.int64(0), full // 4, level, r0, stream, k0, k1, scale, offset)
        for k in range(full, n_nodes):  # a loop: a slice assignment compiles numpy's error path
            for r in range(n_real):
                out[k, r] = lanes[k - full, r]


@inner()
def fill_uniform_nodes(out, m, level, r0, stream, k0, k1, scale=1.0, offset=0.0):
    """:func:`fill_uniform` into out[:m, r] of realization r0 + r (out: (R, nodes), the
    nodes-innermost kernel): the same blocks of four nodes, so the same numbers."""
    full = m - m % 4
    for r in range(out.shape[1]):
        for kb in range(0, full, 4):
            x0, x1, x2, x3 = philox4x32(kb // 4, level, r0 + r, stream, k0, k1)
            out[kb, r] = offset + scale * centered_uniform(x0)
            out[kb + 1, r] = offset + scale * centered_uniform(x1)
            out[kb + 2, r] = offset + scale * centered_uniform(x2)
            out[kb + 3, r] = offset + scale * centered_uniform(x3)
        if full < m:
            x0, x1, x2, x3 = philox4x32(full // 4, level, r0 + r, stream, k0, k1)
            lanes = (x0, x1, x2, x3)
            for i in range(m - full):
                out[full + i, r] = offset + scale * centered_uniform(lanes[i])


def offset_polys(h):
    """(sin h, cos h) by Taylor polynomials, for |h| <= 0.8 (truncation below 1e-11)."""
    h2 = h * h
    one = lit(1.0, h)
    sin_h = h * (
        one
        + h2
        * (
            lit(-1.0 / 6, h)
            + h2
            * (
                lit(1.0 / 120, h)
                + h2
                * (
                    lit(-1.0 / 5040, h)
                    + h2
                    * (
                        lit(1.0 / 362880, h)
                        + h2 * (lit(-1.0 / 39916800, h) + h2 * lit(1.0 / 6227020800.0, h))
                    )
                )
            )
        )
    )
    cos_h = one + h2 * (
        lit(-0.5, h)
        + h2
        * (
            lit(1.0 / 24, h)
            + h2
            * (
                lit(-1.0 / 720, h)
                + h2
                * (
                    lit(1.0 / 40320, h)
                    + h2 * (lit(-1.0 / 3628800, h) + h2 * lit(1.0 / 479001600.0, h))
                )
            )
        )
    )
    return sin_h, cos_h


_offset_polys = numba.njit(inline="always", cache=True)(offset_polys)


@numba.njit(inline="always", cache=True)
def _offset_polys_short(h):
    """:func:`offset_polys` for |h| <= 0.1 (zeta phi <= 0.2): truncation below 3e-15."""
    h2 = h * h
    one = lit(1.0, h)
    sin_h = h * (
        one + h2 * (lit(-1.0 / 6, h) + h2 * (lit(1.0 / 120, h) + h2 * lit(-1.0 / 5040, h)))
    )
    cos_h = one + h2 * (
        lit(-0.5, h)
        + h2 * (lit(1.0 / 24, h) + h2 * (lit(-1.0 / 720, h) + h2 * lit(1.0 / 40320.0, h)))
    )
    return sin_h, cos_h


def sincos_offset(sin0, cos0, h):
    """(sin(a + h), cos(a + h)) from sin a, cos a and a small offset h, by polynomials."""
    sin_h, cos_h = offset_polys(h)
    return sin0 * cos_h + cos0 * sin_h, cos0 * cos_h - sin0 * sin_h


@numba.njit(inline="always", cache=True)
def short_offsets(h_scale):
    """Whether offsets h = h_scale xi (|xi| <= 1/2) stay within the short polynomials' range."""
    return 0.5 * abs(h_scale) <= 0.1


@numba.njit(inline="always", cache=True)
def _offset_polys_of(h, short):
    if short:
        return _offset_polys_short(h)
    return _offset_polys(h)


@numba.njit(inline="always", cache=True)
def sincos_offset_jit(sin0, cos0, h, short):
    """:func:`sincos_offset` in the kernel; ``short``: from :func:`short_offsets`."""
    sin_h, cos_h = _offset_polys_of(h, short)
    return sin0 * cos_h + cos0 * sin_h, cos0 * cos_h - sin0 * sin_h


@numba.njit(inline="always", cache=True)
def sin_sincos_offset(sin0, cos0, sin1, cos1, h, short):
    """(sin(a + h), sin(b + h), cos(b + h)) from sin, cos of a and of b, one offset h;
    ``short``: from :func:`short_offsets`."""
    sin_h, cos_h = _offset_polys_of(h, short)
    return sin0 * cos_h + cos0 * sin_h, sin1 * cos_h + cos1 * sin_h, cos1 * cos_h - sin1 * sin_h


def uniform_field(
    seed_key: tuple[int, int], level: int, n_nodes: int, r0: int, n_real: int, stream: int
) -> np.ndarray:
    """xi for every node of one level, shape (n_nodes, n_real)."""
    out = np.empty((n_nodes, n_real))
    entry(fill_uniform)(out, level, r0, stream, *seed_key, 1.0, 0.0)
    return out
