"""The sink protocol, and the sink of an output picked by its suffix.

The NetCDF file (:mod:`.netcdf`), the shard folder (:mod:`.shards`) and the Zarr store
(:mod:`.zarrstore`) each implement :class:`Sink`; :func:`open_sink` picks one by the output's
suffix, as xarray picks a backend. The ensemble (:mod:`pipeline.ensemble`) maps the blocks a
sink still needs over an executor (:mod:`pipeline.executors`) and never asks which sink it has.
"""

from __future__ import annotations

from collections.abc import Callable, Iterator
from pathlib import Path
from typing import Protocol

import xarray as xr

from ..point import RunPoint
from .zarrstore import is_store_path


class Sink(Protocol):
    """A run's output while the run computes it."""

    def todo(self, progress: Callable[[int], None] | None = None) -> Iterator[range]:
        """The run's blocks not already done, in order, checked lazily; the blocks done (by
        an earlier, interrupted run) are counted to ``progress``."""

    def writer(self, threads: int | None) -> Callable[[range, xr.Dataset], None]:
        """What the task that computed a block calls with it: on ``threads`` of this
        process, or (None) on a cluster's worker, to which it travels."""

    def landed(self, block: range) -> None:
        """In this process, after a cluster's task for ``block`` returned."""

    def close(self, finish: Callable[[xr.Dataset], xr.Dataset]) -> Path:
        """Finish the output (``finish``: the model's, on the whole result) once every
        block is in; return the result's path."""

    def discard(self) -> None:
        """A failed or interrupted run: remove what is unfinished, keep the resume record."""

    def report(self) -> None:
        """Warn of what the output held that the run did not reuse."""


def open_sink(
    out: Path,
    point: RunPoint,
    key: str,
    *,
    float32: bool = False,
    complevel: int = 0,
    keep_shards: bool = False,
) -> Sink:
    """The sink of the run of ``point`` into ``out``: a Zarr store for ``.zarr``, else the
    NetCDF file, or with ``keep_shards`` the shard folder ``out.shards`` as the result.
    ``key``: the run's identity (pipeline.point.scene_key), which its blocks carry."""
    if is_store_path(out):
        from .zarrstore import ZarrSink

        sink = ZarrSink(out, point.realizations, point.chunk, key, float32=float32,
                        complevel=complevel)  # fmt: skip
        sink.prepare()
        return sink
    if keep_shards:
        from .shards import ShardFolder

        return ShardFolder(out, point, key, float32=float32, complevel=complevel)
    from .netcdf import NetCDFSink

    return NetCDFSink(out, point, key, float32=float32, complevel=complevel)
