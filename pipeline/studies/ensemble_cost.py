"""How the cost of an equilibrium ensemble grows with realizations, depth and 1/dx.

    binstress study ensemble-cost [--quick]

Coulomb wall, phi 30 / delta 15, zeta 0.1 on internal and wall friction, cfl 0.45, the
centerline kept at every level. Each sweep varies one of realizations R, depth Y and 1/dx
about a base point and fits the exponent of seconds ~ R^a Y^b dx^-c (expected a = b = 1,
c = 2: dy ~ dx, so the cells of a run grow like Y / dx^2). Timed on both cores (two dask
threads, as an ensemble runs). Writes data/benchmarks/ensemble_cost.json.
"""

from __future__ import annotations

import json
from datetime import UTC, datetime
from pathlib import Path

import numpy as np

from ..equilibrium.problem import build_problem
from ..equilibrium.solver import march
from ..provenance import machine_line
from . import options
from .timing import march_threads

NAME = "ensemble-cost"

OUT = Path("data") / "benchmarks" / "ensemble_cost.json"
BASE = {"realizations": 512, "depth": 10.0, "nx": 50}


def seconds(n_real: int, depth: float, nx: int) -> tuple[float, int]:
    p = build_problem(30, 15, dx=1 / nx, depth=depth, cfl=0.45, zeta_phi=0.1, zeta_delta=0.1)
    keep, nodes = np.arange(0, p.n_half + 1, 2), np.array([nx // 2])
    march(p, range(2), 1, keep[:2], nodes, ("sigma_yy",))  # compile / warm
    _, sec = march_threads(p, n_real, 1, keep, nodes, ("sigma_yy",))
    return sec, n_real * (nx + 1) * p.n_half


def main(argv: list[str] | None = None) -> None:
    ap = options.parser(NAME)
    ap.add_argument("--quick", action="store_true", help="small sweeps (a smoke run)")
    args = ap.parse_args(argv)
    f = 0.1 if args.quick else 1.0
    sweeps = {
        "realizations": [64, 256, 1024, 4096],
        "depth": [2.5, 5.0, 10.0, 20.0],
        "nx": [25, 50, 100, 200],
    }
    record = {
        "benchmark": "equilibrium ensemble cost against realizations, depth and 1/dx",
        "date": datetime.now(UTC).strftime("%Y-%m-%d"),
        "machine": machine_line() + ", two dask threads",
        "base": BASE,
        "sweeps": {},
    }
    for axis, values in sweeps.items():
        rows = []
        for v in values:
            point = dict(BASE, **{axis: v})
            point["depth"] *= f
            if axis == "nx":
                point["depth"] = 2.5 * f  # the finest grid costs 16x the coarsest
            sec, cells = seconds(point["realizations"], point["depth"], point["nx"])
            rows.append({**point, "seconds": sec, "cell_updates": cells, "rate": cells / sec})
            print(
                f"{axis:12s} {v:>7}: {sec:7.3f} s  {cells / sec:.3g} cell updates/s  "
                f"{sec / point['realizations'] * 1e3:.3f} ms per realization"
            )
        x = np.array(values, dtype=float)
        s = np.array([r["seconds"] for r in rows])
        exponent = float(np.polyfit(np.log(x), np.log(s), 1)[0])
        local = np.diff(np.log(s)) / np.diff(np.log(x))
        print(f"{axis}: seconds ~ {axis}^{exponent:.2f} (local {np.round(local, 2).tolist()})")
        record["sweeps"][axis] = {
            "rows": rows,
            "exponent": exponent,
            "local_exponents": local.tolist(),
        }
    OUT.parent.mkdir(parents=True, exist_ok=True)
    OUT.write_text(json.dumps(record, indent=2))
    print(f"wrote {OUT}")
