"""Runs into a Zarr store: threads against a cluster of separate worker processes, and the
store against NetCDF for a centreline run, marginal rates measured in the same rounds.

    python benchmarks/bench_store.py [--rounds N]

Problem: bench_run_path.py's (paper wall, phi 30 / delta 15, zeta 0.1 on both frictions,
dx 0.02, depth 5), the centreline at every level. Each setting runs R = 200 and R = 2,200 in
one round; the marginal rate (2,000 realizations over the time difference) cancels start-up,
compile and the cluster's own start. Settings:

- ``threads-nc``: ``-o OUT.nc`` on two threads;
- ``threads-zarr``: ``-o OUT.zarr`` on two threads;
- ``cluster-zarr``: ``-o OUT.zarr --scheduler ADDRESS``, a ``dask scheduler`` and two
  ``dask worker`` processes (one thread each) started here, as on a cluster: each worker
  writes its blocks into the store itself.

Writes data/benchmarks/store.json.
"""

from __future__ import annotations

import argparse
import contextlib
import io
import json
import os
import shutil
import socket
import subprocess
import sys
import tempfile
import time
from datetime import UTC, datetime
from pathlib import Path

import numpy as np
import yaml
from bench_run_path import SCENE as RUN_PATH_SCENE

from pipeline.cli import main as cli
from pipeline.provenance import machine_line

OUT = Path(__file__).resolve().parents[1] / "data" / "benchmarks" / "store.json"
# bench_run_path.py's problem, the centreline at every level (run as a script, this folder
# is on the path)
SCENE = dict(RUN_PATH_SCENE)
SETTINGS = ("threads-nc", "threads-zarr", "cluster-zarr")


def start_cluster(folder: Path) -> tuple[str, list[subprocess.Popen]]:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        port = s.getsockname()[1]
    address = f"tcp://127.0.0.1:{port}"
    quiet = {"stdout": subprocess.DEVNULL, "stderr": subprocess.DEVNULL, "cwd": folder}
    scheduler = [sys.executable, "-m", "distributed.cli.dask_scheduler", "--host", "127.0.0.1",
                 "--port", str(port), "--no-dashboard"]  # fmt: skip
    worker = [sys.executable, "-m", "distributed.cli.dask_worker", address, "--nthreads", "1",
              "--no-dashboard"]  # fmt: skip
    procs = [subprocess.Popen(scheduler, **quiet)]
    time.sleep(2.0)
    for _ in range(2):
        procs.append(subprocess.Popen(worker, **quiet))
    from distributed import Client

    with Client(address, timeout="30s") as c:
        c.wait_for_workers(2, timeout=120)
    return address, procs


def run_seconds(n: int, setting: str, folder: Path, address: str | None) -> float:
    scene = folder / f"s{n}.yaml"
    scene.write_text(yaml.safe_dump({**SCENE, "ensemble": {**SCENE["ensemble"],
                                                           "realizations": n}}))  # fmt: skip
    out = folder / f"r{n}.{setting.split('-')[1]}"
    args = ["run", str(scene), "-o", str(out)]
    args += ["--scheduler", address] if setting.startswith("cluster") else ["--threads", "2"]
    with contextlib.redirect_stdout(io.StringIO()):
        t = time.perf_counter()
        assert cli(args) == 0
        sec = time.perf_counter() - t
    shutil.rmtree(out) if out.is_dir() else out.unlink()
    return sec


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--rounds", type=int, default=5)
    args = ap.parse_args()
    small, large = 200, 2200
    rates: dict[str, list[float]] = {s: [] for s in SETTINGS}
    with tempfile.TemporaryDirectory() as tmp:
        folder = Path(tmp)
        address, procs = start_cluster(folder)
        try:
            for s in SETTINGS:
                run_seconds(small, s, folder, address)  # compile, caches (the workers' too)
            for i in range(args.rounds):
                for s in SETTINGS if i % 2 == 0 else SETTINGS[::-1]:
                    t0 = run_seconds(small, s, folder, address)
                    t1 = run_seconds(large, s, folder, address)
                    rates[s].append((large - small) / (t1 - t0))
                    print(f"{s:13s}: {rates[s][-1]:.1f} realizations/s marginal "
                          f"({t0:.2f} s, {t1:.2f} s)", flush=True)  # fmt: skip
        finally:
            for p in reversed(procs):
                p.terminate()
            for p in procs:
                p.wait(timeout=30)
    med = {s: float(np.median(r)) for s, r in rates.items()}
    summary = {
        "zarr_over_nc_centreline": med["threads-zarr"] / med["threads-nc"],
        "cluster_over_threads_zarr": med["cluster-zarr"] / med["threads-zarr"],
    }
    for k, v in summary.items():
        print(f"{k}: {v:.3f}")
    OUT.parent.mkdir(parents=True, exist_ok=True)
    OUT.write_text(json.dumps({
        "benchmark": "marginal rates into a Zarr store: threads, a cluster of two worker "
                     "processes, and NetCDF (centreline at every level)",
        "date": datetime.now(UTC).strftime("%Y-%m-%d"),
        "machine": machine_line(),
        "cores": os.cpu_count(),
        "sizes": [small, large],
        "median_rates": med,
        **summary,
        "rates": rates,
    }, indent=2))  # fmt: skip
    print(f"wrote {OUT}")


if __name__ == "__main__":
    main()
