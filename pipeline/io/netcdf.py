"""The NetCDF result of a run: a file written block by block while the ensemble computes.

:class:`NetCDFSink` is the sink (the protocol of :mod:`pipeline.io.sinks`) of a ``.nc`` output: its
shard folder (:mod:`.shards`) is the run's resume record, and the result file is a
:class:`BlockFile` that each task writes its block into right after the block's shard; a
run whose blocks are moments (``output.reduce: moments``, a few numbers each) combines them
at its end instead.

Why: writing each chunk's shard and then, at the run's end, concatenating every block and
writing the whole result again runs on one thread with the others idle (docs/performance-history.md
has what that cost). A
:class:`BlockFile` is that final file built as the blocks land: each task thread writes its
block's realizations into their slice right after its shard, so the run's end only sets
the attributes that need every realization and renames the file into place.

The file is the one :func:`pipeline.store.write_atomic` writes for the concatenated
dataset (same variables, encoding, chunks and attributes), except that ``realization`` is
an unlimited dimension: the file is defined, with no realization in it yet, from the first
block that arrives (by xarray, so encoding and CF attributes are xarray's), and each
block's realization-dependent variables are then written into their slice with netCDF4,
encoded as xarray would (cast to the stored dtype; nothing masked or scaled). Blocks may
arrive in any order. The file lives at a temporary name until :meth:`BlockFile.close`
has every realization in it, so a file at the result's path is complete.
"""

from __future__ import annotations

import contextlib
import os
from collections.abc import Callable
from pathlib import Path

import netCDF4
import numpy as np
import xarray as xr

from ..point import RunPoint
from ..runs import concat_blocks
from ..store import HDF5_WRITE_LOCK, prepared_for_writing, temporary_path, write_atomic
from .shards import ShardFolder, shard_path

#: attributes a block carries for its shard only
SHARD_ATTRS = ("shard_key", "shard_start", "shard_stop", "data_crc32")


class BlockFile:
    """The result file at ``path`` of a run of ``n_real`` realizations, written by blocks.

    Parameters
    ----------
    path : Path
        Where the finished file goes.
    n_real : int
        Realizations the run has (0 ... n_real - 1); :meth:`close` refuses a file that
        lacks any of them.
    float32, realization_chunk, complevel
        As for :func:`pipeline.store.write_atomic`.

    :meth:`write` may be called from several threads (HDF5 calls take the one HDF5 lock).
    """

    def __init__(
        self,
        path: str | Path,
        n_real: int,
        *,
        float32: bool = False,
        realization_chunk: int = 256,
        complevel: int = 0,
    ):
        self.path = Path(path)
        self.n_real = n_real
        self.float32 = float32
        self.realization_chunk = realization_chunk
        self.complevel = complevel
        self.tmp = temporary_path(self.path)
        self._nc: netCDF4.Dataset | None = None
        self._along: dict[str, int] = {}  # variable -> axis of realization
        self._written = 0
        self._closed = False

    def __dask_tokenize__(self):  # an argument of dask tasks: one token per file, no pickle
        return ("BlockFile", id(self))

    def write(self, block: range, ds: xr.Dataset) -> None:
        """Write the realizations ``block`` of ``ds`` (a block's labelled dataset)."""
        with HDF5_WRITE_LOCK:
            if self._closed:  # a run that failed elsewhere; its file is gone
                return
            if self._nc is None:
                self._define(ds)
            for name, axis in self._along.items():
                var = self._nc.variables[name]
                index = [slice(None)] * var.ndim
                index[axis] = slice(block.start, block.stop)
                var[tuple(index)] = np.asarray(ds[name].values, dtype=var.dtype)
            self._written += len(block)

    def write_shard(self, block: range, shard: str | Path) -> None:
        """Write a block from its shard file (finished by an earlier, interrupted run, or by
        a distributed worker)."""
        with HDF5_WRITE_LOCK, xr.open_dataset(shard, engine="netcdf4") as ds:
            ds = ds.load()  # under the lock: HDF5 is not thread-safe for reads either
        self.write(block, ds)

    def _define(self, ds: xr.Dataset) -> None:
        """Make the file from a block's structure: every variable, no realization yet."""
        along = {
            str(n): v.dims.index("realization")
            for n, v in ds.variables.items()
            if "realization" in v.dims
        }
        bad = [n for n in along if ds[n].dtype.kind not in "biuf"]
        if bad:
            raise TypeError(f"BlockFile writes numbers only along realization, not {bad}")
        ds = ds.copy(deep=False)
        ds.attrs = {k: v for k, v in ds.attrs.items() if k not in SHARD_ATTRS}
        ds, encoding = prepared_for_writing(
            ds, self.float32, self.realization_chunk, self.complevel, realizations=self.n_real
        )
        self.tmp.parent.mkdir(parents=True, exist_ok=True)
        ds.isel(realization=slice(0, 0)).to_netcdf(
            self.tmp, engine="netcdf4", encoding=encoding, unlimited_dims=["realization"]
        )
        self._along = along
        self._nc = netCDF4.Dataset(self.tmp, "a")
        self._nc.set_auto_maskandscale(False)  # values go in as encoded, like xarray's
        for name in self._along:
            # no chunk cache: a block goes to the file (compressed, if so) by the thread
            # that wrote it, not all at once when the file is closed
            self._nc.variables[name].set_var_chunk_cache(size=0)

    def close(self, finish: Callable[[xr.Dataset], xr.Dataset]) -> Path:
        """Set the attributes ``finish`` (the model's, on the whole result) adds or changes,
        and move the file into place; the file must hold every realization."""
        if self._written != self.n_real:
            raise RuntimeError(
                f"{self.path}: {self._written} of {self.n_real} realizations written"
            )
        with HDF5_WRITE_LOCK:
            nc, self._nc = self._nc, None
            # read through the open handle (lazily, not dask: a distributed client must not
            # open the file), so the file is opened and closed once
            with xr.open_dataset(xr.backends.NetCDF4DataStore(nc)) as ds:
                before = dict(ds.attrs)
                names = set(ds.variables)
                done = finish(ds)
                if set(done.variables) != names:
                    raise RuntimeError("a model's finish may only set attributes of a BlockFile")
                after = dict(done.attrs)
                for k in set(before) - set(after):
                    nc.delncattr(k)
                for k, v in after.items():
                    if k not in before or not _same(before[k], v):
                        nc.setncattr(k, v)
        os.replace(self.tmp, self.path)
        self._closed = True
        return self.path

    def discard(self) -> None:
        """Remove the unfinished file (a failed or interrupted run)."""
        with HDF5_WRITE_LOCK:
            self._closed = True
            nc, self._nc = self._nc, None
            if nc is not None:
                with contextlib.suppress(RuntimeError, OSError):
                    nc.close()
        with contextlib.suppress(FileNotFoundError):
            self.tmp.unlink()


def _same(a, b) -> bool:
    try:
        return bool(np.all(np.asarray(a) == np.asarray(b))) and np.shape(a) == np.shape(b)
    except (TypeError, ValueError):
        return False


def combine_shards(paths: list[Path], point: RunPoint) -> xr.Dataset:
    """The finished result from a run's shards: realizations concatenated (or moments
    combined), then finished by the model, so totals cover every chunk whatever the output
    mode; the provenance is the run's, not a shard's.

    Shards of realizations stay lazy (one dask chunk per shard), so writing the combined
    file streams shard by shard instead of holding the whole ensemble; the caller writes it
    and then closes the shards (``ds.close()``)."""

    def part(p: Path, lazy: bool) -> xr.Dataset:
        if lazy:
            return xr.open_dataset(p, engine="netcdf4", chunks={})
        with xr.open_dataset(p, engine="netcdf4") as ds:
            return ds.load()

    if point.reduced:
        from ..products import combine_moments, finish_moments

        ds = finish_moments(combine_moments([part(p, False) for p in paths]))
        ds.attrs.pop("moment_count", None)
    else:
        parts = [part(p, True) for p in paths]
        ds = concat_blocks(parts)
        if len(parts) > 1:  # one part is the dataset itself, which closes its own file
            ds.set_close(lambda: [p.close() for p in parts])
    for k in SHARD_ATTRS:
        ds.attrs.pop(k, None)
    return point.model.finish(point.scene, ds, True)


class NetCDFSink:
    """The result file ``out`` of the run of ``point``, with its shard folder as the resume
    record (the sink protocol of :mod:`pipeline.io.sinks`)."""

    def __init__(self, out: Path, point: RunPoint, key: str, *, float32: bool = False,
                 complevel: int = 0):  # fmt: skip
        self.out, self.point = out, point
        self.float32, self.complevel = float32, complevel
        self.file = None
        if not point.reduced:
            self.file = BlockFile(out, point.realizations, float32=float32,
                                  realization_chunk=point.chunk, complevel=complevel)  # fmt: skip
        self.shards = ShardFolder(out, point, key, float32=float32, kept=False)

    def todo(self, progress: Callable[[int], None] | None = None):
        return self.shards.todo(progress)

    def writer(self, threads: int | None) -> Callable[[range, xr.Dataset], None]:
        """On this process's threads: the shard, then the block into the file; on a
        cluster: the shard only (the file is this process's: :meth:`landed`)."""
        if threads is None or self.file is None:
            return self.shards.write
        shard, file = self.shards.write, self.file

        def write(block: range, ds: xr.Dataset) -> None:
            shard(block, ds)
            file.write(block, ds)

        return write

    def landed(self, block: range) -> None:
        """A cluster's block: into the file from its shard."""
        if self.file is not None:
            self.file.write_shard(block, shard_path(self.shards.folder, block))

    def close(self, finish: Callable[[xr.Dataset], xr.Dataset]) -> Path:
        if self.file is not None:
            for block, path in self.shards.found:  # finished by an earlier, interrupted run
                self.file.write_shard(block, path)
            self.file.close(finish)
        else:
            combined = combine_shards(self.shards.paths(), self.point)
            try:
                write_atomic(combined, self.out, float32=self.float32,
                             realization_chunk=self.point.chunk,
                             complevel=self.complevel)  # fmt: skip
            finally:
                combined.close()
        self.shards.remove()
        return self.out

    def discard(self) -> None:
        if self.file is not None:
            self.file.discard()
        self.shards.discard()

    def report(self) -> None:
        self.shards.report()
