"""A/B speed of the equilibrium kernel between two source trees, measured in one run.

    python benchmarks/kernel_ab.py BEFORE_TREE AFTER_TREE [--rounds 5]

e.g. ``git worktree add /tmp/before HEAD~3`` then ``python benchmarks/kernel_ab.py /tmp/before .``.
Each round runs both trees, their order alternated, each in a fresh process (so a compiled
kernel of one never serves the other): φ30/δ15 Coulomb wall, dx 0.02, deterministic, random
friction, and all three effects random, and the round bin with random friction; 10,000
realizations on two dask threads and one realization on one.
Each figure is the best of 3 marches within a process, then the best over rounds; the ratio
after / before is the thing to read (timings on a shared machine scatter by several %).
Writes data/benchmarks/kernel_ab.json.
"""

from __future__ import annotations

import argparse
import json
import subprocess
import sys
from datetime import UTC, datetime
from pathlib import Path

OUT = Path(__file__).resolve().parents[1] / "data" / "benchmarks" / "kernel_ab.json"

PROBE = r"""
import json, sys, time
sys.path.insert(0, sys.argv[1])
import dask
import numpy as np
from pipeline.equilibrium.problem import build_problem
from pipeline.equilibrium.solver import march

MODES = {"deterministic": (0.0, 0.0), "friction": (0.1, 0.0), "all": (0.1, 0.1)}


def timed(p, n, lv, nd, workers):
    size = -(-n // workers)
    blocks = [range(i, min(i + size, n)) for i in range(0, n, size)]
    t = time.perf_counter()
    tasks = [dask.delayed(march)(p, b, 1, lv, nd, ("sigma_yy",)) for b in blocks]
    dask.compute(*tasks, scheduler="threads", num_workers=workers)
    return time.perf_counter() - t


out = {}
for mode, (z, zr) in MODES.items():
    for n, depth, workers in ((10000, 0.1, 2), (1, 20.0, 1)):
        p = build_problem(
            30, 15, wall="coulomb", dx=0.02, depth=depth, zeta_phi=z, zeta_delta=z, zeta_rho=zr
        )
        lv, nd = np.array([p.n_half]), np.array([p.nx // 2])
        march(p, range(4), 1, lv, nd, ("sigma_yy",))
        sec = min(timed(p, n, lv, nd, workers) for _ in range(3))
        out[f"{mode} R={n}"] = n * (p.nx + 1) * p.n_half / sec
for n, depth, workers in ((10000, 0.1, 2), (1, 20.0, 1)):  # the round bin, random friction
    p = build_problem(30, 15, wall="coulomb", dx=0.02, depth=depth, zeta_phi=0.1,
                      zeta_delta=0.1, geometry="axisymmetric")
    lv, nd = np.array([p.n_half]), np.array([p.nx // 2])
    march(p, range(4), 1, lv, nd, ("sigma_yy",))
    sec = min(timed(p, n, lv, nd, workers) for _ in range(3))
    out[f"round friction R={n}"] = n * (p.nx + 1) * p.n_half / sec
print(json.dumps(out))
"""


def probe(tree: str) -> dict[str, float]:
    res = subprocess.run(
        [sys.executable, "-c", PROBE, str(Path(tree).resolve())],
        capture_output=True,
        text=True,
        check=True,
    )
    return json.loads(res.stdout.strip().splitlines()[-1])


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("before")
    ap.add_argument("after")
    ap.add_argument("--rounds", type=int, default=5)
    args = ap.parse_args()
    runs = {"before": [], "after": []}
    for i in range(args.rounds):
        # the order alternated: the process that runs second meets a warmer machine
        for side in ("before", "after") if i % 2 == 0 else ("after", "before"):
            runs[side].append(probe(getattr(args, side)))
    best = {s: {k: max(r[k] for r in rs) for k in rs[0]} for s, rs in runs.items()}
    rows = []
    for k in best["before"]:
        b, a = best["before"][k], best["after"][k]
        rows.append({"case": k, "before": b, "after": a, "ratio": a / b})
        print(f"{k:22s} before {b:9.3g}/s  after {a:9.3g}/s  after/before {a / b:6.3f}")
    sys.path.insert(0, str(Path(__file__).resolve().parents[1]))
    from pipeline.provenance import machine_line
    from pipeline.studies.targets import tree_commit

    OUT.parent.mkdir(parents=True, exist_ok=True)
    OUT.write_text(
        json.dumps(
            {
                "benchmark": "equilibrium kernel A/B, cell updates per second",
                "date": datetime.now(UTC).strftime("%Y-%m-%d"),
                "machine": machine_line(),
                "before": str(args.before),
                "before_commit": tree_commit(args.before),
                "after": str(args.after),
                "after_commit": tree_commit(args.after),
                "timing": f"best of 3 marches per process, best of {args.rounds} rounds, "
                "the trees' order alternated",
                "rows": rows,
            },
            indent=2,
        )
    )
    print(f"wrote {OUT}")


if __name__ == "__main__":
    main()
