"""Ensembles at scale: a run's blocks mapped over an executor into a sink.

A run of R realizations is a plan of blocks of ``ensemble.chunk``. The run's sink
(:mod:`pipeline.io`: a NetCDF file, a shard folder or a Zarr store, by the output's suffix)
says which blocks it still needs (an interrupted run resumes from what it had finished) and
takes each block as its task finishes; the executor (:mod:`pipeline.executors`: this
process's threads or a dask cluster) computes them. Nothing here knows which sink or
executor it has. A sweep is a loop of the same run; a file that exists is complete.
"""

from __future__ import annotations

from collections.abc import Callable
from pathlib import Path

import xarray as xr

from . import runs
from .executors import open_executor
from .io.sinks import open_sink
from .io.zarrstore import is_store_path
from .point import RunPoint, require_point, resolve_points, scene_key
from .scene import Scene
from .store import write_atomic


def run_ensemble(
    point: RunPoint,
    out: str | Path,
    *,
    workers: int | None = None,
    scheduler: str | None = None,
    keep_shards: bool = False,
    float32: bool = False,
    progress: Callable[[int], None] | None = None,
    threads: int | None = None,
    compress: int = 0,
) -> Path:
    """Run one point into ``out``; return the result's path.

    The result is ``out``: a NetCDF file, or a Zarr store for a ``.zarr`` name; with
    ``keep_shards``, the shard folder ``out.shards`` (one file per chunk,
    ``xarray.open_mfdataset(folder + '/*.nc')``). ``workers`` local processes or the cluster
    at ``scheduler`` compute the blocks, else ``threads`` of this process. ``compress`` is
    the zlib level of what is kept (0: none, the default: on float64 stresses zlib saves
    about a quarter of the size at 8x the write time, docs/performance-history.md).
    """
    require_point(point, "run_ensemble")
    executor = open_executor(workers, scheduler, threads)  # a bad address fails first
    try:
        point.prepared  # made once here, not by the first tasks at the same time  # noqa: B018
        key = point.key(float32)
        sink = open_sink(Path(out), point, key, float32=float32, complevel=compress,
                         keep_shards=keep_shards)  # fmt: skip
        try:
            executor.map(point, sink, progress, runs.compute_block, runs.run_block)
            return sink.close(lambda ds: point.model.finish(point.scene, ds, True))
        except BaseException:
            sink.discard()
            raise
        finally:
            sink.report()
    finally:
        executor.close()


def run_sweep(
    scene: Scene, out: str | Path, points: list[RunPoint] | None = None, **kwargs
) -> Path:
    """Every sweep point as its own chunked run and file, then one combined dataset.

    Point files go to ``out.points/<point name>.nc`` (each resumable like any run); the
    combined file, with the swept parameters as dimensions, is ``out``. ``points``: the
    scene's run points, if already resolved.
    """
    out = Path(out)
    folder = out.with_name(out.name + ".points")
    points = resolve_points(scene) if points is None else points
    suffix = ".zarr" if is_store_path(out) else ".nc"
    paths = [run_ensemble(p, folder / f"{p.name}{suffix}", **kwargs) for p in points]
    # lazily: the combined file is written point by point, not held whole
    if suffix == ".zarr":
        from .io.zarrstore import open_store, write_store

        results = [open_store(path) for path in paths]
    else:
        results = [xr.open_dataset(path, engine="netcdf4", chunks={}) for path in paths]
    try:
        combined = runs.combine_points(scene, points, results)
        chunk = max(p.chunk for p in points)
        if suffix == ".zarr":
            write_store(combined, out, key=scene_key(scene, kwargs.get("float32", False)),
                        realization_chunk=chunk, float32=kwargs.get("float32", False),
                        complevel=kwargs.get("compress", 0))  # fmt: skip
        else:
            write_atomic(combined, out, realization_chunk=chunk,
                         complevel=kwargs.get("compress", 0))  # fmt: skip
    finally:
        for ds in results:
            ds.close()
    return out
