"""Model ``janssen-sde``: Monte Carlo ensembles of the stochastic Janssen equations.

``sigma_bar(realization, y)`` from the kernel of :mod:`pipeline.janssen.sde` (Euler-Maruyama or
Milstein, paper eqs. randomjansen and randomdensity).
"""

from __future__ import annotations

import warnings
from typing import TYPE_CHECKING

from ...errors import UnboundedMomentWarning
from ...janssen.ou import OuProblem, simulate_ou
from ...janssen.sde import SdeProblem, simulate
from ...provenance import provenance
from ..base import STRESS_UNITS, Footprint, Model, realization_coord, realization_first, y_coord
from ..janssen.model import alpha, depth_levels, n_levels, parameter_coords

if TYPE_CHECKING:
    import xarray as xr


def build(scene) -> SdeProblem | OuProblem:
    e = scene.effects
    if e.correlated:
        return OuProblem(
            alpha=alpha(scene),
            eps_friction=e.eps_friction,
            eps_density=e.eps_density,
            ell_friction=e.ell_friction or 1.0,
            ell_density=e.ell_density or 1.0,
        )
    return SdeProblem(alpha=alpha(scene), eps_friction=e.eps_friction, eps_density=e.eps_density)


def prepare(scene, problem: SdeProblem | OuProblem | None = None) -> SdeProblem | OuProblem:
    return build(scene) if problem is None else problem


def run_block(scene, problem: SdeProblem | OuProblem, realizations: range) -> xr.Dataset:
    import xarray as xr

    nsteps, keep = depth_levels(scene)
    g = scene.grid
    seed = scene.ensemble.seed
    if isinstance(problem, OuProblem):
        values = simulate_ou(problem, g.dy, nsteps, realizations, seed, keep, precision=g.precision)
        extra = {
            "noise": "ornstein-uhlenbeck",
            "ode_scheme": "heun",
            "grid_dy": g.dy,
            "calculus": "ODE with random coefficients (its ell -> 0 limit is Stratonovich)",
        }
    else:
        values = simulate(
            problem, g.dy, nsteps, realizations, seed, g.scheme, keep, precision=g.precision
        )
        extra = {"sde_scheme": g.scheme, "grid_dy": g.dy, "ito": "yes"}
    ds = xr.Dataset(
        {
            "sigma_bar": (
                ("realization", "y"),
                realization_first(values),
                {"units": STRESS_UNITS, "long_name": "width-averaged vertical stress sigma_bar"},
            )
        },
        coords={
            "realization": realization_coord(realizations.start, len(realizations)),
            "y": y_coord(keep * g.dy),
            **parameter_coords(scene, problem.alpha),
        },
    )
    ds.attrs = provenance(scene, extra)
    return ds


def finish(scene, ds: xr.Dataset, whole: bool) -> xr.Dataset:
    p = build(scene)
    if whole and isinstance(p, SdeProblem) and p.eps_friction**2 >= 2 * p.alpha:
        warnings.warn(
            f"eps = {p.eps_friction} with eps^2 >= 2 alpha = {2 * p.alpha:.4g}: the ensemble "
            "variance grows without bound with depth",
            UnboundedMomentWarning,
            stacklevel=3,
        )
    return ds


def footprint(scene, problem=None) -> Footprint:
    nsteps, kept = n_levels(scene)
    # the kernel's output, its transpose in the Dataset, the shard write's copy
    return Footprint(steps=nsteps, cells=nsteps, kept=kept, working=2 * kept)


MODEL = Model("janssen-sde", True, build, prepare, run_block, finish, footprint)
