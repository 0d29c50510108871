"""How the fluctuation amplitude depends on the grid, with its Monte Carlo error bar.

    python benchmarks/noise_grid.py [--realizations N]

The friction noise is drawn per node per level, so the noise model itself changes with dx
and, through cfl, with dy = cfl dx / lambda_bound. Paper wall, phi 30 / delta 15, zeta 0.1 on
internal and wall friction, cfl 0.45: std of the normalized centerline deviation over
20 < y < 50 against dx. Writes data/benchmarks/noise_grid.json.
"""

from __future__ import annotations

import argparse
import json
from datetime import UTC, datetime
from pathlib import Path

import numpy as np

from pipeline.equilibrium.problem import build_problem
from pipeline.equilibrium.solver import march

OUT = Path(__file__).resolve().parents[1] / "data" / "benchmarks" / "noise_grid.json"


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--realizations", type=int, default=16)
    args = ap.parse_args()
    rows = []
    for nx in (10, 20, 40, 80, 160):
        p = build_problem(
            30, 15, wall="paper", dx=1 / nx, depth=50.0, zeta_phi=0.1, zeta_delta=0.1, cfl=0.45
        )
        lv = np.arange(0, p.n_half + 1, 2)
        keep = lv[lv * p.dy >= 20]
        d = march(p, range(args.realizations), 5, keep, np.array([nx // 2]), ("sigma_yy",))
        s = d["sigma_yy"][:, 0, :]
        std = ((s - s.mean(0)) / s.mean(0)).std(0)
        se = std.std(ddof=1) / np.sqrt(len(std))
        rows.append({"dx": 1 / nx, "dy": p.dy, "std": float(std.mean()), "se": float(se)})
        print(f"dx 1/{nx:3d} dy {p.dy:.5f}: std {std.mean():.5f} ± {se:.5f}")
    OUT.parent.mkdir(parents=True, exist_ok=True)
    OUT.write_text(
        json.dumps(
            {
                "date": datetime.now(UTC).strftime("%Y-%m-%d"),
                "realizations": args.realizations,
                "rows": rows,
            },
            indent=2,
        )
    )


if __name__ == "__main__":
    main()
