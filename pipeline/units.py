"""Units of results as files carry them (CF 1.11, section 3.1).

The models label non-dimensional quantities with their scale as a unit ('rho g D', 'D',
'1/D'); UDUNITS parses none of these, so a result says units "1" and names its scale in an
attribute a program can read (``stress_scale``, ``length_scale``, ``wavenumber_scale``) and
in ``long_name`` for a person. :func:`pipeline.store.to_physical` reads those attributes.
"""

from __future__ import annotations

import xarray as xr

# model unit -> (attribute naming the scale, words for long_name)
SCALES = {
    "rho g D": ("stress_scale", "in units of rho g D"),
    "D": ("length_scale", "in units of the bin width D"),
    "1/D": ("wavenumber_scale", "in units of 1/D"),
    "(rho g D)^2": ("stress_scale", "in units of (rho g D)^2"),
}


def cf_attributes(ds: xr.Dataset) -> xr.Dataset:
    """The dataset with CF units: each model unit of :data:`SCALES` becomes "1" with its
    scale named (idempotent)."""
    out = ds.copy()
    for name, var in ds.variables.items():
        unit = var.attrs.get("units")
        if unit in SCALES:
            key, words = SCALES[unit]
            long = var.attrs.get("long_name", name)
            out[name].attrs.update({"units": "1", key: unit, "long_name": f"{long} ({words})"})
    return out


def model_unit(attrs: dict) -> str:
    """The unit a model would give a variable with these attributes: its named scale if it
    has one ('rho g D' of units "1" + stress_scale), else its units ("" if none)."""
    for key, _ in SCALES.values():
        if key in attrs:
            return attrs[key]
    return attrs.get("units", "")
