"""From a validated scene to a labelled :class:`xarray.Dataset`.

This is the controller layer: it reads the scene, chooses the depth levels to keep, runs the
physics (closed forms or kernels) over chunks of realizations, and labels the result. It
never reaches inside a kernel, and the physics modules never import it.
"""

from __future__ import annotations

import warnings
from collections.abc import Callable

import numpy as np
import xarray as xr

from . import janssen
from .scene import (
    EquilibriumScene,
    JanssenScene,
    Scene,
    SceneError,
    SdeScene,
    random_effects,
    scene_yaml,
)
from .scene import sweep_points as _sweep_points
from .sde import SdeProblem, simulate
from .store import provenance

STRESS_UNITS = "rho g D"


def effective_realizations(scene: Scene) -> tuple[int, str]:
    """Realizations to run, and a note when a deterministic scene asked for more than one."""
    n = scene.ensemble.realizations
    if n > 1 and not random_effects(scene):
        return 1, (
            f"scene {scene.name!r} has no random effect: ensemble.realizations = {n} would "
            "repeat one deterministic solution, running 1 realization"
        )
    return n, ""


def depth_levels(scene: JanssenScene | SdeScene) -> tuple[int, np.ndarray]:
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


def _y_coord(values: np.ndarray) -> xr.Variable:
    return xr.Variable(
        "y", values, {"units": "D", "long_name": "depth below the fill surface", "positive": "down"}
    )


def _parameter_coords(scene: JanssenScene | SdeScene, a: float) -> dict[str, xr.Variable]:
    m, e = scene.material, scene.effects
    eps_f = e.friction_noise.eps if e.friction_noise else 0.0
    eps_d = e.density_noise.eps if e.density_noise else 0.0
    return {
        "phi": xr.Variable((), m.phi, {"units": "degree", "long_name": "internal friction angle"}),
        "delta": xr.Variable((), m.delta, {"units": "degree", "long_name": "wall friction angle"}),
        "eps_friction": xr.Variable(
            (), eps_f, {"units": "1", "long_name": "friction noise intensity (eq. randomjansen)"}
        ),
        "eps_density": xr.Variable(
            (), eps_d, {"units": "1", "long_name": "density noise intensity (eq. randomdensity)"}
        ),
        "alpha": xr.Variable((), a, {"units": "1/D", "long_name": "Janssen rate 2 tan(delta) K/D"}),
    }


def _alpha(scene: JanssenScene | SdeScene) -> float:
    m = scene.material
    return janssen.alpha(m.phi, m.delta, m.state)


def janssen_dataset(scene: JanssenScene) -> xr.Dataset:
    """Closed forms: the Janssen mean and, for listed noise, the exact std (no simulation)."""
    _nsteps, keep = depth_levels(scene)
    y = keep * scene.grid.dy
    a = _alpha(scene)
    e = scene.effects
    eps_f = e.friction_noise.eps if e.friction_noise else 0.0
    eps_d = e.density_noise.eps if e.density_noise else 0.0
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
    if eps_f and not eps_d:
        m = scene.material
        data["sigma_bar_std_saturation"] = (
            "y",
            janssen.saturation_approximation_std(y, m.phi, m.delta, eps_f, m.state),
            {
                "units": STRESS_UNITS,
                "long_name": "paper's saturation approximation of the std (friction noise)",
            },
        )
    ds = xr.Dataset(data, coords={"y": _y_coord(y), **_parameter_coords(scene, a)})
    ds.attrs = provenance(scene, {"grid_dy": scene.grid.dy})
    return ds


def chunks(n: int, size: int) -> list[range]:
    """Contiguous realization blocks of at most ``size``."""
    return [range(i, min(i + size, n)) for i in range(0, n, size)]


def sde_dataset(
    scene: SdeScene,
    progress: Callable[[int], None] | None = None,
    realizations: range | None = None,
) -> xr.Dataset:
    """Monte Carlo ensemble of the Janssen SDE: ``sigma_bar(realization, y)``.

    ``realizations`` restricts the run to one block (an ensemble chunk).
    """
    if realizations is None:
        realizations = range(effective_realizations(scene)[0])
    nsteps, keep = depth_levels(scene)
    a = _alpha(scene)
    e = scene.effects
    problem = SdeProblem(
        alpha=a,
        eps_friction=e.friction_noise.eps if e.friction_noise else 0.0,
        eps_density=e.density_noise.eps if e.density_noise else 0.0,
    )
    if problem.eps_friction**2 >= 2 * a:
        warnings.warn(
            f"eps = {problem.eps_friction} with eps^2 >= 2 alpha = {2 * a:.4g}: the ensemble "
            "variance grows without bound with depth",
            janssen.UnboundedMomentWarning,
            stacklevel=2,
        )
    blocks = []
    for sub in chunks(len(realizations), scene.ensemble.chunk):
        block = range(realizations.start + sub.start, realizations.start + sub.stop)
        blocks.append(
            simulate(
                problem, scene.grid.dy, nsteps, block, scene.ensemble.seed, scene.grid.scheme, keep
            )
        )
        if progress is not None:
            progress(len(block))
    values = np.concatenate(blocks, axis=1).T
    ds = xr.Dataset(
        {
            "sigma_bar": (
                ("realization", "y"),
                values,
                {"units": STRESS_UNITS, "long_name": "width-averaged vertical stress sigma_bar"},
            )
        },
        coords={
            "realization": (
                "realization",
                np.arange(realizations.start, realizations.stop),
                {"long_name": "realization index (random stream key)"},
            ),
            "y": _y_coord(keep * scene.grid.dy),
            **_parameter_coords(scene, a),
        },
    )
    ds.attrs = provenance(
        scene, {"sde_scheme": scene.grid.scheme, "grid_dy": scene.grid.dy, "ito": "yes"}
    )
    return ds


def run(
    scene: Scene,
    progress: Callable[[int], None] | None = None,
    realizations: range | None = None,
) -> xr.Dataset:
    """Run one scene point (no sweep) and return its labelled result.

    ``realizations`` runs one block of the ensemble only (what an ensemble chunk task does).
    """
    if isinstance(scene, JanssenScene):
        return janssen_dataset(scene)
    if isinstance(scene, SdeScene):
        return sde_dataset(scene, progress, realizations)
    if isinstance(scene, EquilibriumScene):
        from .equilibrium.solver import solve

        return solve(scene, progress, realizations)
    raise SceneError(f"model = {scene.model!r}: cannot be run")  # pragma: no cover


def run_all(scene: Scene, progress: Callable[[int], None] | None = None) -> xr.Dataset:
    """Run every sweep point; a sweep becomes one dataset with the swept axes as dimensions."""
    points = _sweep_points(scene)
    if len(points) == 1:
        return run(points[0], progress)
    return combine_points(scene, points, [run(p, progress) for p in points])


def combine_points(scene: Scene, points: list[Scene], results: list[xr.Dataset]) -> xr.Dataset:
    """One dataset from the results of a sweep's points, the swept axes as dimensions.

    ``ds.sigma_yy.sel(phi=30, delta=15)`` then selects a point; parameters derived from the
    swept ones (alpha, the per-effect spreads) become coordinates along the sweep.
    """
    axes = [a for a in ("phi", "delta", "eps", "zeta") if getattr(scene.sweep, a)]
    parts = []
    for point, ds in zip(points, results, strict=True):
        if "eps" in axes:
            ds = ds.assign_coords(eps=next(e.eps for _, e in point.effects if e is not None))
        if "zeta" in axes:
            ds = ds.assign_coords(zeta=next(e.zeta for _, e in point.effects if e is not None))
        ds = ds.expand_dims(axes)
        derived = [c for c in ds.coords if ds[c].ndim == 0 and c not in axes]
        varying = [c for c in derived if c == "alpha" or c.startswith(("eps_", "zeta_"))]
        parts.append(ds.assign_coords({c: ds[c].expand_dims(axes) for c in varying}))
    combined = xr.combine_by_coords(
        parts,
        data_vars="all",
        coords="different",
        compat="no_conflicts",
        join="outer",
        combine_attrs="drop_conflicts",
    )
    combined.attrs = {
        **parts[0].attrs,
        "title": f"binstress sweep of scene {scene.name!r} over {', '.join(axes)}",
        "scene_name": scene.name,
        "scene_yaml": scene_yaml(scene),
        "sweep_axes": " ".join(axes),
        "sweep_points": len(points),
    }
    return combined


def total_realizations(scene: Scene) -> int:
    """Realizations over all sweep points (for progress bars)."""
    return sum(effective_realizations(p)[0] for p in _sweep_points(scene))
