"""A run's working store: one Zarr (format 3) store, written once, block by block, by the
task that computed each block, on threads or on a ``dask.distributed`` cluster alike.

Why: a run into NetCDF writes every block twice, as its shard (the resume record) and into
the result, and on a cluster every block passes through the client, since HDF5 takes no
parallel writes without MPI. In a chunked Zarr store every realization block is its own
chunk objects: a task writes its region directly (a shared file system is assumed), and a
finished region, with its record, is its own resume record.

Layout of ``OUT.zarr`` (docs/ensembles.md):

- the result's variables, coordinates and CF attributes, as the NetCDF result has them,
  chunked along ``realization`` by the ensemble's chunk (whole along the other dimensions),
  uncompressed unless ``--compress`` (zstd at that level); consolidated metadata;
- the group ``binstress`` (xarray opens the root group only, so a colleague never sees
  it): its attributes say what made the store (the shard key: scene, seed, precision and
  code) and its plan (realizations, chunk), and ``complete`` once every block is in and
  the attributes that need every realization are set; its array ``crc32`` (one element a
  chunk, one chunk a block) holds each finished block's CRC-32 of its data as stored,
  written after the block's region (0: not written).

A killed run resumes from the blocks whose record is there and whose data, read back,
still has the recorded checksum; a block that was being written when the kill came has no
record and is written again (its region is its own chunks, so nothing else is touched).
"""

from __future__ import annotations

import contextlib
import fcntl
import hashlib
import os
import shutil
import struct
import threading
import uuid
import warnings
from collections.abc import Callable, Iterator
from pathlib import Path
from typing import Any

import numpy as np
import xarray as xr

from ..errors import OutputPathError, ShardWarning
from ..storable import check_storable
from ..units import cf_attributes

SUFFIX = ".zarr"
META = "binstress"  # the store's own group
_LOCKS: dict[str, threading.Lock] = {}
_HANDLES: dict[tuple, Any] = {}  # (what, store, process, run id) -> open arrays, flags
_LOCKS_GUARD = threading.Lock()


def is_store_path(path: str | Path) -> bool:
    return Path(path).suffix == SUFFIX


def _group(path: Path, mode: str = "r"):
    import zarr

    with _quiet():
        return zarr.open_group(path / META, mode=mode, zarr_format=3)


def _record(path: Path) -> dict[str, Any]:
    """The store's own attributes (its group ``binstress``), {} for a folder without."""
    if not (path / META / "zarr.json").is_file():
        return {}
    try:
        return dict(_group(path).attrs)
    except Exception:  # a damaged record is no record
        return {}


def is_binstress_store(path: str | Path) -> bool:
    """A folder binstress made as a store (its group ``binstress``)."""
    return bool(_record(Path(path)).get("shard_key"))


def store_state(path: str | Path) -> dict[str, Any]:
    """What a store holds: its run record, blocks recorded, and whether it completed."""
    p = Path(path)
    run = _record(p)
    blocks = 0
    if run:
        try:
            blocks = int(np.count_nonzero(_group(p)["crc32"][:]))
        except Exception:
            blocks = 0
    return {**run, "blocks_recorded": blocks, "complete": bool(run.get("complete"))}


def metadata_digest(path: str | Path) -> str:
    """SHA-256 over every ``zarr.json`` of the store but its own group's (names and bytes,
    in order): what the variables, their codecs and attributes were when binstress finished
    the store. A changed one (an added ``scale_factor``, a garbled codec) changes it."""
    p = Path(path)
    h = hashlib.sha256()
    for f in sorted(p.rglob("zarr.json")):
        rel = f.relative_to(p)
        if rel.parts[0] == META:
            continue
        h.update(str(rel).encode() + b"\0" + f.read_bytes() + b"\0")
    return h.hexdigest()


def _realization_arrays(root) -> dict[str, tuple[Any, int]]:
    """{name: (array, realization axis)} of a store's variables along realization (but the
    realization coordinate itself)."""
    out = {}
    for name, arr in root.arrays():
        dims = tuple(arr.metadata.dimension_names or ())
        if "realization" in dims and name != "realization":
            out[name] = (arr, dims.index("realization"))
    return out


def _block_record(arrays: dict[str, tuple[Any, int]], block: range) -> int:
    """The record of ``block`` from its data as stored (:func:`_block_checksum`)."""
    part = {k: a[_region_index(a, ax, block)] for k, (a, ax) in arrays.items()}
    return _block_checksum({k: _crc32c(v) for k, v in part.items()}, part)


def damaged_blocks(path: str | Path) -> list[range]:
    """The recorded blocks whose data, read back, no longer have their recorded checksum
    (a chunk file removed, truncated or changed): every block is read once."""
    import zarr

    p = Path(path)
    rec = _record(p)
    n, chunk = int(rec["realizations"]), int(rec["chunk"])
    with _quiet():
        crc = _group(p)["crc32"][:]
        arrays = _realization_arrays(zarr.open_group(p, mode="r", zarr_format=3))
    bad = []
    for i, want in enumerate(crc):
        block = range(i * chunk, min((i + 1) * chunk, n))
        try:
            ok = int(want) == _block_record(arrays, block)
        except Exception:  # a chunk that does not decode, or fails its own checksum
            ok = False
        if not ok:
            bad.append(block)
    return bad


def check_whole(path: str | Path) -> None:
    """Refuse, in one line, a finished store that is not as binstress finished it: its
    metadata changed, or a block's data no longer match their record."""
    p = Path(path)
    name = str(path)
    rec = _record(p)
    want = rec.get("metadata_sha256")
    if not want:
        raise OutputPathError(
            f"file = {name!r}: the store records no digest of its metadata (made by an older "
            "binstress); run the command that made it again"
        )
    if metadata_digest(p) != want:
        raise OutputPathError(
            f"file = {name!r}: the store's metadata (a zarr.json) changed after binstress "
            "wrote it; run the command that made it again to rebuild it"
        )
    bad = damaged_blocks(p)
    if bad:
        raise OutputPathError(
            f"file = {name!r}: {len(bad)} block(s) of the store are missing or damaged "
            f"(first: realizations {bad[0].start}-{bad[0].stop - 1}); run the command that "
            "made it again to rewrite them"
        )


def _process_lock(path: Path) -> threading.Lock:
    with _LOCKS_GUARD:
        return _LOCKS.setdefault(str(path.resolve()), threading.Lock())


@contextlib.contextmanager
def _file_lock(path: Path) -> Iterator[None]:
    """An exclusive lock across processes (the workers of a cluster share the folder)."""
    path.parent.mkdir(parents=True, exist_ok=True)
    fd = os.open(path, os.O_RDWR | os.O_CREAT, 0o644)
    try:
        fcntl.flock(fd, fcntl.LOCK_EX)
        yield
    finally:
        os.close(fd)


def _along_realization(ds: xr.Dataset) -> list[str]:
    return [str(n) for n, v in ds.variables.items() if "realization" in v.dims]


def _region_index(arr, axis: int, block: range) -> tuple:
    index = [slice(None)] * arr.ndim
    index[axis] = slice(block.start, block.stop)
    return tuple(index)


def _region(ds: xr.Dataset) -> xr.Dataset:
    """What a block writes into its region: its variables along realization."""
    drop = [n for n, v in ds.variables.items() if "realization" not in v.dims]
    return ds.drop_vars(drop)


def _crc32c(a: np.ndarray) -> int:
    """CRC-32C of an array's bytes in C order (hardware-accelerated, several times zlib's
    CRC-32; a whole-field block is tens of MB)."""
    import crc32c

    return crc32c.crc32c(memoryview(np.ascontiguousarray(a)).cast("B"))


def _block_checksum(crcs: dict[str, int], values: dict[str, Any]) -> int:
    """A block's record: CRC-32C over each variable's name, stored dtype, shape and the
    CRC-32C of its data as stored (``crcs``), names in order; the same from the block in
    memory and read back; never 0 (0 marks a block not written)."""
    import crc32c

    text = "".join(
        f"{n}|{np.dtype(values[n].dtype).str}|{tuple(values[n].shape)}|{crcs[n]:08x}|"
        for n in sorted(crcs)
    )
    return crc32c.crc32c(text.encode()) or 1


def _write_chunk_file(path: Path, data: np.ndarray, tail: bytes) -> None:
    """``path`` holds the bytes of ``data`` (C order) then ``tail``, whole or not at all:
    written to a temporary file beside it and renamed into place."""
    path.parent.mkdir(parents=True, exist_ok=True)
    tmp = path.with_name(f".{path.name}.{os.getpid()}.{threading.get_ident()}.partial")
    try:
        with open(tmp, "xb") as f:
            f.write(memoryview(np.ascontiguousarray(data)).cast("B"))
            f.write(tail)
        os.replace(tmp, path)
    except BaseException:
        tmp.unlink(missing_ok=True)
        raise


def _stored(a: Any, dtype: np.dtype) -> np.ndarray:
    """``a`` as stored: as it is in its own dtype, else cast (check_storable refused what
    float32 cannot hold)."""
    a = np.asarray(getattr(a, "values", a))
    return a if a.dtype == dtype else a.astype(dtype, casting="unsafe")


def _direct_chunks(arr, axis: int) -> str | None:
    """The folder of ``arr``'s chunk files if a block can be written as its chunk file
    directly, else None: realization first, whole along the other axes, and encoded as
    the bytes codec (little-endian) then CRC-32C and nothing else, so that a chunk file is
    the block's bytes in C order and their CRC-32C, little-endian (the Zarr v3 codecs'
    specifications). Compressed stores go through zarr."""
    from zarr.codecs import BytesCodec, Crc32cCodec

    codecs = tuple(arr.metadata.codecs)
    plain = (
        axis == 0
        and len(codecs) == 2
        and isinstance(codecs[0], BytesCodec)
        and (codecs[0].endian is None or codecs[0].endian.value == "little")
        and isinstance(codecs[1], Crc32cCodec)
        and tuple(arr.metadata.chunk_grid.chunk_shape[1:]) == tuple(arr.shape[1:])
        and arr.dtype.byteorder in "=<|"
        and np.little_endian
    )
    return arr.path if plain else None


class ZarrSink:
    """The store at ``path`` of a run of ``n_real`` realizations in blocks of ``chunk``.

    Plain attributes only, so that a task on a distributed worker gets a copy and writes
    through it; the locks are per process (threads) and per file (processes).
    """

    def __init__(
        self,
        path: str | Path,
        n_real: int,
        chunk: int,
        key: str,
        *,
        float32: bool = False,
        complevel: int = 0,
    ):
        self.path = Path(path)
        self.n_real = n_real
        self.chunk = chunk
        self.key = key
        self.float32 = float32
        self.complevel = complevel
        # this run, in every process its sink reaches: what a process keeps open or knows
        # of a store (arrays, defined) is this run's, never an earlier run's at the path
        self.run_id = uuid.uuid4().hex

    def __dask_tokenize__(self):
        return ("ZarrSink", str(self.path), self.key, self.n_real, self.chunk)

    # --- the plan and its records ------------------------------------------------------

    def prepare(self) -> list[str]:
        """Before a run: a store of another run (scene, seed, precision, code or plan) is
        emptied, since its blocks are not this run's; the completion mark of an earlier run
        is removed. Returns what was found that is not reused (for the warning)."""
        import zarr

        found: list[str] = []
        state = store_state(self.path)
        plan = {"shard_key": self.key, "realizations": self.n_real, "chunk": self.chunk,
                "float32": self.float32}  # fmt: skip
        changed = bool(state.get("complete")) and state.get("metadata_sha256") != (
            metadata_digest(self.path) if self.path.exists() else None
        )
        if self.path.exists() and (changed or any(state.get(k) != v for k, v in plan.items())):
            if changed:
                found.append("metadata changed after binstress wrote it")
            elif state.get("blocks_recorded"):
                found.append(
                    f"{state['blocks_recorded']} block(s) of another run (another scene, "
                    "seed, precision, code or plan)"
                )
            shutil.rmtree(self.path)
        self.path.mkdir(parents=True, exist_ok=True)
        n_blocks = -(-self.n_real // self.chunk)
        if not state or found or changed or any(state.get(k) != v for k, v in plan.items()):
            with _quiet():
                g = zarr.open_group(self.path / META, mode="w", zarr_format=3)
                g.create_array("crc32", shape=(n_blocks,), chunks=(1,), dtype="uint32",
                               fill_value=0, compressors=None)  # fmt: skip
                g.attrs.update({**plan, "complete": False, "defined": False})
        else:
            _group(self.path, "r+").attrs["complete"] = False
        self._found = found
        return found

    # --- the sink protocol (pipeline.io) ------------------------------------------------

    def todo(self, progress: Callable[[int], None] | None = None) -> Iterator[range]:
        """The blocks not recorded valid, in order (the valid ones counted to
        ``progress``); a damaged block's record is cleared, and it is written again."""
        self._damaged: list[str] = []
        for a in range(0, self.n_real, self.chunk):
            block = range(a, min(a + self.chunk, self.n_real))
            status = self.status(block)
            if status == "valid":
                if progress is not None:
                    progress(len(block))
                continue
            if status == "damaged":
                self._damaged.append(f"r{block.start}-{block.stop}")
            yield block

    def writer(self, threads: int | None) -> Callable[[range, xr.Dataset], None]:
        """What a task calls with its block: :meth:`write`, through a writer thread of this
        process when the tasks are its ``threads`` (None: a cluster's worker, which writes
        the block itself)."""
        if threads is not None:
            self.start_writer(depth=threads)
        return self.write

    def landed(self, block: range) -> None:
        """Nothing to do: the task wrote the block and its record."""

    def discard(self) -> None:
        """An interrupt: what was handed over is written still (the error that ended the
        run, if any, is the one to report); the recorded blocks are the resume record."""
        with contextlib.suppress(Exception):
            self.stop_writer()

    def report(self) -> None:
        """Warn of what the store held that this run did not reuse."""
        found, damaged = getattr(self, "_found", []), getattr(self, "_damaged", [])
        if found:
            warnings.warn(
                f"{str(self.path)!r}: emptied the store, which held {'; '.join(found)}; "
                "every block is computed for this run",
                ShardWarning,
                stacklevel=3,
            )
        if damaged:
            more = ", ..." if len(damaged) > 5 else ""
            warnings.warn(
                f"{str(self.path)!r}: {len(damaged)} block(s) failing their checksum: "
                f"written again ({', '.join(damaged[:5])}{more})",
                ShardWarning,
                stacklevel=3,
            )
        self._found, self._damaged = [], []

    def _index(self, block: range) -> int:
        return block.start // self.chunk

    def status(self, block: range) -> str:
        """'valid' (its checksum is recorded and its data, read back, still have it),
        'missing' or 'damaged' (recorded, but the data read back differ or cannot be
        read: written again)."""
        crc = int(self._crc()[self._index(block)])
        if crc == 0:
            return "missing"
        h = self._handles()
        try:  # each chunk's own CRC-32C (its codec) is checked by zarr as it decodes
            ok = crc == _block_record({n: (h[n], self._axes[n]) for n in self._dtypes}, block)
        except Exception:  # a chunk that does not decode, or fails its own checksum
            ok = False
        if not ok:
            self._crc()[self._index(block)] = 0
        return "valid" if ok else "damaged"

    # --- writing ------------------------------------------------------------------------

    def write(self, block: range, ds: xr.Dataset) -> None:
        """Write the realizations ``block`` of ``ds`` (a block's labelled dataset) into
        their region, then their record; the first block to arrive defines the store.
        With a writer started (:meth:`start_writer`, threaded runs) the block is handed to
        it and this returns at once, so that the task's thread goes back to the kernel
        while the disk takes the block; the writer defines the store too, so that no
        task waits for that (the other thread's first block would wait on it;
        docs/ensembles.md)."""
        check_storable(ds, self.float32)
        writer = getattr(self, "_writer", None)
        if writer is not None:
            writer.put(block, ds)
        else:
            self._write_block(block, ds)

    def _write_block(self, block: range, ds: xr.Dataset) -> None:
        with _process_lock(self.path):
            if not self._defined():
                lock = self.path.with_name(f".{self.path.name}.define.lock")
                with _file_lock(lock):
                    if not self._defined():
                        self._define(ds)
                        self._remember("defined", True)
        self._handles()
        values = {n: _stored(ds[n].variable, self._dtypes[n]) for n in self._dtypes}
        del ds
        self._write_values(block, values)

    def _write_values(self, block: range, values: dict[str, np.ndarray]) -> None:
        h = self._handles()
        crcs = {}
        for name, v in values.items():
            arr, axis = h[name], self._axes[name]
            crcs[name] = _crc32c(v)
            folder = self._direct[name]
            chunk = arr.metadata.chunk_grid.chunk_shape[0]
            whole = len(block) == chunk or (len(block) < chunk and block.stop == arr.shape[0])
            if folder is not None and block.start % chunk == 0 and whole:
                # the block is one chunk: its file written from the block's own memory,
                # with the checksum just computed (zarr's encoder fills a new chunk, copies
                # the block in and copies it again to append the checksum: with the page
                # cache, most of the store's overhead, docs/ensembles.md); the run's last chunk is
                # padded with the fill value, as zarr stores an edge chunk
                data, crc = v, crcs[name]
                if len(block) < chunk:
                    data = np.empty((chunk, *v.shape[1:]), v.dtype)
                    data[: len(block)] = v
                    data[len(block) :] = arr.metadata.fill_value
                    crc = _crc32c(data)
                coords = (block.start // chunk,) + (0,) * (v.ndim - 1)
                key = arr.metadata.encode_chunk_key(coords)
                _write_chunk_file(self.path / folder / key, data, struct.pack("<I", crc))
            else:  # straight into the array, opened once a process
                arr[_region_index(arr, axis, block)] = v
        self._crc()[self._index(block)] = _block_checksum(crcs, values)

    def start_writer(self, depth: int) -> None:
        """Write blocks on a thread of their own, at most ``depth`` waiting (the tasks
        wait beyond that: memory stays bounded)."""
        self._writer = _Writer(self._write_block, depth)

    def stop_writer(self) -> None:
        """Wait for the blocks handed over to be written (on an interrupt too: they are
        finished work), then raise what the writer met, if anything."""
        writer = getattr(self, "_writer", None)
        if writer is not None:
            self._writer = None
            writer.close()

    def __getstate__(self):  # a task on a cluster gets the sink, not this process's writer
        state = dict(self.__dict__)
        state.pop("_writer", None)
        return state

    def _defined(self) -> bool:
        """The store is defined: known to this process, or said by its record."""
        if _HANDLES.get(self._cache_key("defined")):
            return True
        defined = bool(_record(self.path).get("defined"))
        if defined:
            self._remember("defined", True)
        return defined

    def _cache_key(self, what: str) -> tuple:
        return (what, str(self.path.resolve()), os.getpid(), self.run_id)

    def _remember(self, what: str, value: Any) -> None:
        """Keep ``value`` for this process and run; what earlier runs at the path left goes
        (a worker of a cluster lives through many runs)."""
        k = self._cache_key(what)
        with _LOCKS_GUARD:
            for old in [o for o in _HANDLES if o[1] == k[1] and o[3] != self.run_id]:
                del _HANDLES[old]
            _HANDLES[k] = value

    def _crc(self):
        """The record array ``binstress/crc32``, opened once a process."""
        k = self._cache_key("crc")
        with _LOCKS_GUARD:
            arr = _HANDLES.get(k)
        if arr is None:
            arr = _group(self.path, "r+")["crc32"]
            self._remember("crc", arr)
        return arr

    def _handles(self) -> dict[str, Any]:
        """This process's open arrays of the defined store (the variables along
        realization, but the realization coordinate itself), with their stored dtypes and
        realization axes (set on ``self``)."""
        import zarr

        k = self._cache_key("arrays")
        with _LOCKS_GUARD:
            cached = _HANDLES.get(k)
        if cached is None:
            with _quiet():
                found = _realization_arrays(zarr.open_group(self.path, mode="r+", zarr_format=3))
                arrays = {n: a for n, (a, _) in found.items()}
                dtypes = {n: a.dtype for n, (a, _) in found.items()}
                axes = {n: ax for n, (_, ax) in found.items()}
            if not arrays:
                raise RuntimeError(f"{self.path}: the store is not defined yet")
            direct = {n: _direct_chunks(a, axes[n]) for n, a in arrays.items()}
            cached = (arrays, dtypes, axes, direct)
            self._remember("arrays", cached)
        arrays, self._dtypes, self._axes, self._direct = cached
        return arrays

    def _define(self, ds: xr.Dataset) -> None:
        """The store's variables from a block's structure, ``n_real`` realizations long,
        no data written yet but the coordinates that do not run along realization."""
        import dask.array as da

        bad = [n for n in _along_realization(ds) if ds[n].dtype.kind not in "biuf"]
        if bad:
            raise TypeError(f"a store holds numbers only along realization, not {bad}")
        # what a define that was killed part-way left goes first (no block is written before
        # the store is defined, so nothing of value is here yet)
        for child in self.path.iterdir():
            if child.name == META:
                continue
            if child.is_dir():
                shutil.rmtree(child)
            else:
                child.unlink()
        ds = cf_attributes(ds)  # a store's block carries no shard attributes
        if self.float32:
            ds = ds.assign_attrs(storage_dtype="float32")
        template = {}
        encoding: dict[str, dict[str, Any]] = {}
        for name in _along_realization(ds):
            if name == "realization":  # written whole, below
                continue
            var = ds[name]
            shape = tuple(self.n_real if d == "realization" else n for d, n in var.sizes.items())
            chunks = tuple(min(self.chunk, self.n_real) if d == "realization" else n
                           for d, n in var.sizes.items())  # fmt: skip
            dtype = var.dtype
            if self.float32 and dtype == np.float64:
                dtype = np.dtype(np.float32)
            template[name] = xr.Variable(
                var.dims, da.zeros(shape, dtype=var.dtype, chunks=chunks), var.attrs
            )
            encoding[name] = {"chunks": chunks, "dtype": dtype,
                              "compressors": chunk_codecs(self.complevel)}  # fmt: skip
        coords = {c: ds[c].variable for c in ds.coords if "realization" not in ds[c].dims}
        real = ds["realization"]
        coords["realization"] = xr.Variable(
            ("realization",), np.arange(self.n_real, dtype=real.dtype), real.attrs
        )
        shell = xr.Dataset(
            {n: v for n, v in template.items() if n in ds.data_vars},
            coords={**coords, **{n: v for n, v in template.items() if n in ds.coords}},
            attrs=ds.attrs,
        )
        for c in shell.coords:
            if shell[c].dtype.kind == "f" and c not in encoding:
                encoding[c] = {"_FillValue": None}
        with _quiet():
            shell.to_zarr(self.path, compute=False, mode="a", zarr_format=3,
                          consolidated=False, encoding=encoding)  # fmt: skip
        _group(self.path, "r+").attrs["defined"] = True

    def close(self, finish: Callable[[xr.Dataset], xr.Dataset]) -> Path:
        """Set the attributes ``finish`` (the model's, on the whole result) adds or
        changes, consolidate the metadata and mark the store complete; every block must
        be recorded. Waits for the writer thread first, and raises what it met."""
        import zarr

        self.stop_writer()
        missing = int(np.count_nonzero(_group(self.path)["crc32"][:] == 0))
        if missing:
            raise RuntimeError(f"{self.path}: {missing} block(s) not written")
        # the temporaries of chunk files a kill interrupted (their blocks were rewritten)
        for tmp in self.path.rglob("*.partial"):
            tmp.unlink(missing_ok=True)
        with _quiet(), xr.open_zarr(self.path, consolidated=False) as ds:
            before = dict(ds.attrs)
            after = dict(finish(ds).attrs)
        with _quiet():
            group = zarr.open_group(self.path, mode="r+", zarr_format=3)
            for k in set(before) - set(after):
                del group.attrs[k]
            group.attrs.update({k: _plain(v) for k, v in after.items()})
            zarr.consolidate_metadata(self.path, zarr_format=3)
        meta = _group(self.path, "r+")
        meta.attrs.update({"metadata_sha256": metadata_digest(self.path), "complete": True})
        self.path.with_name(f".{self.path.name}.define.lock").unlink(missing_ok=True)
        return self.path


class _Writer:
    """One thread writing blocks from a bounded queue; its first error is raised by
    :meth:`close` (and makes every later :meth:`put` raise it at once)."""

    def __init__(self, write: Callable[[range, Any], None], depth: int):
        import queue

        self._write = write
        self._queue: queue.Queue = queue.Queue(maxsize=max(1, depth))
        self._error: BaseException | None = None
        self._thread = threading.Thread(target=self._run, name="binstress-store", daemon=True)
        self._thread.start()

    def _run(self) -> None:
        while True:
            item = self._queue.get()
            if item is None:
                return
            if self._error is None:
                try:
                    self._write(*item)
                except BaseException as exc:  # handed to the run by close()
                    self._error = exc

    def put(self, block: range, item: Any) -> None:
        if self._error is not None:
            raise self._error
        self._queue.put((block, item))

    def close(self) -> None:
        self._queue.put(None)
        self._thread.join()
        if self._error is not None:
            raise self._error


def chunk_codecs(complevel: int = 0) -> tuple:
    """Bytes-to-bytes codecs of every chunk: zstd at ``complevel`` (0: none), then CRC-32C,
    so that a flipped byte in a chunk fails as it is read, by any reader."""
    from zarr.codecs import Crc32cCodec, ZstdCodec

    crc = Crc32cCodec()
    return (ZstdCodec(level=int(complevel)), crc) if complevel else (crc,)


def _plain(v: Any) -> Any:
    if isinstance(v, np.generic):
        return v.item()
    if isinstance(v, np.ndarray):
        return v.tolist()
    return v


@contextlib.contextmanager
def _quiet() -> Iterator[None]:
    """Zarr's notices about consolidated metadata in format 3 (not yet in its
    specification; xarray reads it) and about data types it has no specification for say
    nothing a user can act on at that moment."""
    with warnings.catch_warnings():
        warnings.filterwarnings("ignore", message=".*[Cc]onsolidated metadata.*")
        # a string coordinate (a sweep over geometry) is stored as zarr's fixed-length
        # UTF-32, which zarr-python reads and the format does not yet specify: said in
        # docs/ensembles.md (share a store as NetCDF: binstress export), not at every run
        warnings.filterwarnings("ignore", message=".*does not have a Zarr V3 specification.*")
        yield


def open_store(path: str | Path) -> xr.Dataset:
    """Open a finished store lazily, as :func:`pipeline.store.open_result` opens a file;
    one-line :class:`OutputPathError` for a folder that is not a finished binstress store."""
    p = Path(path)
    name = str(path)
    if not is_binstress_store(p):
        raise OutputPathError(f"file = {name!r}: a folder that is not a binstress Zarr store")
    st = store_state(p)
    if not st["complete"]:
        raise OutputPathError(
            f"file = {name!r}: the store of a run that did not finish ({st['blocks_recorded']} "
            "block(s) recorded); run the same command again to complete it"
        )
    check_whole(p)
    with _quiet():
        return xr.open_zarr(p, consolidated=True)


def write_store(
    ds: xr.Dataset,
    path: str | Path,
    *,
    key: str,
    realization_chunk: int,
    float32: bool = False,
    complevel: int = 0,
) -> Path:
    """Write a whole dataset (a sweep's combined points, lazily) as a finished store: the
    layout a run's store has, its blocks all recorded complete at once."""
    import zarr

    path = Path(path)
    if path.exists():
        shutil.rmtree(path)
    ds = cf_attributes(ds)
    if float32:
        ds = ds.assign_attrs(storage_dtype="float32")
    codecs = chunk_codecs(complevel)
    encoding: dict[str, dict[str, Any]] = {}
    for name, var in ds.data_vars.items():
        chunks = tuple(min(realization_chunk, n) if d == "realization" else n
                       for d, n in var.sizes.items())  # fmt: skip
        e: dict[str, Any] = {"chunks": chunks, "compressors": codecs}
        if float32 and var.dtype == np.float64:
            e["dtype"] = np.dtype(np.float32)
        encoding[name] = e
    for c in ds.coords:
        if ds[c].dtype.kind == "f":
            encoding[c] = {"_FillValue": None}
    ds = ds.chunk({d: -1 for d in ds.dims if d != "realization"})
    if "realization" in ds.dims:
        ds = ds.chunk({"realization": realization_chunk})
    n_real = int(ds.sizes.get("realization", 0))
    with _quiet():
        ds.to_zarr(path, mode="w", zarr_format=3, consolidated=True, encoding=encoding)
        g = zarr.open_group(path / META, mode="w", zarr_format=3)
        n_blocks = max(1, -(-n_real // realization_chunk))
        g.create_array("crc32", shape=(n_blocks,), chunks=(1,), dtype="uint32",
                       fill_value=0, compressors=None)  # fmt: skip
        g.attrs.update({"shard_key": key, "defined": True,
                        "realizations": n_real, "chunk": realization_chunk})  # fmt: skip
    # each block's record from the data as written, so that a reader finds later damage
    arrays = _realization_arrays(zarr.open_group(path, mode="r", zarr_format=3))
    crc = g["crc32"]
    for i in range(n_blocks):
        block = range(i * realization_chunk, min((i + 1) * realization_chunk, n_real))
        crc[i] = _block_record(arrays, block)
    g.attrs.update({"metadata_sha256": metadata_digest(path), "complete": True})
    return path
