"""Result files: NetCDF writes that never leave a partial file, safe paths, SI units.

Files are written to a temporary name in the target folder and renamed, so a file that
exists is complete. What a result records about its making is :mod:`pipeline.provenance`.
"""

from __future__ import annotations

import os
import threading
from pathlib import Path
from typing import Any

import numpy as np
import xarray as xr

from .errors import UnsafePathError

# HDF5 (under netCDF4) is not thread-safe: shards written from dask threads take turns
_HDF5_WRITE_LOCK = threading.Lock()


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


def encoding_for(
    ds: xr.Dataset, float32: bool = False, realization_chunk: int = 256
) -> dict[str, dict[str, Any]]:
    """zlib-compressed variables, chunked along realization as the ensemble was."""
    enc: dict[str, dict[str, Any]] = {}
    for name, var in ds.data_vars.items():
        e: dict[str, Any] = {"zlib": True, "complevel": 4}
        if float32 and var.dtype == np.float64:
            e["dtype"] = "float32"
        if var.ndim:
            e["chunksizes"] = tuple(
                max(1, min(n, 4096 if d != "realization" else realization_chunk))
                for d, n in zip(var.dims, var.shape, strict=True)
            )
        enc[name] = e
    return enc


def write_atomic(
    ds: xr.Dataset, path: str | Path, float32: bool = False, realization_chunk: int = 256
) -> Path:
    """Write ``ds`` to NetCDF (netCDF4 engine) via a temporary file and an atomic rename."""
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    tmp = path.with_name(f".{path.name}.{os.getpid()}.tmp")
    try:
        with _HDF5_WRITE_LOCK:
            ds.to_netcdf(
                tmp, engine="netcdf4", encoding=encoding_for(ds, float32, realization_chunk)
            )
        os.replace(tmp, path)
    finally:
        if tmp.exists():
            tmp.unlink()
    return path


def to_physical(ds: xr.Dataset) -> xr.Dataset:
    """Convert a non-dimensional result to SI units using its recorded scales.

    Stresses (units 'rho g D') are multiplied by ``stress_scale_Pa`` and lengths (units 'D')
    by ``length_scale_m``; the file must come from a scene that gave ``bin``.
    """
    if "stress_scale_Pa" not in ds.attrs:
        raise ValueError("this result has no bin dimensions (scene key 'bin'): cannot convert")
    s, L = float(ds.attrs["stress_scale_Pa"]), float(ds.attrs["length_scale_m"])
    scale = {"rho g D": (s, "Pa"), "D": (L, "m"), "1/D": (1 / L, "1/m")}
    out = ds.copy()
    for name in ds.variables:
        var = ds[name]
        if var.attrs.get("units") in scale:
            factor, units = scale[var.attrs["units"]]
            new = (var * factor).assign_attrs({**var.attrs, "units": units}).variable
            if name in ds.coords:
                out = out.assign_coords({name: new})
            else:
                out[name] = new
    return out
