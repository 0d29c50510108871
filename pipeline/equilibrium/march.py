"""The one outer loop of every kernel: a march split into blocks of realizations.

:mod:`.kernel` (realizations innermost, the SIMD axis), :mod:`.kernel_nodes` (nodes
innermost, for a few realizations) and :mod:`.kernel_round` (the round bin) each march one
block, a compiled ``march_block(prm, cor, grid, streams, a, e, setup, outputs)`` that takes
the whole outputs and the block's realizations a <= r < e. This loop, plain Python, hands them
their blocks and stops at the first non-finite value.

The loop is not compiled: numba compiles a function together with everything it calls, so
a compiled loop around the block function would compile (and emit machine code for) the
whole march a second time; a call from Python costs microseconds a block.
"""

from __future__ import annotations

from collections.abc import Callable

from . import kernel, kernel_nodes, kernel_round


def _blocks(march_block: Callable, block: int, prm, cor, grid, streams, setup, out):
    """March realizations streams.r0 .. r0+R-1 (R = out.caps.shape[0]) in blocks of
    ``block``, each by ``march_block``.

    Returns
    -------
    tuple of int
        (realization, half step, node) of the first non-finite value, or (-1, -1, -1).
    """
    n_real = out.caps.shape[0]
    for a in range(0, n_real, block):
        res = march_block(prm, cor, grid, streams, a, min(a + block, n_real), setup, out)
        if res[0] >= 0:
            return res
    return -1, -1, -1


def march_realizations(prm, cor, grid, streams, setup, out):
    """The realization layout (:mod:`.kernel`): blocks of kernel.block_size realizations."""
    block = kernel.block_size(grid.nx + 1)
    return _blocks(kernel.march_block, block, prm, cor, grid, streams, setup, out)


def march_nodes(prm, cor, grid, streams, setup, out):
    """The nodes layout (:mod:`.kernel_nodes`): blocks of kernel_nodes.NODE_BLOCK."""
    block = kernel_nodes.NODE_BLOCK
    return _blocks(kernel_nodes.march_block, block, prm, cor, grid, streams, setup, out)


def march_round(prm, cor, grid, streams, setup, out):
    """The round bin (:mod:`.kernel_round`, realizations innermost; it has no nodes-innermost
    form: a few realizations run there too, the same numbers)."""
    block = kernel.block_size(grid.nx + 1)
    return _blocks(kernel_round.march_block, block, prm, cor, grid, streams, setup, out)
