"""What may be stored: a leaf module (numpy, xarray and the errors only), so that the file
writer (:mod:`pipeline.store`) and the Zarr store (:mod:`pipeline.io.zarrstore`) both check
with it without importing each other."""

from __future__ import annotations

import numpy as np
import xarray as xr

from .errors import NonFiniteError

_F32_MAX = float(np.finfo(np.float32).max)


def check_storable(ds: xr.Dataset, float32: bool = False) -> None:
    """Refuse to store, with ``float32``, a finite float64 value beyond float32's range:
    the cast would write it as inf. Raises :class:`NonFiniteError` naming the variable and
    where (its coordinates). NaN where a product is undefined (a ratio at z = 0) is left as
    it is, and the kernels report their own non-finite values where they arise. Lazy (dask)
    variables are left to the blocks they were made of, which were checked when written."""
    if not float32:
        return
    for name, var in ds.data_vars.items():
        if var.dtype != np.float64 or var.chunks is not None:
            continue
        v = var.values
        with np.errstate(invalid="ignore"):
            bad = np.isfinite(v) & (np.abs(v) > _F32_MAX)
        if bad.any():
            idx = np.unravel_index(int(np.argmax(bad)), v.shape)
            where = ", ".join(
                f"{d} = {var[d].values[i]:g}" if d in var.coords else f"{d} index {i}"
                for d, i in zip(var.dims, idx, strict=True)
            )
            raise NonFiniteError(
                f"{name} = {v[idx]:.6g} at {where or 'its only value'}: beyond float32's range, "
                "it would be stored as inf; nothing was written; store as float64 (no --float32)"
            )
