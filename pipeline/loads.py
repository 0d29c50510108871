"""Silo design loads: EN 1991-4's characteristic loads and the stochastic loads beside them.

The code's loads (every load case and part: filling, discharge, patches, vertical wall force,
hoppers and flat bottoms) are computed by :mod:`pipeline.eurocode`; docs/loads.md gives the
formulas with their clauses and two silos by hand. This module adds the depth grid, the
stochastic loads and the plane silo's 2-D equilibrium solution.

Stochastic loads: mu(z) = mu_m (1 + cov g(z)), g the unit-variance Ornstein-Uhlenbeck process
of correlation length ell [m], i.e. the correlated Janssen equation of :mod:`pipeline.janssen.ou`
in units of L = 2 A/U (the width of the plane silo with the same hydraulic radius): y = z/L,
alpha = 2 K_m mu_m, eps = alpha cov sqrt(2 ell / L), sigma = p_v / (gamma L). A rate
alpha (1 + cov g) below zero is clipped at zero (a friction coefficient cannot be negative)
and counted; its probability per point is Phi(-1/cov).
"""

from __future__ import annotations

import numpy as np
import xarray as xr

from .chunking import auto_chunk
from .errors import SceneError
from .eurocode.design import MAX_POINTS, Design, calculate
from .models.base import Footprint
from .silo import LoadsScene

QUANTILES = (0.05, 0.95, 0.99)
_VERSION_KEYS = ("binstress_version", "source_sha256", "git_commit")
# what one command may hold in memory: depths (the hopper's heights share the bound), and
# depths x realizations of the ensemble
MAX_DEPTHS = MAX_POINTS
MAX_VALUES = 100_000_000  # 0.8 GB of float64


def depths(scene: LoadsScene) -> np.ndarray:
    h, dz = scene.silo.height_m, scene.grid.dz_m
    n = h / dz
    if abs(n - round(n)) > 1e-9 * max(1.0, n) or round(n) < 1:
        raise SceneError(
            f"grid.dz_m = {dz!r}: must divide silo.height_m = {h!r} into a whole number of "
            f"steps (height/dz = {n:.6g})"
        )
    if round(n) > MAX_DEPTHS:
        raise SceneError(
            f"grid.dz_m = {dz!r}: {round(n)} depth steps over {h!r} m; at most {MAX_DEPTHS} "
            "(a larger dz_m)"
        )
    return np.linspace(0.0, h, round(n) + 1)


def check_ensemble_size(scene: LoadsScene) -> None:
    """Refuse, before any work, an ensemble whose (depth x realization) array would not fit."""
    n_z = len(depths(scene))
    n = scene.ensemble.realizations
    if n_z * n > MAX_VALUES:
        raise SceneError(
            f"ensemble.realizations = {n}: with {n_z} depths that is {n_z * n:.3g} values, "
            f"above {MAX_VALUES:.0e} (fewer realizations or a larger grid.dz_m)"
        )


def design(scene: LoadsScene) -> Design:
    """The calculation of EN 1991-4's loads for a scene (pipeline.eurocode.design): the
    dataset, the ledger of formulas, the classification and the limitations."""
    from .provenance import code_version

    out = calculate(scene, depths(scene))
    version = {k: v for k, v in code_version().items() if k in _VERSION_KEYS}
    out.ds.attrs = {
        "title": f"binstress loads of scene {scene.name!r} (EN 1991-4:2006)",
        "Conventions": "CF-1.11",
        "scene_name": scene.name,
        "scene_yaml": scene.yaml(),
        **out.ds.attrs,
        **version,
    }
    return out


def design_loads(scene: LoadsScene) -> xr.Dataset:
    """Every load case and part of EN 1991-4 for the scene, on (load_case, z) and, with a
    hopper, (hopper_case, x): :func:`design`'s dataset."""
    return design(scene).ds


def _quantile_se(x: np.ndarray, q: float) -> tuple[np.ndarray, np.ndarray]:
    """Sample quantile over axis 1 and its standard error from the order statistics: the
    binomial 95% interval of the rank, halved and divided by 1.96 (distribution-free). NaN
    where that interval leaves the sample (too few realizations to say how well the quantile
    is known): a rank clipped onto the sample's end would report a spread that is not there."""
    n = x.shape[1]
    srt = np.sort(x, axis=1)
    half = 1.96 * np.sqrt(n * q * (1 - q))
    lo, hi = int(np.floor(n * q - half)), int(np.ceil(n * q + half))
    if lo < 0 or hi > n - 1:
        return np.quantile(x, q, axis=1), np.full(x.shape[0], np.nan)
    return np.quantile(x, q, axis=1), (srt[:, hi] - srt[:, lo]) / (2 * 1.96)


def stochastic_loads(scene: LoadsScene, design: xr.Dataset | None = None) -> xr.Dataset:
    """The ensemble of p_h(z) at the mean material values with random wall friction, and its
    statistics beside the code's pressures (the max_normal_pressure case, the design
    case for the wall's normal pressure)."""
    from .janssen.closed_forms import correlated_moments
    from .janssen.ou import OuProblem, simulate_ou

    s, b = scene.silo, scene.bulk
    noise = scene.effects.wall_friction_noise
    design = design_loads(scene) if design is None else design
    z = design.z.values
    length = 2.0 * s.hydraulic_radius_m
    gamma, k, mu = b.unit_weight_kN_m3, b.K_m, b.mu_m
    a = 2.0 * k * mu
    ell = noise.correlation_length_m / length
    eps = a * noise.cov * np.sqrt(2.0 * ell)
    prob = OuProblem(alpha=a, eps_friction=eps, ell_friction=ell, clip_friction=True)
    n_real, chunk, seed = scene.ensemble.realizations, scene.ensemble.chunk, scene.ensemble.seed
    dy = scene.grid.dz_m / length
    nsteps = len(z) - 1
    if chunk == "auto":
        # the path of every kept depth, and its copy in the concatenation
        chunk = auto_chunk(Footprint(nsteps, nsteps, nsteps + 1, 2 * (nsteps + 1)))
    keep = np.arange(nsteps + 1)
    parts, clips = [], np.zeros(n_real)
    for r0 in range(0, n_real, chunk):
        rr = range(r0, min(r0 + chunk, n_real))
        parts.append(simulate_ou(prob, dy, nsteps, rr, seed, keep, clips=clips[rr.start : rr.stop]))
    sig = np.concatenate(parts, axis=1)  # (z, R)
    p_h = gamma * length * k * sig  # kPa
    p_design = design.p_hf.sel(load_case="max_normal_pressure").values
    c_pf = float(design.attrs["C_pf"])
    mean = p_h.mean(axis=1)
    std = p_h.std(axis=1, ddof=1)
    data = {
        "p_h_mean": (("z",), mean),
        "p_h_mean_se": (("z",), std / np.sqrt(n_real)),
        "p_h_std": (("z",), std),
        "p_h_std_se": (("z",), std / np.sqrt(2.0 * (n_real - 1))),
    }
    for q in QUANTILES:
        v, se = _quantile_se(p_h, q)
        data[f"p_h_q{round(q * 100):02d}"] = (("z",), v)
        data[f"p_h_q{round(q * 100):02d}_se"] = (("z",), se)
    for name, thr in (("filling", p_design), ("patch", (1.0 + c_pf) * p_design)):
        pe = (p_h > thr[:, None]).mean(axis=1)
        data[f"exceed_{name}"] = (("z",), pe)
        data[f"exceed_{name}_se"] = (("z",), np.sqrt(pe * (1 - pe) / n_real))
    with np.errstate(invalid="ignore", divide="ignore"):
        data["q95_over_mean"] = (("z",), data["p_h_q95"][1] / mean)
    em, es = correlated_moments(z / length, a, eps, ell)
    data["p_h_exact_mean"] = (("z",), gamma * length * k * em)
    data["p_h_exact_std"] = (("z",), gamma * length * k * es)
    longs = {
        "p_h_mean": "ensemble mean of the horizontal wall pressure p_h",
        "p_h_std": "ensemble std of p_h",
        "p_h_q05": "5% quantile of p_h",
        "p_h_q95": "95% quantile of p_h",
        "p_h_q99": "99% quantile of p_h",
        "exceed_filling": "probability that p_h exceeds the code's p_hf (max normal pressure)",
        "exceed_patch": "probability that p_h exceeds (1 + C_pf) p_hf",
        "q95_over_mean": "95% quantile of p_h over its mean",
        "p_h_exact_mean": "exact mean of p_h (unclipped linear model, pipeline.janssen)",
        "p_h_exact_std": "exact std of p_h (unclipped linear model)",
    }
    ds = xr.Dataset(
        {
            name: (
                dims,
                v,
                {
                    "units": "1" if name.startswith(("exceed", "q95")) else "kPa",
                    "long_name": longs.get(name.removesuffix("_se"), name)
                    + (" (Monte Carlo standard error)" if name.endswith("_se") else ""),
                },
            )
            for name, (dims, v) in data.items()
        },
        coords={"z": design.z},
        attrs={
            **design.attrs,
            "title": f"binstress stochastic loads of scene {scene.name!r}",
            "realizations": n_real,
            "seed": seed,
            "cov": noise.cov,
            "correlation_length_m": noise.correlation_length_m,
            "length_scale_L_m": length,
            "alpha_per_L": a,
            "eps": eps,
            "K_mean": k,
            "mu_mean": mu,
            "one_plus_C_pf": 1.0 + c_pf,
            "clipped_rate_steps": int(clips.sum()),
            "clipped_rate_fraction": float(clips.sum() / (2 * nsteps * n_real)),
        },
    )
    return ds


def plane_equilibrium(scene: LoadsScene, design: xr.Dataset, dx: float = 0.02) -> xr.Dataset:
    """The wall stresses of the 2-D equilibrium solution of a plane silo in kPa on z: a
    deterministic run at phi (phi_im), delta = atan(mu_m), Coulomb wall (delta mobilized
    fully), in the state of ``material`` (active by default: the vertical stress major, as
    in a filling silo, K < 1 like the code's K), converted with
    :func:`pipeline.store.to_physical`. Its saturated sigma_xx at the wall is
    gamma (A/U) / mu (1/(2 tan delta) in rho g D), whatever its K."""
    from .point import resolve
    from .runs import run
    from .scene import validate
    from .store import to_physical

    s = scene.silo
    width = s.width_m
    g = 9.81
    raw = {
        "name": f"{scene.name}_plane_equilibrium",
        "model": "equilibrium",
        "material": {
            "phi": scene.phi,
            "delta": scene.delta,
            "state": scene.material.state if scene.material else "active",
        },
        "wall": "coulomb",
        "bin": {"width_m": width, "density_kg_m3": 1000.0 * scene.bulk.unit_weight_kN_m3 / g},
        "grid": {"dx": dx, "depth": s.height_m / width},
        "output": {"fields": ["sigma_xx", "sigma_xy"], "x": [-0.5]},
    }
    eq = to_physical(run(resolve(validate(raw))))
    wall = eq.isel(realization=0, x=0)
    y_m = wall.y.values
    z = design.z.values
    out = {}
    for f, name, long in (
        ("sigma_xx", "sigma_xx_wall", "wall normal stress of the 2-D equilibrium solution"),
        ("sigma_xy", "sigma_xy_wall", "wall shear stress of the 2-D equilibrium solution"),
    ):
        kpa = np.abs(np.interp(z, y_m, wall[f].values)) / 1000.0
        out[name] = (("z",), kpa, {"units": "kPa", "long_name": long})
    return xr.Dataset(
        out,
        coords={"z": design.z},
        attrs={
            "equilibrium_state": raw["material"]["state"],
            "equilibrium_dx": dx,
            "equilibrium_saturated_kPa": scene.bulk.unit_weight_kN_m3
            * s.hydraulic_radius_m
            / np.tan(np.radians(scene.delta)),
        },
    )
