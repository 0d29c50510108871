"""Speed of the q-model: site updates per second (a site of a layer of a realization), random
numbers included, on two dask threads; beside it the bound the random numbers alone set
(the Philox words of uniform q; the gamma draws of Dirichlet q), measured in the same run.

    python benchmarks/bench_qmodel.py [--rounds 3]

Writes data/benchmarks/qmodel.json. Issue #26's floor: 4e8 site updates per second at
L = 256, D = 1000, 1,000 realizations (uniform q, the staggered lattice).
"""

from __future__ import annotations

import argparse
import json
import sys
import time
from datetime import UTC, datetime
from pathlib import Path

import dask
import numpy as np

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

from pipeline.point import resolve  # noqa: E402
from pipeline.provenance import machine_line  # noqa: E402
from pipeline.qmodel import kernel  # noqa: E402
from pipeline.qmodel.problem import MAX_ATTEMPTS, STREAM_Q  # noqa: E402
from pipeline.runs import run_block  # noqa: E402
from pipeline.scene import validate  # noqa: E402

OUT = ROOT / "data" / "benchmarks" / "qmodel.json"
L, D, R = 256, 1000, 1000
CASES = {
    "uniform, N = 2 (the floor's case)": {"neighbours": 2, "q": {"distribution": "uniform"}},
    "uniform, N = 3": {"neighbours": 3, "q": {"distribution": "uniform"}},
    "Dirichlet(2), N = 2": {"neighbours": 2, "q": {"distribution": "dirichlet", "alpha": 2}},
    "fixed q, N = 2 (no random numbers)": {"neighbours": 2, "q": {"distribution": "fixed"}},
}


def scene(case: dict) -> dict:
    return {
        "name": "bench_q",
        "model": "qmodel",
        "lattice": {"width": L, "depth": D, "neighbours": case["neighbours"]},
        "q": case["q"],
        "ensemble": {"realizations": R, "seed": 1},
        "output": {"fields": ["w"], "y": [D / L]},
    }


def two_threads(fn, n: int) -> float:
    half = n // 2
    t = time.perf_counter()
    dask.compute(
        *[dask.delayed(fn)(range(a, a + half)) for a in (0, half)],
        scheduler="threads",
        num_workers=2,
    )
    return time.perf_counter() - t


def words_only(rr: range) -> None:
    """The Philox words uniform q on the staggered lattice draws, and nothing else."""
    b = kernel.block_size(L, 2)
    u = np.empty((L, b))
    for a in range(rr.start, rr.stop, b):
        for layer in range(1, D):
            kernel._fill_words(u, L, layer, a, STREAM_Q, 1, 0)


def gammas_only(rr: range) -> None:
    """One Dirichlet(2) site's gamma draws for every site of every layer (N = 2)."""
    g = _gammas(L, D, rr.start, len(rr))
    return g


@kernel.numba.njit(cache=True, nogil=True)
def _gammas(width, depth, r0, n):
    acc = 0.0
    for layer in range(1, depth):
        for j in range(width):
            for r in range(n):
                for k in range(2):
                    acc += kernel._gamma(2.0, layer, j, r0 + r, STREAM_Q + MAX_ATTEMPTS * k, 1, 0)
    return acc


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--rounds", type=int, default=3)
    args = ap.parse_args()
    rows = []
    for name, case in CASES.items():
        point = resolve(validate(scene(case)))
        point.prepared  # noqa: B018
        run_block(point, range(8))  # compiled
        best = min(
            two_threads(lambda rr, p=point: run_block(resolve(p), rr), R)
            for _ in range(args.rounds)
        )
        rate = L * D * R / best
        rows.append({"case": name, "site_updates_per_s": rate, "seconds": best})
        print(f"{name:38s} {rate:9.3g} site updates/s  ({best:.2f} s)")
    words_only(range(8))
    w = min(two_threads(words_only, R) for _ in range(args.rounds))
    g_n = 100  # the gamma sampler is slow: a tenth of the realizations, scaled
    gammas_only(range(4))
    g = min(two_threads(gammas_only, g_n) for _ in range(args.rounds)) * R / g_n
    bounds = {
        "philox_words_uniform_N2_site_updates_per_s": L * D * R / w,
        "gamma_draws_dirichlet_N2_site_updates_per_s": L * D * R / g,
    }
    print(f"{'bound: the Philox words of uniform q':38s} {bounds[next(iter(bounds))]:9.3g} /s")
    print(f"{'bound: the gamma draws of Dirichlet(2)':38s} {L * D * R / g:9.3g} /s")
    OUT.parent.mkdir(parents=True, exist_ok=True)
    OUT.write_text(
        json.dumps(
            {
                "benchmark": "q-model site updates per second, 2 dask threads",
                "date": datetime.now(UTC).strftime("%Y-%m-%d"),
                "machine": machine_line(),
                "problem": f"L = {L}, D = {D}, {R} realizations, periodic, bottom layer kept",
                "timing": f"best of {args.rounds}",
                "rows": rows,
                "bounds": bounds,
            },
            indent=2,
        )
    )
    print(f"wrote {OUT}")


if __name__ == "__main__":
    main()
