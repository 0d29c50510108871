"""Measure the equilibrium solver against the paper's claims, for each reading it admits.

    binstress study paper-claims [--realizations N]

For wall in {coulomb, paper} x coupling in {coefficient, conservative}:
  * deterministic, phi 30 / delta 15, y = 10: centerline and wall sigma_yy, their ratio, the
    Janssen value (paper Figs. 2-3: "wall some 15% larger", "Janssen a good estimate of the
    centerline");
  * random internal and wall friction (zeta 0.1), to y = 50, phi 30 with delta 15 and 5: the
    normalized centerline deviation over 20 < y < 50 (paper Fig. 5: "about +-4%" and
    "+-2.5%"), as the std and the 1st-99th percentile half-range, mean over realizations with
    its standard error; cap events per cell update.
  * the return-map cap position at fixed dy (paper wall and coulomb wall);
  * carrying the stresses or the paper's (sigma, psi) across a change of friction angle.
Writes data/benchmarks/equilibrium_study.json and prints a table.
"""

from __future__ import annotations

import json
import time
from datetime import UTC, datetime
from pathlib import Path

import numpy as np

from ..equilibrium.problem import build_problem
from ..equilibrium.solver import march
from ..janssen import closed_forms as janssen
from . import options

NAME = "paper-claims"

OUT = Path("data") / "benchmarks" / "equilibrium_study.json"


def deterministic(wall: str) -> dict:
    p = build_problem(30, 15, wall=wall, dx=0.02, depth=10.0)
    d = march(p, range(1), 0, np.array([p.n_half]), np.array([p.nx // 2, p.nx]), ("sigma_yy",))
    c, w = d["sigma_yy"][0, :, 0]
    return {
        "wall": wall,
        "center_y10": c,
        "wall_y10": w,
        "wall_over_center": w / c,
        "janssen_y10": float(janssen.mean_stress(10.0, 30, 15)),
        "center_over_janssen": c / float(janssen.mean_stress(10.0, 30, 15)),
    }


def fluctuations(wall, coupling, delta, n_real, cfl=0.45, cap_speed=None, seed=7) -> dict:
    p = build_problem(
        30,
        delta,
        wall=wall,
        dx=0.02,
        depth=50.0,
        coupling=coupling,
        zeta_phi=0.1,
        zeta_delta=0.1,
        cfl=cfl,
        cap_speed=cap_speed,
    )
    levels = np.arange(0, p.n_half + 1, 2)
    y = levels * p.dy
    keep = levels[(y >= 20) & (y <= 50)]
    t = time.perf_counter()
    d = march(p, range(n_real), seed, keep, np.array([p.nx // 2]), ("sigma_yy",))
    el = time.perf_counter() - t
    s = d["sigma_yy"][:, 0, :]  # (y, realization)
    dev = (s - s.mean(axis=0)) / s.mean(axis=0)
    std = dev.std(axis=0)
    half_range = 0.5 * (np.percentile(dev, 99, axis=0) - np.percentile(dev, 1, axis=0))
    se = lambda v: float(v.std(ddof=1) / np.sqrt(len(v)))  # noqa: E731
    return {
        "wall": wall,
        "coupling": coupling,
        "delta": delta,
        "cfl": p.cfl,
        "cap_speed": cap_speed,
        "dy": p.dy,
        "realizations": n_real,
        "center_mean": float(s.mean()),
        "fluct_std": float(std.mean()),
        "fluct_std_se": se(std),
        "fluct_half_range_1_99": float(half_range.mean()),
        "half_range_se": se(half_range),
        "cap_fraction": float(d["caps"].sum() / (n_real * p.n_half * (p.nx + 1))),
        "seconds": el,
    }


def main(argv: list[str] | None = None) -> None:
    ap = options.parser(NAME)
    ap.add_argument("--realizations", type=options.REALIZATIONS, default=32)
    args = ap.parse_args(argv)
    rec = {
        "date": datetime.now(UTC).strftime("%Y-%m-%d"),
        "deterministic": [],
        "fluctuations": [],
        "cap_position": [],
    }
    for wall in ("coulomb", "paper"):
        r = deterministic(wall)
        rec["deterministic"].append(r)
        print(
            f"{wall:8s} y=10: center {r['center_y10']:.4f} wall {r['wall_y10']:.4f} "
            f"wall/center {r['wall_over_center']:.3f} center/Janssen "
            f"{r['center_over_janssen']:.3f}"
        )
    for wall in ("coulomb", "paper"):
        for coupling in ("coefficient", "conservative"):
            for delta in (15, 5):
                r = fluctuations(wall, coupling, delta, args.realizations)
                rec["fluctuations"].append(r)
                print(
                    f"{wall:8s} {coupling:12s} delta {delta:2d}: std {r['fluct_std']:.4f}"
                    f"±{r['fluct_std_se']:.4f}  half-range(1-99%) "
                    f"{r['fluct_half_range_1_99']:.4f}±{r['half_range_se']:.4f}  caps "
                    f"{r['cap_fraction']:.1e}  ({r['seconds']:.1f} s)"
                )
    for wall in ("coulomb", "paper"):
        for cap in (1.0, 1.125, 1.25):
            r = fluctuations(wall, "coefficient", 15, args.realizations, cfl=0.4, cap_speed=cap)
            rec["cap_position"].append(r)
            print(
                f"{wall:8s} cfl 0.4 cap {cap:5.3f}: std {r['fluct_std']:.5f}"
                f"±{r['fluct_std_se']:.5f} mean {r['center_mean']:.4f} caps "
                f"{r['cap_fraction']:.1e}"
            )
    rec["carry"] = carry_study()
    OUT.parent.mkdir(parents=True, exist_ok=True)
    OUT.write_text(json.dumps(rec, indent=2))
    print(f"wrote {OUT}")


def carry_study(n_real: int = 8) -> list[dict]:
    """Carry the conserved stresses or the paper's (sigma, psi) across a change of phi.

    Numpy reference (the kernel carries stresses only), paper wall, phi 30 / delta 15,
    zeta 0.1 on internal friction, dx 0.05, to y = 20.
    """
    from ..equilibrium import reference

    rows = []
    for carry in ("stress", "angle"):
        p = build_problem(30, 15, wall="paper", dx=0.05, depth=20.0, zeta_phi=0.1)
        r = reference.march(p, n_real, seed=3, diagnostics=True, carry=carry)
        load, sh = r.load, r.wall_shear
        resid = (load[1:] - load[:-1]) - p.dy * (1 - (sh[:, 1] - sh[:, 0]))
        y = r.levels * p.dy
        c = r.sigma_yy[y >= 10, p.nx // 2, :]
        dev = (c - c.mean(axis=0)) / c.mean(axis=0)
        rows.append(
            {
                "carry": carry,
                "force_balance_residual_max_per_step": float(np.abs(resid).max()),
                "load_drift_at_y20": float(np.abs(resid.sum(axis=0)).mean()),
                "center_mean": float(c.mean()),
                "fluct_std": float(dev.std(axis=0).mean()),
                "fluct_std_se": float(dev.std(axis=0).std(ddof=1) / np.sqrt(n_real)),
            }
        )
        print(rows[-1])
    return rows
