"""Few realizations: the nodes-innermost layout against the realization-innermost one.

    python benchmarks/bench_layout.py [--quick] [--geometry axisymmetric] [--nx 192,384]

Problem: the work-precision study's (Coulomb wall, phi 30 / delta 15, NT-MC, cfl 0.45),
here to depth 1, deterministic and with random internal and wall friction (zeta 0.1).
For each nx and ensemble size R, both layouts on one thread, best of 7 (this machine's
timings scatter by 20%); beside them the
per-core large-R rate (realization layout, R = 1024, one thread) of the same problem. The
floors of issue #14: R = 1 at nx >= 192 at least 50 % of the per-core rate, R = 16 at least
70 %. Writes data/benchmarks/layout.json (``--geometry axisymmetric``, the round bin of
the same problem: layout_round.json; issue #37's floor there: R = 1 at nx 384 at least 70 %).
"""

from __future__ import annotations

import argparse
import json
import time
from datetime import UTC, datetime
from pathlib import Path

import numpy as np

from pipeline.equilibrium.kernel_nodes import NODES_UP_TO
from pipeline.equilibrium.problem import build_problem
from pipeline.equilibrium.solver import march
from pipeline.provenance import machine_line

OUT = Path(__file__).resolve().parents[1] / "data" / "benchmarks" / "layout.json"
EFFECTS = {"deterministic": {}, "friction": {"zeta_phi": 0.1, "zeta_delta": 0.1}}


def rate(p, n_real: int, layout: str, repeat: int = 7) -> float:
    levels, nodes = np.array([p.n_half - p.n_half % 2]), np.array([p.nx // 2])
    march(p, range(n_real), 1, levels, nodes, ("sigma_yy",), layout=layout)  # compile
    best = np.inf
    for _ in range(repeat):
        t = time.perf_counter()
        march(p, range(n_real), 1, levels, nodes, ("sigma_yy",), layout=layout)
        best = min(best, time.perf_counter() - t)
    return n_real * (p.nx + 1) * p.n_half / best


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--quick", action="store_true")
    ap.add_argument("--geometry", default="plane", choices=["plane", "axisymmetric"])
    ap.add_argument("--nx", help="comma-separated cell counts (default: by --quick)")
    ap.add_argument("--sizes", help="comma-separated ensemble sizes (default: by --quick)")
    args = ap.parse_args()
    nxs = [48, 192] if args.quick else [48, 192, 384, 768]
    sizes = [1, 4, 16] if args.quick else [1, 4, 16, 20, 32, 48, 64]
    if args.nx:
        nxs = [int(v) for v in args.nx.split(",")]
    if args.sizes:
        sizes = [int(v) for v in args.sizes.split(",")]
    out = OUT if args.geometry == "plane" else OUT.with_name("layout_round.json")
    rows = []
    for effect, kw in EFFECTS.items():
        for nx in nxs:
            p = build_problem(
                30.0, 15.0, wall="coulomb", dx=1.0 / nx, depth=1.0, scheme="nt", limiter="mc",
                cfl=0.45, geometry=args.geometry, **kw,
            )  # fmt: skip
            big = rate(p, 1024, "realizations", repeat=3)
            for n in sizes:
                nodes, real = rate(p, n, "nodes"), rate(p, n, "realizations")
                rows.append(
                    {
                        "effects": effect,
                        "geometry": args.geometry,
                        "nx": nx,
                        "R": n,
                        "nodes_rate": nodes,
                        "realizations_rate": real,
                        "per_core_large_R_rate": big,
                        "nodes_fraction": nodes / big,
                        "realizations_fraction": real / big,
                    }
                )
                print(
                    f"{effect:13s} nx {nx:4d} R {n:3d}: nodes {nodes:.3g}/s "
                    f"({nodes / big:.2f})  realizations {real:.3g}/s ({real / big:.2f})  "
                    f"large R {big:.3g}/s"
                )
    out.parent.mkdir(parents=True, exist_ok=True)
    out.write_text(
        json.dumps(
            {
                "benchmark": "nodes-innermost vs realization-innermost layout, one thread",
                "date": datetime.now(UTC).strftime("%Y-%m-%d"),
                "machine": machine_line(),
                "problem": "Coulomb wall, phi 30, delta 15, NT-MC, cfl 0.45, depth 1, "
                + args.geometry,
                "command": "python benchmarks/bench_layout.py"
                + (f" --geometry {args.geometry}" if args.geometry != "plane" else "")
                + (f" --nx {args.nx}" if args.nx else "")
                + (f" --sizes {args.sizes}" if args.sizes else "")
                + (" --quick" if args.quick else ""),
                "nodes_up_to": NODES_UP_TO,
                "rows": rows,
            },
            indent=2,
        )
    )
    print(f"wrote {out}")


if __name__ == "__main__":
    main()
