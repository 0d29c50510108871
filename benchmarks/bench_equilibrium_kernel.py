"""Cell updates per second of the equilibrium kernel beside the plain-numpy reference.

    python benchmarks/bench_equilibrium_kernel.py [--quick]

A cell update is one node (or cell) of one realization advanced by one half step, so a run
does realizations x (nx + 1) x n_half of them. The kernel runs on both cores as two dask
threaded tasks (it releases the GIL); the numpy reference runs in the same process on the
same problems, so the ratio is the thing to read (timings on a shared machine are noisy).
Writes data/benchmarks/equilibrium_kernel.json.
"""

from __future__ import annotations

import argparse
import json
import time
from datetime import UTC, datetime
from pathlib import Path

import numpy as np

from pipeline.equilibrium import reference
from pipeline.equilibrium.problem import build_problem
from pipeline.equilibrium.solver import march
from pipeline.provenance import machine_line
from pipeline.studies.timing import march_threads

OUT = Path(__file__).resolve().parents[1] / "data" / "benchmarks" / "equilibrium_kernel.json"


# which effects are random: none; internal and wall friction (the paper's); all three
MODES = {"deterministic": (0.0, 0.0), "friction": (0.1, 0.0), "all": (0.1, 0.1)}


def problem(mode: str, depth: float):
    z, zr = MODES[mode]
    return build_problem(
        30, 15, wall="coulomb", dx=0.02, depth=depth, zeta_phi=z, zeta_delta=z, zeta_rho=zr
    )


REPEAT = 3  # each timing is the best of this many runs (as timeit does): the least disturbed


def kernel_rate(p, n_real: int, workers: int = 2) -> float:
    levels, nodes = np.array([p.n_half]), np.array([p.nx // 2])
    march(p, range(min(n_real, 4)), 1, levels, nodes, ("sigma_yy",))  # compile / warm cache
    seconds = min(
        march_threads(p, n_real, 1, levels, nodes, ("sigma_yy",), workers)[1] for _ in range(REPEAT)
    )
    return n_real * (p.nx + 1) * p.n_half / seconds


def numpy_rate(p, n_real: int) -> float:
    best = np.inf
    for _ in range(REPEAT):
        t = time.perf_counter()
        reference.march(p, n_real, seed=1, keep=[p.n_half])
        best = min(best, time.perf_counter() - t)
    return n_real * (p.nx + 1) * p.n_half / best


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--quick", action="store_true", help="smaller problems (a smoke run)")
    args = ap.parse_args()
    scale = 0.2 if args.quick else 1.0
    # depth per case so that each timing lasts about a second
    cases = [(1, 20.0), (100, 2.0), (10000, 0.1)]
    rows = []
    for mode in MODES:
        for n_real, depth in cases:
            p = problem(mode, depth * scale)
            k = kernel_rate(p, n_real)
            k1 = kernel_rate(p, n_real, workers=1)
            pn = problem(mode, min(depth * scale, 0.05 if n_real >= 100 else 1.0))
            n = numpy_rate(pn, n_real)
            rows.append(
                {
                    "random": mode,
                    "realizations": n_real,
                    "nodes": p.nx + 1,
                    "half_steps": p.n_half,
                    "kernel_2_workers": k,
                    "kernel_1_worker": k1,
                    "numpy_reference": n,
                    "speedup_vs_numpy": k / n,
                }
            )
            print(
                f"{mode:13s} R={n_real:6d}  kernel 2 workers "
                f"{k:9.3g}/s  1 worker {k1:9.3g}/s  numpy {n:9.3g}/s  ratio {k / n:6.1f}"
            )
    OUT.parent.mkdir(parents=True, exist_ok=True)
    record = {
        "benchmark": "equilibrium kernel cell updates per second",
        "date": datetime.now(UTC).strftime("%Y-%m-%d"),
        "machine": machine_line(),
        "timing": f"best of {REPEAT} runs, kernel and numpy alike",
        "problem": "phi 30, delta 15, coulomb wall, dx 0.02, NT minmod, coefficient coupling; "
        "friction: zeta 0.1 on internal and wall friction; all: and on the density",
        "rows": rows,
    }
    OUT.write_text(json.dumps(record, indent=2))
    print(f"wrote {OUT}")


if __name__ == "__main__":
    main()
