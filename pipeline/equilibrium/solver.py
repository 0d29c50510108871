"""Controller for the equilibrium problem: scene -> discrete problem -> kernel -> Dataset.

PyClaw's split: :mod:`.problem` is the discrete problem (what is solved), the kernel advances
the state (how), and this module runs it over realization chunks to the requested output and
labels the result. Nothing here is numerical beyond index bookkeeping.
"""

from __future__ import annotations

import warnings
from collections.abc import Callable

import numpy as np
import xarray as xr

from ..streams import split_seed
from . import kernel
from .problem import BinProblem, build_problem

# A run in which more than this fraction of cell updates needed the return map warns: the
# statistics are then shaped by the treatment rather than by the physics.
CAP_FRACTION_WARN = 1e-3


class CapWarning(UserWarning):
    """Many states needed the return map onto the capped cone."""


class NonFiniteStressError(FloatingPointError):
    """The march produced NaN or inf; the message says where."""


def problem_from_scene(scene) -> BinProblem:
    """The discrete problem a validated equilibrium scene asks for."""
    g, m, e = scene.grid, scene.material, scene.effects
    return build_problem(
        m.phi,
        m.delta,
        wall=scene.wall,
        state=m.state,
        dx=g.dx,
        depth=g.depth,
        cfl=g.cfl,
        dy=g.dy,
        scheme=g.scheme,
        limiter=g.limiter,
        theta=g.theta,
        coupling=scene.coupling,
        zeta_phi=e.internal_friction.zeta if e.internal_friction else 0.0,
        zeta_delta=e.wall_friction.zeta if e.wall_friction else 0.0,
        zeta_rho=e.density.zeta if e.density else 0.0,
        surcharge=scene.surcharge,
        cap_speed=g.cap_speed,
    )


def node_positions(p: BinProblem) -> np.ndarray:
    return -0.5 + np.arange(p.nx + 1) / p.nx


def kept_levels(p: BinProblem, y_every: int = 1, y: tuple[float, ...] | None = None):
    """Half-step indices (even: node levels) the output keeps."""
    if y is not None:
        lv = 2 * np.rint(np.asarray(y) / (2 * p.dy)).astype(np.int64)
        return np.unique(np.clip(lv, 0, p.n_half))
    return np.arange(0, p.n_half + 1, 2 * y_every, dtype=np.int64)


def kept_nodes(p: BinProblem, x="all") -> np.ndarray:
    if isinstance(x, str):
        return np.arange(p.nx + 1, dtype=np.int64)
    return np.unique(np.rint((np.asarray(x) + 0.5) * p.nx).astype(np.int64))


def march(
    p: BinProblem,
    realizations: range,
    seed: int,
    levels: np.ndarray,
    nodes: np.ndarray,
    fields=("sigma_xx", "sigma_xy", "sigma_yy"),
    diagnostics: bool = False,
    initial: tuple[np.ndarray, np.ndarray] | None = None,
) -> dict[str, np.ndarray]:
    """Run the kernel for one contiguous block of realizations.

    Returns arrays with the realization axis last: fields (n_levels, n_nodes, R), counters
    (R,), and with ``diagnostics`` the load per half step (n_half + 1, R) and the wall shear of
    the wall fluxes (n_half, 2, R). ``initial`` = (sigma_xy, sigma_yy) at the nodes of y = 0
    replaces the uniform surcharge (for constructed test problems).
    """
    m_nodes = p.nx if p.periodic else p.nx + 1
    if initial is None:
        initial = (np.zeros(m_nodes), np.full(m_nodes, float(p.surcharge)))
    n_real = len(realizations)
    shape = (len(levels), len(nodes), n_real)
    empty = np.empty((0, len(nodes), n_real))
    out = {
        f: (np.empty(shape) if f in fields else empty) for f in ("sigma_xx", "sigma_xy", "sigma_yy")
    }
    caps, caps_w, cfl = np.zeros(n_real), np.zeros(n_real), np.zeros(n_real)
    load = np.empty((p.n_half + 1, n_real)) if diagnostics else np.empty((0, n_real))
    shear = np.zeros((p.n_half, 2, n_real)) if diagnostics else np.empty((0, 2, n_real))
    prm = np.array(
        [p.phi, p.zeta_phi, p.zeta_rho, p.branch * 2 * p.gamma, p.branch, p.delta, p.zeta_delta]
    )
    k0, k1 = split_seed(seed)
    r_bad, n_bad, j_bad = kernel.march_kernel(
        prm,
        p.nx,
        p.n_half,
        p.dy,
        p.theta,
        p.conservative,
        kernel.WALL_CODES[p.wall],
        np.ascontiguousarray(initial[0], dtype=float),
        np.ascontiguousarray(initial[1], dtype=float),
        np.ascontiguousarray(levels, dtype=np.int64),
        np.ascontiguousarray(nodes, dtype=np.int64),
        out["sigma_xy"],
        out["sigma_yy"],
        out["sigma_xx"],
        caps,
        caps_w,
        cfl,
        load,
        shear,
        realizations.start,
        k0,
        k1,
    )
    if r_bad >= 0:
        grid = "node" if n_bad % 2 == 0 else "cell"
        raise NonFiniteStressError(
            f"non-finite stress in realization {r_bad} at depth y = {n_bad * p.dy:.6g} "
            f"(half step {n_bad}), {grid} {j_bad}"
        )
    res = {f: out[f] for f in fields}
    res.update(caps=caps, wall_caps=caps_w, cfl_max=cfl)
    if diagnostics:
        res.update(load=load, wall_shear=shear)
    return res


def solve(
    scene,
    progress: Callable[[int], None] | None = None,
    realizations: range | None = None,
) -> xr.Dataset:
    """Run an equilibrium scene: ``sigma_*(realization, y, x)`` as its output selects.

    ``realizations`` restricts the run to one block (an ensemble chunk); without it every
    realization runs here and the return-map summary is checked (:func:`summarize_caps`).
    """
    from ..runs import chunks, effective_realizations
    from ..store import provenance

    p = problem_from_scene(scene)
    whole = realizations is None
    if whole:
        realizations = range(effective_realizations(scene)[0])
    out_sel = scene.output
    levels = kept_levels(p, out_sel.y_every, out_sel.y)
    nodes = kept_nodes(p, out_sel.x)
    fields = tuple(out_sel.fields)
    parts = []
    for sub in chunks(len(realizations), scene.ensemble.chunk):
        block = range(realizations.start + sub.start, realizations.start + sub.stop)
        parts.append(march(p, block, scene.ensemble.seed, levels, nodes, fields))
        if progress is not None:
            progress(len(block))
    ds = to_dataset(scene, p, parts, levels, nodes, provenance, realizations.start)
    return summarize_caps(ds, warn=whole)


_LONG = {
    "sigma_xx": "horizontal normal stress sigma_xx",
    "sigma_xy": "shear stress sigma_xy",
    "sigma_yy": "vertical normal stress sigma_yy",
}


def to_dataset(scene, p: BinProblem, parts, levels, nodes, provenance, start=0) -> xr.Dataset:
    """Label the kernel's arrays: dims (realization, y, x), parameters as scalar coords."""
    x = node_positions(p)[nodes]
    y = levels * p.dy
    data = {}
    for f in scene.output.fields:
        arr = np.concatenate([q[f] for q in parts], axis=2)  # (y, x, R)
        data[f] = (
            ("realization", "y", "x"),
            np.ascontiguousarray(arr.transpose(2, 0, 1)),
            {"units": "rho g D", "long_name": _LONG[f]},
        )
    n_cells = (p.nx + 1) * p.n_half
    caps = np.concatenate([q["caps"] for q in parts])
    wall_caps = np.concatenate([q["wall_caps"] for q in parts])
    cfl = np.concatenate([q["cfl_max"] for q in parts])
    data["cap_events"] = (
        "realization",
        caps.astype(np.int64),
        {"long_name": "cell updates returned onto the capped yield cone", "units": "1"},
    )
    data["wall_cap_events"] = (
        "realization",
        wall_caps.astype(np.int64),
        {"long_name": "wall states whose random friction exceeded the cap", "units": "1"},
    )
    data["cfl_realized"] = (
        "realization",
        cfl,
        {"long_name": "largest realized |lambda| dy/dx over the run", "units": "1"},
    )
    e = scene.effects
    zetas = {
        "zeta_internal": e.internal_friction.zeta if e.internal_friction else 0.0,
        "zeta_wall": e.wall_friction.zeta if e.wall_friction else 0.0,
        "zeta_density": e.density.zeta if e.density else 0.0,
    }
    listed = {
        v
        for k, v in zetas.items()
        if getattr(
            e,
            {
                "zeta_internal": "internal_friction",
                "zeta_wall": "wall_friction",
                "zeta_density": "density",
            }[k],
        )
        is not None
    }
    coords = {
        "realization": (
            "realization",
            start + np.arange(len(caps)),
            {"long_name": "realization index (random stream key)"},
        ),
        "y": (
            "y",
            y,
            {"units": "D", "long_name": "depth below the fill surface", "positive": "down"},
        ),
        "x": ("x", x, {"units": "D", "long_name": "position across the bin (walls at +-1/2)"}),
        "phi": (
            (),
            scene.material.phi,
            {"units": "degree", "long_name": "internal friction angle"},
        ),
        "delta": (
            (),
            scene.material.delta,
            {"units": "degree", "long_name": "wall friction angle"},
        ),
        "zeta": (
            (),
            listed.pop() if len(listed) == 1 else 0.0 if not listed else np.nan,
            {"units": "1", "long_name": "common relative spread of the random effects"},
        ),
        **{
            k: ((), v, {"units": "1", "long_name": f"relative spread, {k[5:]}"})
            for k, v in zetas.items()
        },
    }
    ds = xr.Dataset(data, coords=coords)
    ds.attrs = provenance(
        scene,
        {
            "scheme": scene.grid.scheme,
            "limiter": scene.grid.limiter,
            "theta": p.theta,
            "wall": p.wall,
            "coupling": scene.coupling,
            "state": scene.material.state,
            "dx": p.dx,
            "dy": p.dy,
            "cfl": p.cfl,
            "n_half_steps": p.n_half,
            "lambda_bound": p.lambda_bound,
            "cap_angle_deg": np.degrees(p.gamma),
            "psi_wall_deg": np.degrees(p.psi_wall),
            "surcharge": p.surcharge,
            "cell_updates_per_realization": n_cells,
            "cap_fraction_warn_threshold": CAP_FRACTION_WARN,
        },
    )
    return ds


def summarize_caps(ds: xr.Dataset, warn: bool = True) -> xr.Dataset:
    """Record the return-map totals in the attributes; warn above the threshold."""
    n_cells = int(ds.attrs["cell_updates_per_realization"])
    caps = ds.cap_events.values
    frac = float(caps.sum()) / max(1, n_cells * len(caps))
    ds.attrs.update(
        {
            "cap_events_total": int(caps.sum()),
            "cap_fraction": frac,
            "wall_cap_events_total": int(ds.wall_cap_events.values.sum()),
            "cfl_realized_max": float(ds.cfl_realized.values.max()),
        }
    )
    if warn and frac > CAP_FRACTION_WARN:
        warnings.warn(
            f"scene {ds.attrs.get('scene_name')!r}: {frac:.2%} of cell updates needed the "
            f"return map onto the capped yield cone (threshold {CAP_FRACTION_WARN:.1%}); the "
            "statistics depend on that treatment here",
            CapWarning,
            stacklevel=2,
        )
    return ds
