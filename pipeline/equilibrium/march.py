"""The one outer loop of every kernel: a march split into blocks of realizations.

:func:`.kernel.march_block` marches one block in either layout (realizations innermost, the
SIMD axis; nodes innermost, for a few realizations; the plane slot and the round bin in
both), taking the whole outputs and the block's realizations a <= r < e. This
loop, plain Python, hands it its blocks and stops at the first non-finite value.

The loop is not compiled: numba compiles a function together with everything it calls, so
a compiled loop around the block function would compile (and emit machine code for) the
whole march a second time; a call from Python costs microseconds a block.
"""

from __future__ import annotations

from collections.abc import Callable

from . import kernel, kernel_nodes


def _blocks(march_block: Callable, block: int, n_real: int, *args) -> tuple[int, int, int]:
    """March realizations 0 .. n_real - 1 in blocks of ``block``, each by
    ``march_block(*args[:-2], a, e, *args[-2:])`` (args ending in setup, outputs).

    Returns
    -------
    tuple of int
        (realization, half step, node) of the first non-finite value, or (-1, -1, -1).
    """
    head, tail = args[:-2], args[-2:]
    for a in range(0, n_real, block):
        res = march_block(*head, a, min(a + block, n_real), *tail)
        if res[0] >= 0:
            return res
    return -1, -1, -1


def march_realizations(prm, cor, geo, grid, streams, setup, out):
    """The realization layout (:mod:`.kernel`): blocks of kernel.block_size realizations;
    ``geo`` a kernel.Round, or None for the plane slot."""
    block = kernel.block_size(grid.nx + 1)
    n_real = out.caps.shape[0]
    plane = kernel.PLANE if geo is None else None
    args = (prm, cor, plane, geo, kernel.ROWS, None, grid, streams, setup, out)
    return _blocks(kernel.march_block, block, n_real, *args)


def march_nodes(prm, cor, geo, grid, streams, setup, out):
    """The nodes layout (:mod:`.kernel_nodes`): blocks of kernel_nodes.NODES.block;
    ``geo`` as march_realizations'."""
    n_real = out.caps.shape[0]
    plane = kernel.PLANE if geo is None else None
    args = (prm, cor, plane, geo, None, kernel_nodes.NODES, grid, streams, setup, out)
    return _blocks(kernel.march_block, kernel_nodes.NODES.block, n_real, *args)
