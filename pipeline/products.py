"""Reductions of result datasets to products: labelled, with their own metadata.

Each function takes and returns :class:`xarray.Dataset` objects and works on dask-backed
data as well as in-memory data.
"""

from __future__ import annotations

import numpy as np
import xarray as xr

from . import janssen


def ensemble_moments(ds: xr.Dataset, var: str = "sigma_bar") -> xr.Dataset:
    """Ensemble mean and standard deviation over ``realization`` with Monte Carlo errors.

    For a Janssen-SDE run, the exact moments (:func:`pipeline.janssen.moments`) and the
    paper's saturation approximation are added beside them for comparison, computed from the
    parameters the run recorded (``alpha``, ``eps_friction``, ``eps_density``).

    Returns
    -------
    xarray.Dataset
        ``mean``, ``std``, ``mean_se`` (std / sqrt N) and ``std_se`` (from the sample fourth
        moment: sqrt((m4 - s^4) / N) / (2 s)) along ``y``; ``exact_mean``, ``exact_std`` and,
        with friction noise only, ``saturation_std``.
    """
    x = ds[var]
    n = x.sizes["realization"]
    mean = x.mean("realization")
    std = x.std("realization", ddof=1)
    m4 = ((x - mean) ** 4).mean("realization")
    with np.errstate(invalid="ignore", divide="ignore"):
        std_se = np.sqrt(np.maximum(m4 - std**4, 0) / n) / (2 * std)
    units = x.attrs.get("units", "")
    out = xr.Dataset(
        {
            "mean": mean.assign_attrs(units=units, long_name=f"ensemble mean of {var}"),
            "std": std.assign_attrs(units=units, long_name=f"ensemble standard deviation of {var}"),
            "mean_se": (std / np.sqrt(n)).assign_attrs(
                units=units, long_name="Monte Carlo standard error of the mean"
            ),
            "std_se": std_se.fillna(0.0).assign_attrs(
                units=units, long_name="Monte Carlo standard error of the standard deviation"
            ),
        }
    )
    if {"alpha", "eps_friction", "eps_density"} <= set(ds.coords):
        a, ef, ed = (float(ds[k]) for k in ("alpha", "eps_friction", "eps_density"))
        em, es = janssen.moments(ds.y.values, a, ef, ed)
        out["exact_mean"] = ("y", em, {"units": units, "long_name": "exact mean (Janssen)"})
        out["exact_std"] = ("y", es, {"units": units, "long_name": "exact standard deviation"})
        if ef > 0 and ed == 0:
            phi, delta = float(ds.phi), float(ds.delta)
            sat = janssen.saturation_approximation_std(ds.y.values, phi, delta, ef)
            out["saturation_std"] = (
                "y",
                sat,
                {"units": units, "long_name": "paper's saturation approximation of std"},
            )
    out.attrs = {
        **{k: v for k, v in ds.attrs.items() if k != "title"},
        "title": f"ensemble moments of {var} ({ds.attrs.get('scene_name', '')})",
        "realizations": n,
        "product": "ensemble_moments",
    }
    return out.assign_coords({k: ds[k] for k in ds.coords if ds[k].ndim == 0})
