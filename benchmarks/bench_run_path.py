"""The whole `binstress run` path against the bare kernel, on the same problem, in one run.

    python benchmarks/bench_run_path.py [--quick]

Problem (issue #14): paper wall, phi 30 / delta 15, zeta 0.1 on internal and wall friction,
dx 0.02, depth 5, the centreline kept at every level. `binstress run` is called in-process
(pipeline.cli.main) at two ensemble sizes, so that start-up and compile cancel in the
marginal rate; the bare kernel runs on two dask threads (pipeline.studies.timing). Where the
run path's time goes is measured by timing its parts (shard writes, the final combine and
write) with wrappers. Writes data/benchmarks/run_path.json.
"""

from __future__ import annotations

import argparse
import json
import tempfile
import time
from datetime import UTC, datetime
from pathlib import Path

import numpy as np
import yaml

import pipeline.ensemble as ens
from pipeline.cli import main as cli
from pipeline.models.equilibrium import problem_from_scene
from pipeline.provenance import machine_line
from pipeline.scene import validate
from pipeline.studies.timing import march_threads

OUT = Path(__file__).resolve().parents[1] / "data" / "benchmarks" / "run_path.json"
SCENE = {
    "name": "run_path",
    "model": "equilibrium",
    "material": {"phi": 30, "delta": 15},
    "effects": {"internal_friction": {"zeta": 0.1}, "wall_friction": {"zeta": 0.1}},
    "grid": {"dx": 0.02, "depth": 5.0},
    "wall": "paper",
    "ensemble": {"realizations": 200, "chunk": 256, "seed": 1},
    "output": {"fields": ["sigma_yy"], "x": [0.0], "y_every": 1},
}


class Parts:
    """Seconds spent in the shard writes and in the final combine-and-write."""

    def __init__(self):
        self.shard_write = 0.0
        self.combine = 0.0

    def __enter__(self):
        self._write, self._combine = ens.write_atomic, ens.combine_shards

        def write(ds, path, **kw):
            t = time.perf_counter()
            try:
                return self._write(ds, path, **kw)
            finally:
                if ".shards" in str(path):
                    self.shard_write += time.perf_counter() - t
                else:
                    self.combine += time.perf_counter() - t

        def combine(*a, **k):
            t = time.perf_counter()
            try:
                return self._combine(*a, **k)
            finally:
                self.combine += time.perf_counter() - t

        ens.write_atomic, ens.combine_shards = write, combine
        return self

    def __exit__(self, *exc):
        ens.write_atomic, ens.combine_shards = self._write, self._combine


def run_seconds(n: int, folder: Path) -> tuple[float, Parts]:
    scene = folder / f"s{n}.yaml"
    scene.write_text(
        yaml.safe_dump({**SCENE, "ensemble": {**SCENE["ensemble"], "realizations": n}})
    )
    out = folder / f"r{n}.nc"
    with Parts() as parts:
        t = time.perf_counter()
        assert cli(["run", str(scene), "--threads", "2", "-o", str(out)]) == 0
        sec = time.perf_counter() - t
    out.unlink()
    return sec, parts


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--quick", action="store_true")
    ap.add_argument("--rounds", type=int, default=5)
    args = ap.parse_args()
    small, large = (100, 600) if args.quick else (200, 2200)
    p = problem_from_scene(validate(SCENE))
    cells = (p.nx + 1) * p.n_half
    levels, nodes = np.arange(0, p.n_half + 1, 2), np.array([p.nx // 2])
    with tempfile.TemporaryDirectory() as tmp:
        folder = Path(tmp)
        run_seconds(small, folder)  # compile, caches
        rows = []
        for _ in range(args.rounds):
            t_small, _ = run_seconds(small, folder)
            t_large, parts = run_seconds(large, folder)
            _, t_kernel = march_threads(p, large - small, 1, levels, nodes, ("sigma_yy",), 2)
            run_rate = (large - small) * cells / (t_large - t_small)
            kernel_rate = (large - small) * cells / t_kernel
            rows.append(
                {
                    "run_marginal_rate": run_rate,
                    "kernel_rate": kernel_rate,
                    "ratio": run_rate / kernel_rate,
                    "seconds_large": t_large,
                    "shard_write_seconds": parts.shard_write,
                    "combine_seconds": parts.combine,
                }
            )
            print(
                f"run {run_rate:.3g}/s  kernel {kernel_rate:.3g}/s  "
                f"ratio {run_rate / kernel_rate:.3f}"
                f"  (R={large}: {t_large:.2f} s, shard writes {parts.shard_write:.2f} s, "
                f"combine+write {parts.combine:.2f} s)"
            )
    ratios = sorted(r["ratio"] for r in rows)
    median = float(np.median(ratios))
    print(f"ratio median {median:.3f} over {len(rows)} rounds (min {ratios[0]:.3f})")
    OUT.parent.mkdir(parents=True, exist_ok=True)
    OUT.write_text(
        json.dumps(
            {
                "benchmark": "binstress run marginal rate against the bare kernel (2 threads)",
                "date": datetime.now(UTC).strftime("%Y-%m-%d"),
                "machine": machine_line(),
                "problem": "paper wall, phi 30, delta 15, zeta 0.1 both frictions, dx 0.02, "
                "depth 5, centreline at every level",
                "sizes": [small, large],
                "rows": rows,
                "median_ratio": median,
                "min_ratio": ratios[0],
                "max_ratio": ratios[-1],
            },
            indent=2,
        )
    )
    print(f"wrote {OUT}")


if __name__ == "__main__":
    main()
