"""The whole `binstress run` path against the bare kernel, on the same problem, in one run.

    python benchmarks/bench_run_path.py [--quick]

Problem (issue #14): paper wall, phi 30 / delta 15, zeta 0.1 on internal and wall friction,
dx 0.02, depth 5, the centreline kept at every level. `binstress run` is called in-process
(pipeline.cli.main) at two ensemble sizes, so that start-up and compile cancel in the
marginal rate; the bare kernel runs on two dask threads (pipeline.studies.timing). Where the
run path's time goes is measured by timing its parts (shard writes, block writes into the
result file, its finish at the run's end) with wrappers. Writes data/benchmarks/run_path.json.
"""

from __future__ import annotations

import argparse
import json
import tempfile
import threading
import time
from datetime import UTC, datetime
from pathlib import Path

import numpy as np
import yaml

import pipeline.ensemble as ens
import pipeline.models.equilibrium as eq_model
from pipeline.blockfile import BlockFile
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
    """Seconds spent in the shard writes, in writing blocks into the result file, and in
    finishing it (the run's serial end)."""

    def __init__(self):
        self.shard_write = 0.0
        self.block_write = 0.0
        self.finish = 0.0
        self.march = 0.0  # thread-seconds in the kernel, summed over the run's threads

    def _timed(self, owner, name, part):
        real = getattr(owner, name)

        def timed(*a, **k):
            t = time.perf_counter()
            try:
                return real(*a, **k)
            finally:
                with self._lock:
                    setattr(self, part, getattr(self, part) + time.perf_counter() - t)

        self._saved.append((owner, name, real))
        setattr(owner, name, timed)

    def __enter__(self):
        self._saved = []
        self._lock = threading.Lock()
        self._timed(ens, "write_atomic", "shard_write")
        self._timed(BlockFile, "write", "block_write")
        self._timed(BlockFile, "close", "finish")
        self._timed(eq_model, "march", "march")
        return self

    def __exit__(self, *exc):
        for owner, name, real in reversed(self._saved):
            setattr(owner, name, real)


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
    ap.add_argument("--rounds", type=int, default=11)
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
            t_small, parts_small = run_seconds(small, folder)
            t_large, parts = run_seconds(large, folder)
            # the share of the marginal wall time the two threads spent in the kernel: what
            # the run path costs, free of the host's speed changing between measurements
            share = (parts.march - parts_small.march) / 2 / (t_large - t_small)
            _, t_kernel = march_threads(p, large - small, 1, levels, nodes, ("sigma_yy",), 2)
            run_rate = (large - small) * cells / (t_large - t_small)
            kernel_rate = (large - small) * cells / t_kernel
            rows.append(
                {
                    "run_marginal_rate": run_rate,
                    "kernel_rate": kernel_rate,
                    "ratio": run_rate / kernel_rate,
                    "kernel_share": share,
                    "seconds_large": t_large,
                    "shard_write_seconds": parts.shard_write,
                    "block_write_seconds": parts.block_write,
                    "finish_seconds": parts.finish,
                }
            )
            print(
                f"run {run_rate:.3g}/s  kernel {kernel_rate:.3g}/s  "
                f"ratio {run_rate / kernel_rate:.3f}  kernel share {share:.3f}"
                f"  (R={large}: {t_large:.2f} s; shard writes {parts.shard_write:.3f} s, "
                f"block writes {parts.block_write:.3f} s, finish {parts.finish:.3f} s)"
            )
    ratios = sorted(r["ratio"] for r in rows)
    median = float(np.median(ratios))
    share = float(np.median([r["kernel_share"] for r in rows]))
    print(f"ratio median {median:.3f} over {len(rows)} rounds (min {ratios[0]:.3f})")
    print(f"kernel share median {share:.3f}")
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
                "median_kernel_share": share,
                "min_ratio": ratios[0],
                "max_ratio": ratios[-1],
            },
            indent=2,
        )
    )
    print(f"wrote {OUT}")


if __name__ == "__main__":
    main()
