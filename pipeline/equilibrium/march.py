"""The one outer loop of both kernel layouts: a march split into blocks of realizations.

:mod:`.kernel` (realizations innermost, the SIMD axis) and :mod:`.kernel_nodes` (nodes
innermost, for a few realizations) each march one block; this loop hands them their
columns of the outputs, block by block, and stops at the first non-finite value.

The layout is a compile-time constant (``numba.literally``; :func:`march_realizations` and
:func:`march_nodes` pass it) and :func:`_block` resolves to one layout's block function when
it is typed, so a run compiles (and caches) the layout it uses and not the other. Three
simpler forms would not do: a numba function that takes the block function as an argument is
compiled afresh in every process (its cache never hits); a branch on a run-time flag types,
and so compiles, both layouts; and the literal passed from Python re-enters numba's literal
dispatch on every call (R = 1 marches ran at 0.3 of their speed).
"""

from __future__ import annotations

import numba
from numba.core import types
from numba.extending import overload

from . import kernel, kernel_nodes, kernel_round

REALIZATIONS, NODES, ROUND = 0, 1, 2


def _block(layout, prm, cor, grid, streams, r_off, setup, out):  # pragma: no cover
    """One block of the march in ``layout`` (resolved at typing time: :func:`_ov_block`)."""
    raise NotImplementedError("compiled only")


@overload(_block)
def _ov_block(layout, prm, cor, grid, streams, r_off, setup, out):
    if not isinstance(layout, types.IntegerLiteral):
        return None
    if layout.literal_value == NODES:
        return lambda layout, prm, cor, grid, streams, r_off, setup, out: kernel_nodes._march_block(
            prm, cor, grid, streams, r_off, setup, out
        )
    if layout.literal_value == ROUND:
        return lambda layout, prm, cor, grid, streams, r_off, setup, out: kernel_round._march_block(
            prm, cor, grid, streams, r_off, setup, out
        )
    return lambda layout, prm, cor, grid, streams, r_off, setup, out: kernel._march_block(
        prm, cor, grid, streams, r_off, setup, out
    )


def _block_rows(layout, nx):  # pragma: no cover
    """Realizations a block of ``layout`` marches (resolved at typing time)."""
    raise NotImplementedError("compiled only")


@overload(_block_rows)
def _ov_block_rows(layout, nx):
    if not isinstance(layout, types.IntegerLiteral):
        return None
    if layout.literal_value == NODES:
        return lambda layout, nx: kernel_nodes.NODE_BLOCK
    if layout.literal_value == ROUND:
        return lambda layout, nx: kernel.block_size(nx + 1)
    return lambda layout, nx: kernel.block_size(nx + 1)


@numba.njit(cache=True, nogil=True, error_model="numpy")
def march_blocks(layout, prm, cor, grid, streams, setup, out):
    """Advance realizations streams.r0 .. r0+R-1 through grid.n_half half steps in blocks
    (kernel.block_size of them in the realization layout, kernel_nodes.NODE_BLOCK in the
    nodes layout); the arguments are those of either layout's ``_march_block``.

    Returns (realization, half step, node) of the first non-finite value, or (-1, -1, -1).
    """
    numba.literally(layout)  # a constant at every call site below: typed as a literal there
    n_real = out.caps.shape[0]
    block = _block_rows(layout, grid.nx)
    for a in range(0, n_real, block):
        part = kernel.outputs_block(out, a, min(a + block, n_real))
        res = _block(layout, prm, cor, grid, streams, a, setup, part)
        if res[0] >= 0:
            return res
    return -1, -1, -1


# The entry points, one a layout: a call from Python with the layout as an argument would go
# through numba's literal dispatch on every call (slow); from here it is a constant.


@numba.njit(cache=True, nogil=True, error_model="numpy")
def march_realizations(prm, cor, grid, streams, setup, out):
    """:func:`march_blocks` in the realization layout (:mod:`.kernel`)."""
    return march_blocks(REALIZATIONS, prm, cor, grid, streams, setup, out)


@numba.njit(cache=True, nogil=True, error_model="numpy")
def march_nodes(prm, cor, grid, streams, setup, out):
    """:func:`march_blocks` in the nodes layout (:mod:`.kernel_nodes`)."""
    return march_blocks(NODES, prm, cor, grid, streams, setup, out)


@numba.njit(cache=True, nogil=True, error_model="numpy")
def march_round(prm, cor, grid, streams, setup, out):
    """:func:`march_blocks` of the round bin (:mod:`.kernel_round`, realizations innermost;
    it has no nodes-innermost form: a few realizations run there too, the same numbers)."""
    return march_blocks(ROUND, prm, cor, grid, streams, setup, out)
