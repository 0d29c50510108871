"""Cost of correlated random fields against the paper's node-wise noise, in the same run.

    python benchmarks/bench_fields.py [--quick] [--targets native,haswell]

Fully random (internal friction, wall friction, density; zeta 0.1), paper wall, phi 30 /
delta 15, dx 0.02, 10,000 realizations on two threads: cell updates per second with
node-wise noise and with ell = 0.1 on all three effects, in rounds back to back (order
alternated); the cost per cell update is the median of the rounds' ratios (issue #29's
floors: 2.4 in float64, 2.0 in float32). Then where the field's
time goes, per point of one level and realization: the normals of the AR(1) recursion
(two half-node points per node), Phi at the points read, against the uniforms of the
node-wise noise, and the Philox words alone. From these, the bound: how much time the floor
leaves per node and field for everything but the random words (docs/fields.md, "Cost").
Writes data/benchmarks/correlated_fields.json. With ``--targets``, the whole measurement
runs once per code target, each in a fresh process: ``native`` (what numba picks for this
CPU) and ``haswell`` (``NUMBA_CPU_NAME=haswell``: AVX2 with FMA, what a Zen 3 or an older
Xeon runs), one after the other in the same run, into one file keyed by target.
"""

from __future__ import annotations

import argparse
import time
from pathlib import Path

import numba
import numpy as np

from pipeline.equilibrium import fields as fld
from pipeline.equilibrium.noise import fill_uniform
from pipeline.equilibrium.problem import build_problem
from pipeline.inner import entry
from pipeline.streams import centered_uniform, philox4x32
from pipeline.studies.targets import by_target, record_head, write_record
from pipeline.studies.timing import cell_update_rate as rate

OUT = Path(__file__).resolve().parents[1] / "data" / "benchmarks" / "correlated_fields.json"
FLOORS = {"float64": 2.4, "float32": 2.0}  # issue #29: cost per cell update, at most


@numba.njit(nogil=True)
def words_only(G, level, r0, stream, k0, k1):
    """The Philox words a field's half level needs (one per half-node point), nothing else."""
    for b in range(G.shape[0] // 4):
        i = 4 * b
        for r in range(G.shape[1]):
            x0, x1, x2, x3 = philox4x32(b, level, r0 + r, stream, k0, k1)
            G[i, r] = centered_uniform(x0)
            G[i + 1, r] = centered_uniform(x1)
            G[i + 2, r] = centered_uniform(x2)
            G[i + 3, r] = centered_uniform(x3)


def problem(ell: float | None, depth: float, precision: str = "float64"):
    kw = {"ell_phi": (ell, ell), "ell_delta": ell, "ell_rho": (ell, ell)} if ell else {}
    return build_problem(
        30, 15, wall="paper", dx=0.02, depth=depth, zeta_phi=0.1, zeta_delta=0.1, zeta_rho=0.1,
        precision=precision, **kw,
    )  # fmt: skip


def per_point(fn, args, points: int, n: int = 50) -> float:
    fn(*args)
    t = time.perf_counter()
    for _ in range(n):
        fn(*args)
    return (time.perf_counter() - t) / (n * points) * 1e9


def write_by_target(targets: list[str], passed: list[str]) -> None:
    """The measurement once per target, each in a fresh process, into one file."""
    out = by_target(__file__, targets, passed, OUT)
    for target, rec in out.items():
        print(f"{target}: x{rec['cost_ratio']:.2f} float64, x{rec['cost_ratio_float32']:.2f} "
              f"float32 (floors {FLOORS['float64']}, {FLOORS['float32']})")  # fmt: skip


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--quick", action="store_true")
    ap.add_argument("--rounds", type=int, default=5)
    ap.add_argument("--targets", help="comma-separated: native, haswell (each in its process)")
    ap.add_argument("--out", type=Path, default=None, help=argparse.SUPPRESS)
    args = ap.parse_args()
    if args.targets:
        passed = ["--rounds", str(args.rounds)] + (["--quick"] if args.quick else [])
        return write_by_target(args.targets.split(","), passed)
    n_real, depth = (2000, 0.05) if args.quick else (10000, 0.1)
    cases = {
        "node-wise": problem(None, depth),
        "correlated": problem(0.1, depth),
        "node-wise float32": problem(None, depth, "float32"),
        "correlated float32": problem(0.1, depth, "float32"),
    }
    best = dict.fromkeys(cases, 0.0)
    rounds: list[dict[str, float]] = []
    for p in cases.values():  # compiled or loaded, and the first march's memory touched
        rate(p, n_real)
    for i in range(args.rounds):
        # back to back, the order alternated: a round's ratios compare rates measured
        # seconds apart, free of the host's drift between rounds (up to 20% here)
        names = list(cases) if i % 2 == 0 else list(cases)[::-1]
        rates = {name: rate(cases[name], n_real) for name in names}
        rounds.append(rates)
        for name, v in rates.items():
            best[name] = max(best[name], v)
        print(
            f"round {i}: x{rates['node-wise'] / rates['correlated']:.3f} float64, "
            f"x{rates['node-wise float32'] / rates['correlated float32']:.3f} float32",
            flush=True,
        )
    per_round = [r["node-wise"] / r["correlated"] for r in rounds]
    per_round32 = [r["node-wise float32"] / r["correlated float32"] for r in rounds]
    ratio, ratio32 = float(np.median(per_round)), float(np.median(per_round32))
    print(
        f"R={n_real}: node-wise {best['node-wise']:.3g}/s, ell 0.1 {best['correlated']:.3g}/s, "
        f"cost per cell update x{ratio:.2f} (median of the rounds' ratios; range "
        f"{min(per_round):.2f}-{max(per_round):.2f}); grid.precision float32: node-wise "
        f"{best['node-wise float32']:.3g}/s, ell 0.1 {best['correlated float32']:.3g}/s, "
        f"x{ratio32:.2f} ({min(per_round32):.2f}-{max(per_round32):.2f}; fields float32/float64 "
        f"{best['correlated float32'] / best['correlated']:.2f}x)"
    )
    r, nx = 512, cases["correlated"].nx
    n = fld.n_points(nx)
    G, Z = np.zeros((2 * n, r)), np.zeros((5, r))
    out = np.empty((nx + 1, r))
    out32 = np.empty((nx + 1, r), np.float32)
    ax, ay, ab, ac = (0.9, 0.4), (0.8, 0.6), (0.49, 0.2), (0.8, 0.6)
    parts = {}
    for tag, like in (("", out), ("_float32", out32)):
        parts["node_level_ns_per_half_node_point" + tag] = per_point(
            entry(fld.advance_rows), (G, Z, 0, n, 4, 0, 7, 1, 2, ax, ay, like), n * r
        )
        parts["bridge_ns_per_cell_centre" + tag] = per_point(
            entry(fld.bridge), (G, Z, 3, 0, 7, 1, 2, nx, ab, ac, 0, like), nx * r
        )
        parts["phi_ns_per_point_read" + tag] = per_point(
            entry(fld.read), (like, G, 0, nx + 1, 1.0, 0.0), (nx + 1) * r
        )
    # scale and offset passed: numba's dispatch of omitted defaults costs ~40 us a call
    parts["uniform_ns_per_node_nodewise"] = per_point(
        entry(fill_uniform), (out, 3, 0, 2, 1, 2, 1.0, 0.0), (nx + 1) * r
    )
    parts["philox_ns_per_word"] = per_point(words_only, (G[:n], 3, 0, 7, 1, 2), n * r)
    for k, v in parts.items():
        print(f"  {k}: {v:.2f} ns (one thread)")
    # per point read (2 nx + 1 of them every two half levels): a node level's line (2 nx + 1
    # half-node points) and a bridge (nx centres), then Phi; against the node-wise uniform
    per_read = (
        parts["node_level_ns_per_half_node_point"] * n / (2 * nx + 1)
        + parts["bridge_ns_per_cell_centre"] * nx / (2 * nx + 1)
        + parts["phi_ns_per_point_read"]
    )
    bound = {
        "node_wise_cell_update_ns": 2e9 / best["node-wise"],
        "field_ns_per_point_read": per_read,
        "uniform_ns_per_point_nodewise": parts["uniform_ns_per_node_nodewise"],
        "normals_per_point_read": (n + 4 * (-(-nx // 4))) / (2 * nx + 1),
    }
    print(
        f"  a field costs {per_read:.2f} ns a point read (node level, bridge, Phi), a "
        f"node-wise uniform {parts['uniform_ns_per_node_nodewise']:.2f} ns; "
        f"{bound['normals_per_point_read']:.3f} normals a point read"
    )
    record = {
        **record_head("correlated random fields: cost per cell update against node-wise noise"),
        "problem": "phi 30, delta 15, paper wall, dx 0.02, zeta 0.1 on all three effects, "
        f"{n_real} realizations, 2 threads, {args.rounds} rounds back to back, order "
        "alternated; cost ratios: medians of the rounds' ratios",
        "cell_updates_per_s": best,
        "cost_ratio": ratio,
        "cost_ratio_float32": ratio32,
        "cost_ratio_rounds": per_round,
        "cost_ratio_float32_rounds": per_round32,
        "rates_rounds": rounds,
        "floors": FLOORS,
        "sampler": "exponential bridge: node levels every 2 dy, cell centres between",
        "parts_one_thread": parts,
        "bound_one_thread": bound,
    }
    write_record(record, args.out, OUT)


if __name__ == "__main__":
    main()
