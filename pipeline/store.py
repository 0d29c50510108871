"""Result files: CF attributes, provenance, and writes that never leave a partial file.

Every result records what made it: the full scene YAML, the seed, the random-stream scheme,
the package version, the git commit when there is one, and the versions of the numerical
libraries. Files are written to a temporary name in the target folder and renamed, so a
file that exists is complete.
"""

from __future__ import annotations

import datetime as _dt
import os
import shlex
import subprocess
import sys
import threading
from collections.abc import Mapping
from pathlib import Path
from typing import Any

import numpy as np
import xarray as xr

from . import __version__
from .scene import Scene, scene_yaml
from .streams import STREAM_SCHEME

REFERENCE = (
    "E. B. Pitman, Forces on bins: the effect of random friction (1997); "
    "H. A. Janssen, Z. Ver. Dtsch. Ing. 39 (1895) 1045"
)


# HDF5 (under netCDF4) is not thread-safe: shards written from dask threads take turns
_HDF5_WRITE_LOCK = threading.Lock()


class UnsafePathError(ValueError):
    """A path that would escape the folder it must stay in."""


def git_commit() -> str:
    """The commit of the package's checkout, with '-dirty' if a tracked file outside
    ``data/`` is modified (results written under data/ do not change the code that made
    them); '' outside git."""
    here = Path(__file__).resolve().parent
    try:
        rev = subprocess.run(
            ["git", "-C", str(here), "rev-parse", "HEAD"],
            capture_output=True,
            text=True,
            timeout=5,
            check=True,
        ).stdout.strip()
        dirty = subprocess.run(
            [
                "git",
                "-C",
                str(here),
                "status",
                "--porcelain",
                "--untracked-files=no",
                "--",
                ":(top)",
                ":(top,exclude)data",
            ],
            capture_output=True,
            text=True,
            timeout=5,
            check=True,
        ).stdout.strip()
    except (OSError, subprocess.SubprocessError):
        return ""
    return rev + ("-dirty" if dirty else "")


def library_versions() -> dict[str, str]:
    import numba
    import scipy

    return {
        "numpy_version": np.__version__,
        "numba_version": numba.__version__,
        "scipy_version": scipy.__version__,
        "xarray_version": xr.__version__,
        "python_version": sys.version.split()[0],
    }


def code_version() -> dict[str, str]:
    """binstress version, git commit and library versions: what made a result."""
    return {"binstress_version": __version__, "git_commit": git_commit(), **library_versions()}


def provenance(scene: Scene, extra: Mapping[str, Any] | None = None) -> dict[str, Any]:
    """Global attributes (CF-1.11 plus provenance) for a result of ``scene``."""
    now = _dt.datetime.now(_dt.UTC).strftime("%Y-%m-%dT%H:%M:%SZ")
    command = shlex.join([Path(sys.argv[0]).name, *sys.argv[1:]]) if sys.argv else ""
    attrs: dict[str, Any] = {
        "Conventions": "CF-1.11",
        "title": f"binstress {scene.model} run of scene {scene.name!r}",
        "institution": "binstress",
        "source": f"binstress {__version__}",
        "history": f"{now}: {command}",
        "references": REFERENCE,
        "comment": scene.description or "",
        "scene_name": scene.name,
        "scene_model": scene.model,
        "scene_yaml": scene_yaml(scene),
        "seed": str(scene.ensemble.seed),
        "random_stream_scheme": STREAM_SCHEME,
        **code_version(),
    }
    if scene.bin is not None:
        attrs["stress_scale_Pa"] = scene.bin.stress_scale_pa
        attrs["length_scale_m"] = scene.bin.width_m
    if extra:
        attrs.update(extra)
    return attrs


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
