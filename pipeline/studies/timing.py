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


def cell_update_rate(p, n_real: int, workers: int = 2) -> float:
    """Cell updates per second of one march of n_real realizations on ``workers`` threads,
    keeping only the centreline of the last level (the kernel's own speed); the layout the
    timed march uses compiled or loaded from the cache first (a warm-up of 4 realizations
    alone would take the nodes layout and leave the other to the first timing)."""
    levels, nodes = np.array([p.n_half]), np.array([p.nx // 2])
    march(p, range(4), 1, levels, nodes, ("sigma_yy",), layout="realizations")
    seconds = march_threads(p, n_real, 1, levels, nodes, ("sigma_yy",), workers)[1]
    return n_real * (p.nx + 1) * p.n_half / seconds
