"""The one outer loop of both kernel layouts: a march split into blocks of realizations.

:mod:`.kernel` (realizations innermost, the SIMD axis) and :mod:`.kernel_nodes` (nodes
innermost, for a few realizations) each march one block; this loop hands them their
columns of the outputs, block by block, and stops at the first non-finite value. One jitted
function with a layout flag rather than the block function as an argument: a numba function
that takes a dispatcher is compiled afresh in every process (its cache never hits).
"""

from __future__ import annotations

import numba

from . import kernel, kernel_nodes

REALIZATIONS, NODES = 0, 1


@numba.njit(cache=True, nogil=True, error_model="numpy")
def march_blocks(layout, prm, cor, grid, streams, setup, out):
    """Advance realizations streams.r0 .. r0+R-1 through grid.n_half half steps in blocks
    (kernel.block_size of them in the realization layout, kernel_nodes.NODE_BLOCK in the
    nodes layout); the arguments are those of either layout's ``_march_block``.

    Returns (realization, half step, node) of the first non-finite value, or (-1, -1, -1).
    """
    n_real = out.caps.shape[0]
    if layout == NODES:
        block = kernel_nodes.NODE_BLOCK
    else:
        block = kernel.block_size(grid.nx + 1)
    for a in range(0, n_real, block):
        part = kernel.outputs_block(out, a, min(a + block, n_real))
        if layout == NODES:
            res = kernel_nodes._march_block(prm, cor, grid, streams, a, setup, part)
        else:
            res = kernel._march_block(prm, cor, grid, streams, a, setup, part)
        if res[0] >= 0:
            return res
    return -1, -1, -1
