"""Speed of the hopper tools: the conical mass-flow chart and a million random designs.

    python benchmarks/bench_hopper.py

Times (best of 3): the chart of theta_c over delta 30-70 deg and phi_w 5-40 deg in 1 deg
steps (41 x 36, one family integration per delta, two worker processes), on one worker as
well; P(funnel flow) of 10^6 designs with random wall friction read from that chart. Also
the chart's differences from the closed form. Writes data/benchmarks/hopper.json.
"""

from __future__ import annotations

import json
import time
from datetime import UTC, datetime
from pathlib import Path

import numpy as np

from pipeline.hopper import boundary, reliability
from pipeline.provenance import git_commit, machine_line

OUT = Path(__file__).resolve().parents[1] / "data" / "benchmarks" / "hopper.json"


def best_of(fn, n: int = 3) -> tuple[float, object]:
    best, out = np.inf, None
    for _ in range(n):
        t = time.perf_counter()
        out = fn()
        best = min(best, time.perf_counter() - t)
    return best, out


def main() -> None:
    t2, chart = best_of(lambda: boundary.chart(workers=2))
    t1, _ = best_of(lambda: boundary.chart(workers=1), n=1)
    rng = np.random.default_rng(1)
    phi = reliability.draw_wall_friction(rng, 10**6, 19.0, 2.0)
    theta = float(chart.at(30.0, 19.0)) - 3.0
    td, odds = best_of(lambda: reliability.p_funnel(chart, theta, 30.0, phi))
    cf = boundary.closed_form(chart.delta_deg[:, None], chart.phi_w_deg[None, :])
    diff = chart.theta_c - cf
    res = {
        "date": datetime.now(UTC).strftime("%Y-%m-%d"),
        "machine": machine_line(),
        "commit": git_commit(),
        "command": "python benchmarks/bench_hopper.py",
        "chart_points": int(chart.theta_c.size),
        "chart_s_two_workers": round(t2, 3),
        "chart_s_one_worker": round(t1, 3),
        "designs": int(phi.size),
        "designs_s": round(td, 4),
        "p_funnel_at_theta_c_minus_3": odds.p,
        "chart_minus_closed_form_deg": {
            "min": float(np.nanmin(diff)),
            "max": float(np.nanmax(diff)),
            "median_abs": float(np.nanmedian(np.abs(diff))),
        },
        "chart_no_field_points": int(np.isnan(chart.theta_c).sum()),
    }
    print(json.dumps(res, indent=1))
    OUT.parent.mkdir(parents=True, exist_ok=True)
    OUT.write_text(json.dumps(res, indent=1) + "\n")


if __name__ == "__main__":
    main()
