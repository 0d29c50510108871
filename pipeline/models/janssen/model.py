"""Model ``janssen``: the Janssen mean and the exact moments of its stochastic forms.

Closed forms only (:mod:`pipeline.janssen.closed_forms`); nothing is simulated and no random
number is drawn. The depth grid and parameter labels are shared with :mod:`.sde`.
"""

from __future__ import annotations

from typing import TYPE_CHECKING

import numpy as np

from ...errors import NonFiniteError
from ...janssen import closed_forms as janssen
from ...provenance import provenance
from ..base import STRESS_UNITS, Footprint, Model, y_coord

if TYPE_CHECKING:
    import xarray as xr


def depth_levels(scene) -> tuple[int, np.ndarray]:
    """Number of steps and the sorted, unique level indices the output keeps."""
    g = scene.grid
    nsteps = round(g.depth / g.dy)
    out = getattr(scene, "output", None)
    if out is not None and out.y is not None:
        keep = np.unique(np.rint(np.asarray(out.y) / g.dy).astype(np.int64))
    else:
        every = out.y_every if out is not None else 1
        keep = np.arange(0, nsteps + 1, every, dtype=np.int64)
    return nsteps, keep


def alpha(scene) -> float:
    """The Janssen rate 2 tan(delta) K / D of the scene's material."""
    m = scene.material
    return janssen.alpha(m.phi, m.delta, m.state)


def parameter_coords(scene, a: float) -> dict[str, xr.Variable]:
    import xarray as xr

    m, e = scene.material, scene.effects
    return {
        "phi": xr.Variable((), m.phi, {"units": "degree", "long_name": "internal friction angle"}),
        "delta": xr.Variable((), m.delta, {"units": "degree", "long_name": "wall friction angle"}),
        "eps_friction": xr.Variable(
            (),
            e.eps_friction,
            {"units": "1", "long_name": "friction noise intensity (eq. randomjansen)"},
        ),
        "eps_density": xr.Variable(
            (),
            e.eps_density,
            {"units": "1", "long_name": "density noise intensity (eq. randomdensity)"},
        ),
        "alpha": xr.Variable((), a, {"units": "1/D", "long_name": "Janssen rate 2 tan(delta) K/D"}),
        **correlation_coords(scene),
    }


def correlation_coords(scene) -> dict[str, xr.Variable]:
    """ell of each listed Ornstein-Uhlenbeck noise term (only for correlated scenes, so that
    white-noise results are as before)."""
    import xarray as xr

    e = scene.effects
    if not e.correlated:
        return {}
    return {
        f"ell_{k}": xr.Variable(
            (), v, {"units": "D", "long_name": f"correlation length of the {k} noise"}
        )
        for k, v in (("friction", e.ell_friction), ("density", e.ell_density))
        if v
    }


def prepare(scene, a: float | None = None) -> float:
    return alpha(scene) if a is None else a


def closed_forms(scene, a: float, realizations: range | None = None) -> xr.Dataset:
    """The Janssen mean and, for listed noise, the exact std (no simulation)."""
    import xarray as xr

    _nsteps, keep = depth_levels(scene)
    y = keep * scene.grid.dy
    e = scene.effects
    eps_f, eps_d = e.eps_friction, e.eps_density
    if e.correlated:
        mean, std = janssen.correlated_moments(
            y, a, eps_f, e.ell_friction or 1.0, eps_d, e.ell_density or 1.0
        )
    else:
        mean, std = janssen.moments(y, a, eps_f, eps_d)
    data = {
        "sigma_bar_mean": (
            "y",
            mean,
            {"units": STRESS_UNITS, "long_name": "Janssen mean of sigma_bar"},
        )
    }
    if eps_f or eps_d:
        data["sigma_bar_std"] = (
            "y",
            std,
            {"units": STRESS_UNITS, "long_name": "exact standard deviation of sigma_bar"},
        )
    if eps_f and not eps_d and not e.correlated:
        m = scene.material
        data["sigma_bar_std_saturation"] = (
            "y",
            janssen.saturation_approximation_std(y, m.phi, m.delta, eps_f, m.state),
            {
                "units": STRESS_UNITS,
                "long_name": "paper's saturation approximation of the std (friction noise)",
            },
        )
    ds = xr.Dataset(data, coords={"y": y_coord(y), **parameter_coords(scene, a)})
    ds.attrs = provenance(scene, {"grid_dy": scene.grid.dy})
    return ds


def finish(scene, ds: xr.Dataset, whole: bool) -> xr.Dataset:
    """Refuse to return a non-finite closed form (validation bounds the depth so that none
    should arise; this says where if one does)."""
    for name, var in ds.data_vars.items():
        bad = ~np.isfinite(var.values)
        if bad.any():
            y = float(ds.y.values[np.argmax(bad)])
            raise NonFiniteError(f"{name}: not finite at depth y = {y:.6g} (closed form)")
    return ds


def n_levels(scene) -> tuple[int, int]:
    """(steps, kept levels) of a Janssen grid, counted without building them."""
    g = scene.grid
    nsteps = round(g.depth / g.dy)
    out = getattr(scene, "output", None)
    if out is not None and out.y is not None:
        return nsteps, len(out.y)
    every = out.y_every if out is not None else 1
    return nsteps, nsteps // every + 1


def footprint(scene, problem=None) -> Footprint:
    _, kept = n_levels(scene)
    return Footprint(steps=0, cells=0, kept=3 * kept, working=0)


MODEL = Model("janssen", False, alpha, prepare, closed_forms, finish, footprint)
