"""Realizations per second of the Figure 7 ensemble, threads against a 2-worker cluster.

    python benchmarks/bench_ensemble.py [--realizations N]

Runs params/scenes/fig7.yaml (10,000 realizations, dx 0.02, depth 50, centerline at y = 50
only) through pipeline.ensemble.run_ensemble with dask's threaded scheduler and with a local
2-process dask.distributed cluster; records realizations/s, peak memory (this process, and the
workers' largest resident set), the shard write throughput and the store's share of the run.
Writes data/benchmarks/ensemble.json.
"""

from __future__ import annotations

import argparse
import json
import resource
import tempfile
import threading
import time
from datetime import UTC, datetime
from pathlib import Path

import psutil

import pipeline.store as store
from pipeline.ensemble import run_ensemble
from pipeline.point import resolve
from pipeline.provenance import machine_line
from pipeline.scene import load_scene

ROOT = Path(__file__).resolve().parents[1]
OUT = ROOT / "data" / "benchmarks" / "ensemble.json"


class WriteMeter:
    """Times every shard write and sums the bytes written."""

    def __init__(self):
        self.seconds, self.bytes, self._orig = 0.0, 0, store.write_atomic

    def __enter__(self):
        def timed(ds, path, **kw):
            t = time.perf_counter()
            p = self._orig(ds, path, **kw)
            self.seconds += time.perf_counter() - t
            self.bytes += Path(p).stat().st_size
            return p

        store.write_atomic = timed
        import pipeline.io.shards as shards

        shards.write_atomic = timed
        return self

    def __exit__(self, *exc):
        import pipeline.io.shards as shards

        store.write_atomic = self._orig
        shards.write_atomic = self._orig


def peak_children_rss(stop: threading.Event, out: list):
    me = psutil.Process()
    peak = 0
    while not stop.is_set():
        for c in me.children(recursive=True):
            try:
                peak = max(peak, c.memory_info().rss)
            except psutil.Error:
                pass
        time.sleep(0.2)
    out.append(peak)


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--realizations", type=int, default=10000)
    args = ap.parse_args()
    scene = load_scene(
        ROOT / "params/scenes/fig7.yaml", [f"ensemble.realizations={args.realizations}"]
    )
    rows = {}
    with tempfile.TemporaryDirectory() as tmp:
        with WriteMeter() as meter:
            t = time.perf_counter()
            run_ensemble(resolve(scene), Path(tmp) / "threads.nc")
            el = time.perf_counter() - t
        rows["threads"] = {
            "seconds": el,
            "realizations_per_s": args.realizations / el,
            "peak_rss_MiB": resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024,
            "shard_write_seconds": meter.seconds,
            "shard_MB": meter.bytes / 1e6,
            "write_MB_per_s": meter.bytes / 1e6 / max(meter.seconds, 1e-9),
            "store_fraction": meter.seconds / el,
        }
        print("threads:", rows["threads"])
        stop, peak = threading.Event(), []
        mon = threading.Thread(target=peak_children_rss, args=(stop, peak))
        mon.start()
        t = time.perf_counter()
        run_ensemble(resolve(scene), Path(tmp) / "cluster.nc", workers=2)
        el = time.perf_counter() - t
        stop.set()
        mon.join()
        rows["cluster_2_workers"] = {
            "seconds": el,
            "realizations_per_s": args.realizations / el,
            "worker_peak_rss_MiB": peak[0] / 2**20,
        }
        print("cluster:", rows["cluster_2_workers"])
    OUT.parent.mkdir(parents=True, exist_ok=True)
    OUT.write_text(
        json.dumps(
            {
                "benchmark": "Figure 7 ensemble (params/scenes/fig7.yaml)",
                "date": datetime.now(UTC).strftime("%Y-%m-%d"),
                "machine": machine_line(),
                "realizations": args.realizations,
                "rows": rows,
            },
            indent=2,
        )
    )
    print(f"wrote {OUT}")


if __name__ == "__main__":
    main()
