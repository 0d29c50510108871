"""Result files: NetCDF writes that never leave a partial file, safe paths, SI units.

Files are written to a temporary name in the target folder and renamed, so a file that
exists is complete. What a result records about its making is :mod:`pipeline.provenance`.
"""

from __future__ import annotations

import contextlib
import errno
import fcntl
import os
import shutil
import tempfile
import threading
import zlib
from collections.abc import Iterator
from contextlib import contextmanager
from pathlib import Path
from typing import Any

import numpy as np
import xarray as xr

from .errors import (
    LockedError,
    NonFiniteError,  # noqa: F401  (callers catch it from here)
    OutputPathError,
    ResultFileError,
    UnsafePathError,
)
from .storable import check_storable
from .units import SCALES as _SCALES
from .units import cf_attributes, model_unit

# HDF5 (under netCDF4) is not thread-safe: shards written from dask threads take turns
HDF5_WRITE_LOCK = threading.Lock()


# A result file is read only if its declared variables fit in this much memory (a colleague's
# 76 kB file may declare 8 GiB of zeros); raise it with BINSTRESS_MAX_LOAD_BYTES.
MAX_LOAD_BYTES: int | None = None  # None: from the environment, else 4 GiB
DEFAULT_MAX_LOAD_BYTES = 4 * 2**30


def max_load_bytes() -> int:
    """The read limit: :data:`MAX_LOAD_BYTES` if set, else ``BINSTRESS_MAX_LOAD_BYTES`` (a
    whole number of bytes >= 1, e.g. 8589934592), else 4 GiB. A bad value is one
    :class:`ResultFileError` line when a file is opened, not an error at import."""
    if MAX_LOAD_BYTES is not None:
        return MAX_LOAD_BYTES
    text = os.environ.get("BINSTRESS_MAX_LOAD_BYTES")
    if text is None:
        return DEFAULT_MAX_LOAD_BYTES
    t = text.strip()
    if not t.isdigit() or int(t) < 1 or len(t) > 20:
        raise ResultFileError(
            f"BINSTRESS_MAX_LOAD_BYTES = {text!r}: must be a whole number of bytes >= 1 "
            "(e.g. 8589934592 for 8 GiB), or unset for 4 GiB"
        )
    return int(t)


def open_result(path: str | Path, max_bytes: int | None = None, dask: bool = True) -> xr.Dataset:
    """Open a NetCDF result lazily, after checking that it is a regular, non-empty NetCDF
    file whose declared variables fit in ``max_bytes``; one-line :class:`ResultFileError`
    otherwise. Nothing is decoded with pickle or eval: NetCDF holds arrays and attributes.

    ``dask``: variables as dask arrays (one chunk each); False: xarray's own lazy arrays,
    for a reader that loads a variable at a time (``binstress show``) and need not import
    dask."""
    p = Path(path)
    limit = max_load_bytes() if max_bytes is None else max_bytes
    name = str(path)
    if not p.exists():
        raise ResultFileError(f"file = {name!r}: no such file")
    from .io.zarrstore import is_binstress_store, open_store

    if p.is_dir() and is_binstress_store(p):
        release = _read_lock(p)
        try:
            ds = open_store(p)
            _check_declared(ds, name, limit)
        except OutputPathError as exc:
            release()
            raise ResultFileError(str(exc)) from None
        except BaseException:
            release()
            raise
        ds.set_close(release)  # the lock is held while the dataset is open
        return ds
    if p.is_dir():
        raise ResultFileError(f"file = {name!r}: a folder, not a NetCDF file")
    if not p.is_file():
        raise ResultFileError(f"file = {name!r}: not a regular file")
    if p.stat().st_size == 0:
        raise ResultFileError(f"file = {name!r}: empty (0 bytes)")
    with open(p, "rb") as f:
        magic = f.read(8)
    if not (magic.startswith(b"CDF") or magic.startswith(b"\x89HDF")):
        raise ResultFileError(f"file = {name!r}: not a NetCDF file")
    try:
        chunks = {} if dask else None
        ds = xr.open_dataset(p, engine="netcdf4", chunks=chunks, decode_timedelta=False)
    except Exception as exc:  # netCDF4/HDF5 raise many kinds for a damaged file
        first = str(exc).splitlines()[0] if str(exc) else type(exc).__name__
        raise ResultFileError(f"file = {name!r}: not a readable NetCDF file ({first})") from None
    _check_declared(ds, name, limit)
    return ds


def _check_declared(ds: xr.Dataset, name: str, limit: int) -> None:
    declared = sum(v.size * v.dtype.itemsize for v in ds.variables.values())
    if declared > limit:
        ds.close()
        raise ResultFileError(
            f"file = {name!r}: declares {declared / 2**30:.3g} GiB of data, above the limit of "
            f"{limit / 2**30:.3g} GiB (BINSTRESS_MAX_LOAD_BYTES raises it)"
        )


NAME_MAX = 255  # bytes of one file name (ext4, xfs, tmpfs)
NAME_OVERHEAD = 13  # the longest names beside an output: .NAME.define.lock, .NAME.PID.tmp


def safe_output_path(path: str | Path, root: str | Path | None = None) -> Path:
    """Resolve ``path``; with ``root``, refuse any path that escapes it."""
    p = Path(path)
    if root is None:
        return p.resolve()
    base = Path(root).resolve()
    full = (base / p).resolve()
    if full != base and base not in full.parents:
        raise UnsafePathError(f"output path {str(path)!r} escapes the output folder {str(base)!r}")
    return full


def is_binstress_file(path: str | Path) -> bool:
    """Whether ``path`` is a NetCDF file that binstress wrote (global attribute ``source``
    'binstress ...'): only such a file is replaced without ``--force``."""
    p = Path(path)
    try:
        with open(p, "rb") as f:
            magic = f.read(8)
    except OSError:
        return False
    if not (magic.startswith(b"CDF") or magic.startswith(b"\x89HDF")):
        return False
    try:
        import netCDF4

        with netCDF4.Dataset(p) as nc:
            source = str(getattr(nc, "source", ""))
    except Exception:  # a damaged file is not one of ours to replace silently
        return False
    return source.startswith("binstress")


def check_output_path(
    out: str | Path,
    inputs: tuple[str | Path, ...] = (),
    force: bool = False,
    allow_store: bool = False,
) -> Path:
    """Refuse, before any work, an output that cannot or must not be written: a folder, a
    path under a file, a folder that is not writable, one of the command's ``inputs``, a
    file binstress did not write (unless ``force``), a file where the run's shard or point
    folder goes. Nothing is created here."""
    out = Path(out)
    name = str(out)
    if not name or name == ".":
        raise OutputPathError("--output = '': give a file name ending in .nc")
    for inp in inputs:
        if Path(inp).exists() and Path(inp).resolve() == out.resolve():
            raise OutputPathError(
                f"--output = {name!r}: is this command's input; give another output"
            )
    if out.is_symlink():
        raise OutputPathError(
            f"--output = {name!r}: is a symbolic link; binstress writes no result through a "
            "link (give the path itself)"
        )
    longest = len(out.name.encode()) + NAME_OVERHEAD
    if longest > NAME_MAX:
        raise OutputPathError(
            f"--output = {name!r}: its name is {len(out.name.encode())} bytes; binstress keeps "
            f"files beside it (lock, temporary, shards) of up to {longest} bytes, and a name "
            f"holds at most {NAME_MAX}: give a name of at most {NAME_MAX - NAME_OVERHEAD} bytes"
        )
    for inp in inputs:
        if Path(inp).is_dir() and Path(inp).resolve() in out.resolve().parents:
            raise OutputPathError(
                f"--output = {name!r}: lies inside this command's input {str(inp)!r}; give a "
                "path outside it"
            )
    if allow_store and out.suffix == ".zarr":
        return _check_store_path(out, force)
    if out.suffix != ".nc":
        allowed = ".nc (or .zarr, a store)" if allow_store else ".nc"
        raise OutputPathError(f"--output = {name!r}: must end in {allowed}")
    if out.is_dir():
        raise OutputPathError(f"--output = {name!r}: is a folder; name a .nc file in it")
    if out.exists() and not out.is_file():
        raise OutputPathError(f"--output = {name!r}: exists and is not a regular file")
    if out.is_file() and not force and not is_binstress_file(out):
        raise OutputPathError(
            f"--output = {name!r}: exists and is not a binstress result; give another output, "
            "or --force to replace it"
        )
    for suffix in (".shards", ".points"):
        side = out.with_name(out.name + suffix)
        if side.exists() and not side.is_dir():
            raise OutputPathError(
                f"--output = {name!r}: {str(side)!r} exists and is not a folder (a run keeps "
                "its shards or points there); move it away"
            )
    _check_writable_folder(out)
    return out


def _check_store_path(out: Path, force: bool) -> Path:
    """:func:`check_output_path` of a Zarr store (a folder): new, or a binstress store."""
    name = str(out)
    if out.exists() and not out.is_dir():
        raise OutputPathError(f"--output = {name!r}: exists and is not a folder (a store is one)")
    from .io.zarrstore import is_binstress_store

    if out.is_dir() and not force and not is_binstress_store(out):
        if any(out.iterdir()):
            raise OutputPathError(
                f"--output = {name!r}: a folder that is not a binstress store; give another "
                "output, or --force to replace it"
            )
    side = out.with_name(out.name + ".points")
    if side.exists() and not side.is_dir():
        raise OutputPathError(f"--output = {name!r}: {str(side)!r} exists and is not a folder")
    _check_writable_folder(out)
    return out


def _check_writable_folder(out: Path) -> None:
    """Refuse an output whose first existing ancestor is not a folder we can write in."""
    name = str(out)
    anc = out.resolve().parent
    while not anc.exists():
        anc = anc.parent
    if not anc.is_dir():
        raise OutputPathError(f"--output = {name!r}: {str(anc)!r} is a file, not a folder")
    if not os.access(anc, os.W_OK | os.X_OK):
        raise OutputPathError(f"--output = {name!r}: folder {str(anc)!r} is not writable")
    try:  # e.g. /proc: access() says yes, creating a file does not
        fd, probe = tempfile.mkstemp(dir=anc, prefix=".binstress-probe-")
        os.close(fd)
        os.unlink(probe)
    except OSError as exc:
        raise OutputPathError(
            f"--output = {name!r}: cannot write in {str(anc)!r} ({exc.strerror})"
        ) from None


def _read_lock(path: Path):
    """A shared lock on the lock file a run holds exclusively while it writes ``path``: a
    store is read only while no run writes it, and no run starts writing it while it is
    read. Returns the function that releases it."""
    lock = path.with_name(f".{path.name}.lock")
    try:
        fd = os.open(lock, os.O_RDWR | os.O_CREAT, 0o644)
    except OSError:  # a read-only folder: no writer can work there either
        return lambda: None
    try:
        fcntl.flock(fd, fcntl.LOCK_SH | fcntl.LOCK_NB)
    except BlockingIOError:
        os.close(fd)
        raise ResultFileError(
            f"file = {str(path)!r}: a binstress run is writing it (lock {str(lock)!r}); wait "
            "for it to finish, then read it"
        ) from None
    done = []

    def release() -> None:
        if not done:
            done.append(True)
            os.close(fd)

    return release


@contextmanager
def output_lock(out: str | Path) -> Iterator[None]:
    """Hold an exclusive lock on ``out`` for the whole run: a second run into the same output
    refuses at once instead of racing the first for its shards."""
    out = Path(out)
    out.parent.mkdir(parents=True, exist_ok=True)
    lock = out.with_name(f".{out.name}.lock")
    try:
        fd = os.open(lock, os.O_RDWR | os.O_CREAT, 0o644)
    except OSError as exc:
        raise OutputPathError(
            f"--output = {str(out)!r}: cannot make its lock {str(lock)!r} ({exc.strerror})"
        ) from None
    try:
        try:
            fcntl.flock(fd, fcntl.LOCK_EX | fcntl.LOCK_NB)
        except BlockingIOError:
            raise LockedError(
                f"--output = {str(out)!r}: another binstress command is writing or reading it "
                f"(lock {str(lock)!r}); wait for it, or give another output"
            ) from None
        yield
    finally:
        with contextlib.suppress(OSError):
            os.unlink(lock)
        os.close(fd)


def temporary_path(path: Path) -> Path:
    """Where ``path`` is written before its rename: ``.NAME.PID.tmp`` beside it, the name
    :func:`clean_stale_temps` recognises."""
    return path.with_name(f".{path.name}.{os.getpid()}.tmp")


def clean_stale_temps(out: str | Path) -> int:
    """Remove temporary files that a killed run left beside ``out`` (``.NAME.PID.tmp`` of a
    process that no longer runs); return how many."""
    out = Path(out)
    n = 0
    for tmp in out.parent.glob(f".{out.name}.*.tmp"):
        pid = tmp.name[len(out.name) + 2 : -4]
        if pid.isdigit() and not _alive(int(pid)):
            with contextlib.suppress(OSError):
                tmp.unlink()
                n += 1
    return n


def _alive(pid: int) -> bool:
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return False
    except PermissionError:
        return True
    return True


def data_checksum(ds: xr.Dataset, float32: bool = False) -> str:
    """CRC-32 of a dataset's variables as stored (float64 data as float32 when ``float32``):
    names, dtypes, shapes and bytes, in name order, as 8 hex digits. Written into every
    shard and verified before a shard is merged, so a flipped byte or a truncated array is
    recomputed, never merged. A shard is this run's own file, checked for damage, not an
    archive to authenticate: CRC-32 detects every burst of up to 32 flipped bits and is
    several times faster than sha256 (docs/performance-history.md)."""
    crc = 0
    for name in sorted(map(str, ds.variables)):
        arr = np.ascontiguousarray(ds[name].values)
        if float32 and arr.dtype == np.float64 and name in ds.data_vars:
            arr = arr.astype(np.float32)
        if arr.dtype.kind in "OUS":
            arr = np.asarray(arr, dtype=str).astype("U")
        crc = zlib.crc32(f"{name}|{arr.dtype.str}|{arr.shape}|".encode(), crc)
        crc = zlib.crc32(memoryview(arr).cast("B"), crc)  # tobytes(), without the copy
    return f"{crc:08x}"


# zlib level of result files: on stress fields level 1 is about level 4's size and faster
# to write (docs/performance-history.md); 0 writes uncompressed
COMPLEVEL = 1


def encoding_for(
    ds: xr.Dataset,
    float32: bool = False,
    realization_chunk: int = 256,
    complevel: int = COMPLEVEL,
    realizations: int | None = None,
) -> dict[str, dict[str, Any]]:
    """zlib-compressed variables (``complevel`` 0: none), chunked along realization as the
    ensemble was; ``realizations``: the size along realization the file will have, if not
    the dataset's (a :class:`~pipeline.io.netcdf.BlockFile` is defined from one block)."""
    enc: dict[str, dict[str, Any]] = {}
    for name, var in ds.data_vars.items():
        e: dict[str, Any] = {"zlib": True, "complevel": complevel} if complevel else {"zlib": False}
        if float32 and var.dtype == np.float64:
            e["dtype"] = "float32"
        if var.ndim:
            sizes = dict(var.sizes)
            if realizations is not None and "realization" in sizes:
                sizes["realization"] = realizations
            e["chunksizes"] = tuple(
                max(1, min(n, realization_chunk if d == "realization" else 4096))
                for d, n in sizes.items()
            )
        enc[name] = e
    return enc


def prepared_for_writing(
    ds: xr.Dataset,
    float32: bool = False,
    realization_chunk: int = 256,
    complevel: int = COMPLEVEL,
    realizations: int | None = None,
) -> tuple[xr.Dataset, dict[str, dict[str, Any]]]:
    """``ds`` with CF units (:func:`cf_attributes`) and the storage dtype recorded, and its
    encoding: :func:`encoding_for`, and no _FillValue on coordinates (CF forbids it)."""
    ds = cf_attributes(ds)
    if float32:
        # what was rounded on writing; the arithmetic is the attribute compute_precision
        ds = ds.assign_attrs(storage_dtype="float32")
    encoding = {
        **{c: {"_FillValue": None} for c in ds.coords if ds[c].dtype.kind == "f"},
        **encoding_for(ds, float32, realization_chunk, complevel, realizations),
    }
    return ds, encoding


def check_space(path: Path, nbytes: int) -> None:
    """Raise ENOSPC before writing ``nbytes`` (plus a file's overhead) where ``path`` goes
    if the file system has less free: one clear line, not an HDF5 error half way."""
    anc = path.resolve().parent
    while not anc.exists():
        anc = anc.parent
    free = shutil.disk_usage(anc).free
    if nbytes + 64 * 1024 > free:
        raise OSError(
            errno.ENOSPC,
            f"No space left on device ({nbytes / 1e6:.3g} MB to write, {free / 1e6:.3g} MB free)",
            str(path),
        )


def write_atomic(
    ds: xr.Dataset,
    path: str | Path,
    float32: bool = False,
    realization_chunk: int = 256,
    complevel: int = COMPLEVEL,
) -> Path:
    """Write ``ds`` to NetCDF (netCDF4 engine) via a temporary file and an atomic rename,
    as :func:`prepared_for_writing` prepares it, after :func:`check_storable` and
    :func:`check_space`."""
    check_storable(ds, float32)
    path = Path(path)
    stored = sum(
        v.size * (4 if float32 and v.dtype == np.float64 else v.dtype.itemsize)
        for v in ds.variables.values()
    )
    check_space(path, stored)
    ds, encoding = prepared_for_writing(ds, float32, realization_chunk, complevel)
    path.parent.mkdir(parents=True, exist_ok=True)
    tmp = temporary_path(path)
    try:
        with HDF5_WRITE_LOCK:
            ds.to_netcdf(tmp, engine="netcdf4", encoding=encoding)
        os.replace(tmp, path)
    finally:
        if tmp.exists():
            tmp.unlink()
    return path


def to_physical(ds: xr.Dataset) -> xr.Dataset:
    """Convert a non-dimensional result to SI units using its recorded scales.

    Stresses (``stress_scale`` 'rho g D', or units 'rho g D' in memory and in files
    written before CF units) are multiplied by ``stress_scale_Pa``, lengths (scale 'D') by
    ``length_scale_m``; the file must come from a scene that gave ``bin``.
    """
    if "stress_scale_Pa" not in ds.attrs:
        raise ValueError("this result has no bin dimensions (scene key 'bin'): cannot convert")
    s, L = float(ds.attrs["stress_scale_Pa"]), float(ds.attrs["length_scale_m"])
    scale = {
        "rho g D": (s, "Pa"),
        "D": (L, "m"),
        "1/D": (1 / L, "1/m"),
        "(rho g D)^2": (s * s, "Pa2"),
    }
    scale_keys = {key for key, _ in _SCALES.values()}
    out = ds.copy()
    for name in ds.variables:
        var = ds[name]
        unit = model_unit(var.attrs)
        if unit in scale:
            factor, units = scale[unit]
            attrs = {k: v for k, v in var.attrs.items() if k not in scale_keys}
            if "long_name" in attrs:
                for _, words in _SCALES.values():
                    attrs["long_name"] = attrs["long_name"].replace(f" ({words})", "")
            new = (var * factor).variable
            new.attrs = {**attrs, "units": units}
            if name in ds.coords:
                out = out.assign_coords({name: new})
            else:
                out[name] = new
    return out
