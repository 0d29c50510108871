"""The whole `binstress run` path against the bare kernel, on the same problem, in one run.

    python benchmarks/bench_run_path.py [--quick] [--field] [--targets native,haswell]

Problem (issue #14): paper wall, phi 30 / delta 15, zeta 0.1 on internal and wall friction,
dx 0.02, depth 5, the centreline kept at every level. `binstress run` is called in-process
(pipeline.cli.main) at two ensemble sizes, so that start-up and compile cancel in the
marginal rate; the bare kernel runs on two dask threads (pipeline.studies.timing), before and
after every run. ``--chunks`` compares ensemble.chunk settings in the same rounds. Where the
run path's time goes is measured by timing its parts (shard writes, block writes into the
result file, its finish at the run's end) with wrappers. Writes data/benchmarks/run_path.json
(``--field``: run_path_field.json), keyed by code target; with ``--targets`` the whole
measurement runs once per target, each in its own process (``haswell``:
NUMBA_CPU_NAME=haswell, AVX2 with FMA).
"""

from __future__ import annotations

import argparse
import contextlib
import io
import shutil
import tempfile
import threading
import time
from pathlib import Path

import numpy as np
import yaml

import pipeline.equilibrium.solver as eq_solver
import pipeline.io.shards as shards
from pipeline.cli import main as cli
from pipeline.io.netcdf import BlockFile
from pipeline.models.equilibrium.model import problem_from_scene
from pipeline.scene import validate
from pipeline.studies.targets import by_target, record_head, write_record
from pipeline.studies.timing import march_threads

OUT = Path(__file__).resolve().parents[1] / "data" / "benchmarks" / "run_path.json"
SCENE = {
    "name": "run_path",
    "model": "equilibrium",
    "material": {"phi": 30, "delta": 15},
    "effects": {"internal_friction": {"zeta": 0.1}, "wall_friction": {"zeta": 0.1}},
    "grid": {"dx": 0.02, "depth": 5.0},
    "wall": "paper",
    "ensemble": {"realizations": 200, "seed": 1},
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
        self._timed(shards, "write_atomic", "shard_write")
        self._timed(BlockFile, "write", "block_write")
        self._timed(BlockFile, "close", "finish")
        self._timed(eq_solver, "march", "march")  # the model imports it at each call
        return self

    def __exit__(self, *exc):
        for owner, name, real in reversed(self._saved):
            setattr(owner, name, real)


def run_seconds(n: int, setting: str, folder: Path) -> tuple[float, Parts]:
    """``setting``: 'CHUNK' or 'CHUNK/FORMAT' (FORMAT nc, the default, or zarr: a store)."""
    chunk, _, fmt = setting.partition("/")
    fmt = fmt or "nc"
    scene = folder / f"s{n}_{chunk}.yaml"
    ensemble = {**SCENE["ensemble"], "realizations": n}
    if chunk != "auto":
        ensemble["chunk"] = int(chunk)
    scene.write_text(yaml.safe_dump({**SCENE, "ensemble": ensemble}))
    out = folder / f"r{n}_{chunk}.{fmt}"
    with Parts() as parts, contextlib.redirect_stdout(io.StringIO()):
        t = time.perf_counter()
        assert cli(["run", str(scene), "--threads", "2", "-o", str(out)]) == 0
        sec = time.perf_counter() - t
    if out.is_dir():
        shutil.rmtree(out)
    else:
        out.unlink()
    return sec, parts


def out_path(args) -> Path:
    """The file of this benchmark's settings: run_path.json or run_path_field.json."""
    return OUT.with_name("run_path_field.json") if args.field else OUT


def write_by_target(args) -> None:
    """The measurement once per code target, each in a fresh process, into one file."""
    passed = [f"--rounds={args.rounds}", f"--chunks={args.chunks}"]
    passed += [f for f, on in (("--quick", args.quick), ("--field", args.field)) if on]
    out = by_target(__file__, args.targets.split(","), passed, out_path(args))
    for target, rec in out.items():
        print(f"{target}: median ratio {rec['median_ratio']:.3f}")


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--quick", action="store_true")
    ap.add_argument("--rounds", type=int, default=11)
    ap.add_argument(
        "--chunks",
        default="auto,256",
        help="ensemble.chunk settings to compare in the same rounds (auto: the default; "
        "256: the fixed default before it); CHUNK/zarr runs into a Zarr store instead of "
        "NetCDF (auto/nc,auto/zarr compares the two)",
    )
    ap.add_argument(
        "--field",
        action="store_true",
        help="keep the whole field at every second level (x: all, y_every: 2; 237 kB a "
        "realization, 20 times the centreline's), R = 100 and 1,100: a run bound by writing",
    )
    ap.add_argument("--targets", help="comma-separated: native, haswell (each in its process)")
    ap.add_argument("--out", type=Path, default=None, help=argparse.SUPPRESS)
    args = ap.parse_args()
    if args.targets:
        return write_by_target(args)
    settings = args.chunks.split(",")
    small, large = (100, 600) if args.quick else (200, 2200)
    out_file, every = out_path(args), 1
    if args.field:
        SCENE["output"] = {"fields": ["sigma_yy"], "x": "all", "y_every": 2}
        small, large, every = 100, 1100, 2
    scene = validate({**SCENE, "ensemble": {**SCENE["ensemble"], "realizations": large}})
    p = problem_from_scene(scene)
    cells = (p.nx + 1) * p.n_half
    levels = np.arange(0, p.n_half + 1, 2 * every)
    nodes = np.arange(p.nx + 1) if args.field else np.array([p.nx // 2])

    def kernel_seconds() -> float:
        return march_threads(p, large - small, 1, levels, nodes, ("sigma_yy",), 2)[1]

    rows: dict[str, list[dict]] = {c: [] for c in settings}
    with tempfile.TemporaryDirectory() as tmp:
        folder = Path(tmp)
        for c in settings:
            run_seconds(small, c, folder)  # compile, caches
        t_before = kernel_seconds()
        for i in range(args.rounds):
            # alternate the order; each run is set against the bare kernel measured just
            # before and just after it, so a change of the host's speed between them halves
            for c in settings if i % 2 == 0 else settings[::-1]:
                t_small, parts_small = run_seconds(small, c, folder)
                t_large, parts = run_seconds(large, c, folder)
                t_after = kernel_seconds()
                t_kernel = (t_before + t_after) / 2
                t_before = t_after
                # the share of the marginal wall time the two threads spent in the kernel:
                # what the run path costs, free of the host's speed between measurements
                share = (parts.march - parts_small.march) / 2 / (t_large - t_small)
                run_rate = (large - small) * cells / (t_large - t_small)
                kernel_rate = (large - small) * cells / t_kernel
                rows[c].append(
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
                    f"chunk {c:>4}: run {run_rate:.3g}/s  kernel {kernel_rate:.3g}/s  "
                    f"ratio {run_rate / kernel_rate:.3f}  kernel share {share:.3f}"
                    f"  (R={large}: {t_large:.2f} s; shard writes {parts.shard_write:.3f} s, "
                    f"block writes {parts.block_write:.3f} s, finish {parts.finish:.3f} s)",
                    flush=True,
                )
    summary = {}
    for c in settings:
        ratios = sorted(r["ratio"] for r in rows[c])
        chunk = c.partition("/")[0]
        summary[c] = {
            "chunk": scene.ensemble.chunk if chunk == "auto" else int(chunk),
            "format": c.partition("/")[2] or "nc",
            "median_ratio": float(np.median(ratios)),
            "ratio_iqr": [float(q) for q in np.percentile(ratios, [25, 75])],
            "median_kernel_share": float(np.median([r["kernel_share"] for r in rows[c]])),
            "min_ratio": ratios[0],
            "max_ratio": ratios[-1],
            "rows": rows[c],
        }
        m = summary[c]
        print(
            f"chunk {c} ({m['chunk']}): ratio median {m['median_ratio']:.3f} "
            f"(IQR {m['ratio_iqr'][0]:.3f}-{m['ratio_iqr'][1]:.3f}, min {ratios[0]:.3f}) "
            f"over {len(ratios)} rounds; kernel share median {m['median_kernel_share']:.3f}"
        )
    record = {
        **record_head("binstress run marginal rate against the bare kernel (2 threads)"),
        "problem": "paper wall, phi 30, delta 15, zeta 0.1 both frictions, dx 0.02, depth 5, "
        + ("whole field at every second level" if args.field else "centreline at every level"),
        "sizes": [small, large],
        "median_ratio": summary[settings[0]]["median_ratio"],
        "settings": summary,
    }
    if len(settings) > 1:
        a, b = settings[0], settings[1]
        ratio = summary[b]["median_ratio"] / summary[a]["median_ratio"]
        print(f"{b} against {a}: {ratio:.3f} (medians of the ratios to the kernel)")
    write_record(record, args.out, out_file)


if __name__ == "__main__":
    main()
