"""Cost of a round (axisymmetric) cell update against a plane one, in the same run.

    python benchmarks/bench_round.py [--quick]

phi 30 / delta 15, Coulomb wall, random internal and wall friction (zeta 0.1), dx 0.02,
10,000 realizations on two threads, coefficient and conservative couplings: cell updates per
second of the plane kernel and of the round one (kernel.march_block with a kernel.Round),
back to back in each of 5 rounds; the ratio of a round (plane over round rate) is the cost of
a round cell update, reported as the median over rounds with its range (issue #27 asks for
at most 1.25). The same grid in both (the round bin is marched on its whole diameter).
Writes data/benchmarks/round.json.
"""

from __future__ import annotations

import argparse
import json
from datetime import UTC, datetime
from pathlib import Path

import numpy as np

from pipeline.equilibrium.problem import build_problem
from pipeline.provenance import machine_line
from pipeline.studies.timing import cell_update_rate as rate

OUT = Path(__file__).resolve().parents[1] / "data" / "benchmarks" / "round.json"
REPEAT = 5
FLOOR = 1.25  # issue #27: a round cell update costs at most this many plane ones


def problem(geometry: str, coupling: str, depth: float):
    return build_problem(
        30, 15, wall="coulomb", dx=0.02, depth=depth, zeta_phi=0.1, zeta_delta=0.1,
        coupling=coupling, geometry=geometry,
    )  # fmt: skip


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--quick", action="store_true")
    args = ap.parse_args()
    n_real, depth = (2000, 0.05) if args.quick else (10000, 0.1)
    cases = {
        f"{g} {c}": problem(g, c, depth)
        for c in ("coefficient", "conservative")
        for g in ("plane", "axisymmetric")
    }
    rates = {name: [] for name in cases}
    for _ in range(REPEAT):
        for name, p in cases.items():
            rates[name].append(rate(p, n_real))
    best = {name: max(v) for name, v in rates.items()}
    ratios, spread = {}, {}
    for c in ("coefficient", "conservative"):
        per_round = np.array(rates[f"plane {c}"]) / np.array(rates[f"axisymmetric {c}"])
        ratios[c] = float(np.median(per_round))
        spread[c] = [float(per_round.min()), float(per_round.max())]
        print(
            f"R={n_real}, {c}: plane {best[f'plane {c}']:.3g} cell updates/s, round "
            f"{best[f'axisymmetric {c}']:.3g}/s (best of {REPEAT}): a round cell update costs "
            f"x{ratios[c]:.3f} (median of {REPEAT} rounds, {spread[c][0]:.3f}-"
            f"{spread[c][1]:.3f}; floor {FLOOR})"
        )
    record = {
        "date": datetime.now(UTC).strftime("%Y-%m-%d"),
        "machine": machine_line(),
        "realizations": n_real,
        "cell_updates_per_s": best,
        "round_over_plane_cost": ratios,
        "round_over_plane_cost_range": spread,
        "floor": FLOOR,
        "command": "python benchmarks/bench_round.py" + (" --quick" if args.quick else ""),
    }
    if not args.quick:
        OUT.write_text(json.dumps(record, indent=1) + "\n")
        print(OUT)


if __name__ == "__main__":
    main()
