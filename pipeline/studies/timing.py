"""March a problem's realizations on both cores, as an ensemble does, and time it.

Shared by the benchmark scripts; the realizations are split into one contiguous block per
dask thread (the kernel releases the GIL).
"""

from __future__ import annotations

import time

import dask
import numpy as np

from ..equilibrium.solver import march
from ..runs import chunks


def march_threads(
    p,
    n_real: int,
    seed: int,
    levels: np.ndarray,
    nodes: np.ndarray,
    fields: tuple[str, ...],
    workers: int = 2,
) -> tuple[list[dict], float]:
    """The kernel's output per block and the wall-clock seconds of the whole march."""
    blocks = chunks(n_real, -(-n_real // workers))
    tasks = [dask.delayed(march)(p, b, seed, levels, nodes, fields) for b in blocks]
    t = time.perf_counter()
    parts = dask.compute(*tasks, scheduler="threads", num_workers=workers)
    return list(parts), time.perf_counter() - t
