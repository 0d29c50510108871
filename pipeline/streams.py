"""Counter-based random streams: Philox4x32-10, addressable by (seed, realization, position).

Every random number a run draws is a pure function of the scene seed and its place:

    key     = (seed mod 2^32, seed >> 32)
    counter = (c0, c1, realization, stream)

where ``stream`` names the effect (so switching one effect on never shifts another's
numbers) and (c0, c1) the position in the grid: (step pair, 0) for the Janssen SDE,
(node block, level) for the equilibrium problem. Realization r therefore gets the same
numbers whatever the chunking, the number of workers, or which outputs are kept, and a
kernel batched over realizations can generate them in its innermost, vectorizable loop.

Philox4x32-10 (Salmon et al., SC'11) is the generator of Random123, cuRAND and JAX; the
implementation is checked bit for bit against the Random123 known-answer vectors in the
tests. numpy's own Philox is the 4x64 variant, whose 64x64->128 bit products do not
vectorize in numba, hence this small kernel.
"""

from __future__ import annotations

import numba
import numpy as np

from . import typed  # noqa: F401  (numba typing of lit)
from .precision import lit

# Stream identifiers (one per independent source of randomness) belong to the models that
# draw them: pipeline.janssen.sde (the SDE noise terms), pipeline.equilibrium.effects (one
# node-wise and one field stream per random effect). Within a model they are distinct.

STREAM_SCHEME = "philox4x32-10; key=(seed lo32, seed hi32); counter=(c0, c1, realization, stream)"

_M0 = np.uint64(0xD2511F53)
_M1 = np.uint64(0xCD9E8D57)
_W0 = np.uint64(0x9E3779B9)
_W1 = np.uint64(0xBB67AE85)
_MASK = np.uint64(0xFFFFFFFF)
_S32 = np.uint64(32)


@numba.njit(inline="always", cache=True)
def philox4x32(c0, c1, c2, c3, k0, k1):
    """Ten Philox rounds on a 128-bit counter with a 64-bit key; returns four uint32 values
    (held in uint64). Every word is masked to 32 bits, so the products are 32 x 32 -> 64-bit
    multiplies that vectorize."""
    c0 = np.uint64(c0) & _MASK
    c1 = np.uint64(c1) & _MASK
    c2 = np.uint64(c2) & _MASK
    c3 = np.uint64(c3) & _MASK
    k0 = np.uint64(k0) & _MASK
    k1 = np.uint64(k1) & _MASK
    for i in range(10):
        if i > 0:
            k0 = (k0 + _W0) & _MASK
            k1 = (k1 + _W1) & _MASK
        p0 = _M0 * c0
        p1 = _M1 * c2
        n0 = (p1 >> _S32) ^ c1 ^ k0
        n2 = (p0 >> _S32) ^ c3 ^ k1
        c1 = p1 & _MASK
        c3 = p0 & _MASK
        c0 = n0
        c2 = n2
    return c0, c1, c2, c3


@numba.njit(inline="always", cache=True)
def centered_uniform(x):
    """uint32 -> a uniform number in (-1/2, 1/2) on the grid (k + 1/2) 2^-32 - 1/2.

    Shifted to a signed 32-bit integer first: int32 -> float64 converts in vector registers
    on AVX2, uint64 -> float64 does not. The result is exact either way.
    """
    v = np.int32(np.int64(x) - 2147483648)
    return (np.float64(v) + 0.5) * 2.3283064365386963e-10


@numba.njit(inline="always", cache=True)
def _open_unit(hi, lo):
    """Two uint32 -> a 53-bit uniform number in (0, 1]."""
    bits = (np.uint64(hi) << np.uint64(21)) ^ np.uint64(lo >> np.uint32(11))
    return (np.float64(bits & np.uint64(0x1FFFFFFFFFFFFF)) + 1.0) * 1.1102230246251565e-16


@numba.njit(inline="always", cache=True)
def normal_pair_of(c0, c1, c2, c3, k0, k1, like):
    """Two independent standard normals from one Philox block (Box-Muller), in the floating
    type of ``like`` (grid.precision): the two uniforms are made in double and rounded,
    the logarithm and the angle taken in that type."""
    x0, x1, x2, x3 = philox4x32(c0, c1, c2, c3, k0, k1)
    u1 = lit(_open_unit(x0, x1), like)
    u2 = lit(_open_unit(x2, x3), like)
    rad = np.sqrt(lit(-2.0, like) * np.log(u1))
    ang = lit(6.283185307179586, like) * u2
    return rad * np.cos(ang), rad * np.sin(ang)


@numba.njit(inline="always", cache=True)
def normal_pair(c0, c1, c2, c3, k0, k1):
    """Two independent standard normals from one Philox block (Box-Muller), float64."""
    return normal_pair_of(c0, c1, c2, c3, k0, k1, 0.0)


def split_seed(seed: int) -> tuple[int, int]:
    """The Philox key (lo32, hi32) of a 64-bit scene seed."""
    if not 0 <= seed < 2**64:
        raise ValueError(f"seed = {seed!r}: must be an integer in [0, 2^64)")
    return seed & 0xFFFFFFFF, seed >> 32


@numba.njit(cache=True)
def _normals(out, k0, k1, r0, stream):
    n_real, n = out.shape
    for r in range(n_real):
        for j in range(0, n, 2):
            z0, z1 = normal_pair(j // 2, 0, r0 + r, stream, k0, k1)
            out[r, j] = z0
            if j + 1 < n:
                out[r, j + 1] = z1


def normals(seed: int, realizations: range, n: int, stream: int) -> np.ndarray:
    """The first ``n`` standard normals of ``stream`` for each realization, shape (R, n).

    This is the sequence the Janssen SDE kernel consumes (normal j of realization r drives
    its j-th base step), exposed for convergence studies and tests.
    """
    k0, k1 = split_seed(seed)
    out = np.empty((len(realizations), n))
    if realizations.step != 1:
        raise ValueError("realizations must be a contiguous range")
    _normals(out, k0, k1, realizations.start, stream)
    return out


@numba.njit(cache=True)
def _raw(c0, c1, c2, c3, k0, k1):
    return philox4x32(c0, c1, c2, c3, k0, k1)


def philox_block(counter: tuple[int, int, int, int], key: tuple[int, int]) -> tuple[int, ...]:
    """One Philox4x32-10 output block as Python ints (for tests and inspection)."""
    return tuple(int(v) for v in _raw(*counter, *key))
