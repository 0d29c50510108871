"""The shard folder: one NetCDF file per block of a run, each complete or absent.

A run's shards live in ``out.shards``, named by their realizations
(``r000000000-000000100.nc``). A shard is written to a temporary name and renamed, so a shard
that exists is complete; it carries the key of the computation that made it (scene, seed,
precision, code) and a checksum of its data, so a rerun reuses only its own valid shards and
recomputes any other file under a block's name, never merges it. The folder is the resume
record of a NetCDF run (:mod:`.netcdf`) and, kept (``--keep-shards``), a result of its own
(:class:`ShardFolder`), marked complete by its manifest once every shard is in it.
"""

from __future__ import annotations

import contextlib
import json
import os
import re
import shutil
import warnings
from collections.abc import Callable, Iterator
from dataclasses import dataclass
from pathlib import Path

import xarray as xr

from ..errors import ShardWarning
from ..point import RunPoint
from ..runs import blocks
from ..store import data_checksum, write_atomic

SHARD_NAME = re.compile(r"r(\d{9})-(\d{9})\.nc")
#: written into a shard folder kept as the result once every shard is in it
MANIFEST = "MANIFEST.json"


def shard_dir_for(out: Path) -> Path:
    return out.with_name(out.name + ".shards")


def shard_path(folder: Path, block: range) -> Path:
    return folder / f"r{block.start:09d}-{block.stop:09d}.nc"


def prune_shards(folder: Path, n_real: int, chunk: int) -> list[str]:
    """Remove from ``folder`` every shard that is not a block of this run's plan (another
    realization count or chunk: never left to be merged by ``open_mfdataset``) and the
    completion manifest of an earlier run; return the names removed."""
    (folder / MANIFEST).unlink(missing_ok=True)
    removed = []
    for path in folder.glob("r*.nc"):
        m = SHARD_NAME.fullmatch(path.name)
        if m is not None:
            a, b = int(m[1]), int(m[2])
            if a % chunk == 0 and a < n_real and b == min(a + chunk, n_real):
                continue
        path.unlink()
        removed.append(path.name)
    return sorted(removed)


def write_manifest(folder: Path, point: RunPoint, key: str) -> Path:
    """Mark a shard folder complete: what it holds and what made it (atomically)."""
    from ..provenance import provenance

    record = {
        "complete": True,
        "realizations": point.realizations,
        "chunk": point.chunk,
        "shards": -(-point.realizations // point.chunk),
        "shard_key": key,
        "open_with": f"xarray.open_mfdataset('{folder.name}/r*.nc')",
        **{k: v for k, v in provenance(point.scene).items() if isinstance(v, str | int | float)},
    }
    path = folder / MANIFEST
    tmp = folder / f".{MANIFEST}.{os.getpid()}.tmp"
    tmp.write_text(json.dumps(record, indent=1, sort_keys=True))
    os.replace(tmp, path)
    return path


def shard_folder_state(folder: Path) -> dict:
    """What a shard folder holds: its manifest if the run completed, else the shard count
    of a run that did not finish ({'complete': False, 'shard_files': n})."""
    manifest = folder / MANIFEST
    n = sum(1 for p in folder.glob("r*.nc") if SHARD_NAME.fullmatch(p.name))
    if manifest.is_file():
        try:
            record = json.loads(manifest.read_text())
        except (OSError, ValueError):
            record = None
        if isinstance(record, dict) and record.get("complete") is True:
            return {**record, "shard_files": n}
    return {"complete": False, "shard_files": n}


def shard_status(path: Path, key: str, block: range) -> str:
    """'valid' (reuse it), 'foreign' (another computation's: scene, seed, block, precision
    or code) or 'damaged' (unreadable, truncated, or its data fail the checksum it was
    written with). Only a valid shard is ever merged."""
    try:
        with xr.open_dataset(path, engine="netcdf4") as ds:
            a = ds.attrs
            if a.get("shard_key") != key:
                return "foreign"
            if (
                int(a.get("shard_start", -1)) != block.start
                or int(a.get("shard_stop", -1)) != block.stop
            ):
                return "foreign"
            n = len(block)
            if ds.sizes.get("realization") != n and int(a.get("moment_count", -1)) != n:
                return "damaged"
            ds.load()
            return "valid" if a.get("data_crc32") == data_checksum(ds) else "damaged"
    except Exception:  # netCDF4/HDF5 raise many kinds for a damaged file
        return "damaged"


@dataclass(frozen=True)
class ShardWriter:
    """Writes a block's shard: what a task calls, on this process's threads or on a
    cluster's worker (plain fields: it travels to the worker)."""

    folder: Path
    key: str
    float32: bool
    complevel: int

    def __call__(self, block: range, ds: xr.Dataset) -> None:
        ds.attrs.update({"shard_key": self.key, "shard_start": block.start,
                         "shard_stop": block.stop})  # fmt: skip
        ds.attrs["data_crc32"] = data_checksum(ds, self.float32)
        write_atomic(ds, shard_path(self.folder, block), float32=self.float32,
                     realization_chunk=len(block), complevel=self.complevel)  # fmt: skip


class ShardFolder:
    """The shard folder of the run of ``point`` into ``out``: its plan, the blocks it already
    holds, and the shards written into it (the sink protocol of :mod:`pipeline.io.sinks`, the
    folder itself the result when ``kept``).

    ``complevel``: the zlib level of a kept folder's shards; a folder that is only the
    resume record is written uncompressed (it is combined and deleted)."""

    def __init__(self, out: Path, point: RunPoint, key: str, *, float32: bool = False,
                 complevel: int = 0, kept: bool = True):  # fmt: skip
        self.out, self.point, self.key, self.kept = out, point, key, kept
        self.folder = shard_dir_for(out)
        self.folder.mkdir(parents=True, exist_ok=True)
        self.write = ShardWriter(self.folder, key, float32, complevel if kept else 0)
        self.found: list[tuple[range, Path]] = []  # valid shards of an earlier run
        self._recomputed: dict[str, list] = {"foreign": [0, []], "damaged": [0, []]}
        stray = prune_shards(self.folder, point.realizations, point.chunk)
        if stray:
            more = ", ..." if len(stray) > 5 else ""
            warnings.warn(
                f"{len(stray)} shard(s) in {str(self.folder)!r} are not blocks of this run "
                f"({', '.join(stray[:5])}{more}): removed them",
                ShardWarning,
                stacklevel=4,
            )

    def paths(self) -> list[Path]:
        """Every shard of the plan, in order."""
        return [shard_path(self.folder, b) for b in self.plan()]

    def plan(self) -> Iterator[range]:
        return blocks(range(self.point.realizations), self.point.chunk)

    def todo(self, progress: Callable[[int], None] | None = None) -> Iterator[range]:
        """The blocks still to compute, in order, checked lazily (the block list of a large
        run is never held): a valid shard is kept (counted to ``progress``), any other file
        under a block's name is deleted, never merged."""
        for block in self.plan():
            path = shard_path(self.folder, block)
            if path.exists():
                status = shard_status(path, self.key, block)
                if status == "valid":
                    self.found.append((block, path))
                    if progress is not None:
                        progress(len(block))
                    continue
                count, names = self._recomputed[status]
                self._recomputed[status][0] = count + 1
                if len(names) < 5:
                    names.append(path.name)
                path.unlink()
            yield block

    def writer(self, threads: int | None) -> Callable[[range, xr.Dataset], None]:
        return self.write

    def landed(self, block: range) -> None:
        """Nothing to do: the shard is the block's record."""

    def close(self, finish: Callable[[xr.Dataset], xr.Dataset]) -> Path:
        """Mark the folder complete; a result file of an earlier run under the same name
        would stand beside it as if it were this run's, so it goes."""
        write_manifest(self.folder, self.point, self.key)
        self.out.unlink(missing_ok=True)
        return self.folder

    def discard(self) -> None:
        """A failed run keeps its finished shards for a rerun; a folder with none goes."""
        with contextlib.suppress(OSError):
            self.folder.rmdir()

    def remove(self) -> None:
        shutil.rmtree(self.folder)

    def report(self) -> None:
        """Warn of the shards this run did not reuse (one warning a kind)."""
        for status, (count, names) in self._recomputed.items():
            if count:
                what = (
                    "made by another scene, seed, precision or code"
                    if status == "foreign"
                    else "unreadable or failing their checksum"
                )
                more = ", ..." if count > len(names) else ""
                warnings.warn(
                    f"{count} shard(s) in {str(self.folder)!r} {what}: recomputed them "
                    f"({', '.join(names)}{more})",
                    ShardWarning,
                    stacklevel=3,
                )
        self._recomputed = {"foreign": [0, []], "damaged": [0, []]}
