"""Model ``qmodel``: the weights ``w(realization, y, x)`` of the q-model (pipeline.qmodel).

Depth and width use the continuum's coordinates: layer d at y = d / L bin widths, site i at
x = (i + 1/2) / L - 1/2. A weight is in units of one site's own mean weight, so that
w / d is the vertical stress over its hydrostatic value.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import TYPE_CHECKING

import numpy as np

from ...errors import NonFiniteError
from ...provenance import provenance
from ...qmodel.problem import DISTRIBUTIONS, QProblem
from ..base import Footprint, Model, realization_coord, realization_first, y_coord

if TYPE_CHECKING:
    import xarray as xr


@dataclass(frozen=True)
class Prepared:
    """The lattice problem and the output selection of a scene."""

    problem: QProblem
    layers: np.ndarray  # kept layers, ascending, in 1 ... D
    sites: np.ndarray  # kept sites


def build(scene) -> QProblem:
    lat, q = scene.lattice, scene.q
    density = scene.effects.density
    return QProblem(
        width=lat.width,
        depth=lat.depth,
        neighbours=lat.neighbours,
        distribution=DISTRIBUTIONS[q.distribution],
        alpha=float(q.alpha) if q.alpha is not None else 1.0,
        periodic=scene.periodic,
        transfer=0.0 if scene.periodic else float(scene.wall.transfer),
        zeta=density.zeta if density is not None else 0.0,
    )


def kept_layers(scene, p: QProblem) -> np.ndarray:
    """The layers the output keeps: at the depths ``output.y`` (nearest layer), or every
    ``y_every``-th counted from the bottom (which is always kept)."""
    out = scene.output
    if out.y is not None:
        return np.unique(np.clip(np.rint(np.asarray(out.y) * p.width), 1, p.depth)).astype(np.int64)
    return np.arange(p.depth, 0, -out.y_every, dtype=np.int64)[::-1].copy()


def kept_sites(scene, p: QProblem) -> np.ndarray:
    x = scene.output.x
    if isinstance(x, str):
        return np.arange(p.width, dtype=np.int64)
    i = np.rint((np.asarray(x) + 0.5) * p.width - 0.5)
    return np.unique(np.clip(i, 0, p.width - 1)).astype(np.int64)


def prepare(scene, p: QProblem | None = None) -> Prepared:
    p = build(scene) if p is None else p
    return Prepared(p, kept_layers(scene, p), kept_sites(scene, p))


def as_tuple(p: QProblem) -> tuple:
    """The kernel's view of the problem."""
    return (
        p.width,
        p.depth,
        p.neighbours,
        p.distribution,
        float(p.alpha),
        p.periodic,
        float(p.transfer),
        float(p.zeta),
    )


def run_block(scene, prep: Prepared, realizations: range) -> xr.Dataset:
    import xarray as xr

    from ...qmodel.kernel import march  # numba: imported by a run, not by validate
    from ...streams import split_seed

    p = prep.problem
    n = len(realizations)
    fields = scene.output.fields
    out_w = np.empty((len(prep.layers), len(prep.sites), n))
    walls = "wall_load" in fields
    out_wall = np.empty((len(prep.layers) if walls else 0, 2, n))
    k0, k1 = split_seed(scene.ensemble.seed)
    r_bad, layer, site = march(
        as_tuple(p), prep.layers, prep.sites, realizations.start, k0, k1, out_w, out_wall
    )
    if r_bad >= 0:
        raise NonFiniteError(
            f"non-finite weight in realization {r_bad} at layer {layer} (depth y = "
            f"{layer / p.width:.6g}), site {site}: the gamma sampler rejected every attempt"
        )
    data = {}
    if "w" in fields:
        data["w"] = (
            ("realization", "y", "x"),
            realization_first(out_w),
            {
                "units": "1",
                "long_name": "weight a site carries, in units of one site's own mean weight",
            },
        )
    if walls:
        data["wall_load"] = (
            ("realization", "y", "wall"),
            realization_first(out_wall),
            {
                "units": "1",
                "long_name": "weight a wall carries from the layer above into this layer, in "
                "units of one site's own mean weight",
            },
        )
    x = (prep.sites + 0.5) / p.width - 0.5
    coords = {
        "realization": realization_coord(realizations.start, n),
        "y": y_coord(prep.layers / p.width),
        "layer": ("y", prep.layers, {"long_name": "layer index d (1: the top layer)"}),
        "x": ("x", x, {"units": "D", "long_name": "position across the bin (walls at +-1/2)"}),
        "site": ("x", prep.sites, {"long_name": "site index i in the layer"}),
        "zeta_density": ((), p.zeta, {"units": "1", "long_name": "relative spread, density"}),
    }
    if walls:
        coords["wall"] = ("wall", ["left", "right"], {"long_name": "wall (x = -1/2, +1/2)"})
    ds = xr.Dataset(data, coords=coords)
    q = scene.q
    ds.attrs = provenance(
        scene,
        {
            "lattice_width": p.width,
            "lattice_depth": p.depth,
            "neighbours": p.neighbours,
            "q_distribution": q.distribution,
            "q_alpha": p.alpha if q.distribution == "dirichlet" else 1.0,
            "wall": "periodic" if p.periodic else "transfer",
            "wall_transfer": p.transfer,
            "lattice": "staggered: site j passes to j, j + 1 below an even layer and to j - 1, "
            "j below an odd one"
            if p.neighbours == 2
            else "site j passes to j - 1, j, j + 1",
        },
    )
    return ds


def finish(scene, ds: xr.Dataset, whole: bool) -> xr.Dataset:
    return ds


def footprint(scene, p: QProblem | None = None) -> Footprint:
    p = build(scene) if p is None else p
    out = scene.output
    layers = len(out.y) if out.y is not None else p.depth // out.y_every + 1
    sites = p.width if isinstance(out.x, str) else len(out.x)
    kept = layers * (sites + 2)
    # two weight rows, the fractions and the scratch rows (N each), and the kept values twice
    return Footprint(
        steps=p.depth, cells=p.cells, kept=kept, working=(2 + 2 * p.neighbours) * p.width + 2 * kept
    )


MODEL = Model("qmodel", True, build, prepare, run_block, finish, footprint)
