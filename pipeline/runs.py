"""The controller: a run point -> its labelled :class:`xarray.Dataset`.

It runs a point's realizations block by block through the point's model (the one chunk
loop of the package; :mod:`pipeline.ensemble` schedules the same blocks as tasks), and
lets the model finish the combined result. The point (:mod:`pipeline.point`) holds the
model, the prepared problem and the chunk, resolved once; this module never reaches inside
a kernel, and the physics modules never import it.
"""

from __future__ import annotations

from collections.abc import Callable, Iterator

import numpy as np
import xarray as xr

from .errors import SceneError
from .models.registry import spec_of
from .point import RunPoint, require_point, resolve_points
from .scene import Scene, scene_yaml, sweep_axes
from .units import cf_attributes


def blocks(realizations: range, size: int) -> Iterator[range]:
    """Contiguous blocks of at most ``size`` realizations covering ``realizations``, lazily
    (a run of 1e12 realizations never holds its chunk list)."""
    for a in range(realizations.start, realizations.stop, size):
        yield range(a, min(a + size, realizations.stop))


def chunks(n: int, size: int) -> list[range]:
    """``list(blocks(range(n), size))``."""
    return list(blocks(range(n), size))


def run_block(point: RunPoint, realizations: range) -> xr.Dataset:
    """One block of a point's realizations, labelled (what an ensemble task computes)."""
    require_point(point, "run_block")
    return cf_attributes(point.model.run_block(point.scene, point.prepared, realizations))


def compute_block(
    point: RunPoint,
    block: range,
    write: Callable[[range, xr.Dataset], None],
    parts: list[xr.Dataset] | None = None,
) -> int:
    """Compute a block (or assemble it from ``parts``, its consecutive pieces computed
    apart: the same numbers, since realization r does not depend on the block it runs in),
    reduce it to moments if the scene asks, and hand it to ``write`` (the sink's); returns
    the realizations finished."""
    ds = run_block(point, block) if parts is None else concat_pieces(list(parts))
    if point.reduced:
        from .products import chunk_moments  # with scipy: only a moments-only run needs it

        ds = chunk_moments(ds)
    write(block, ds)
    return len(block)


def concat_blocks(parts: list[xr.Dataset]) -> xr.Dataset:
    """Blocks of one run, in realization order, as one dataset (attributes of the first)."""
    if len(parts) == 1:
        return parts[0]
    return xr.concat(
        parts,
        dim="realization",
        data_vars="minimal",
        coords="minimal",
        compat="override",
        combine_attrs="override",
    )


def concat_pieces(parts: list[xr.Dataset]) -> xr.Dataset:
    """The pieces of one block, computed apart (:func:`pipeline.chunking.split_block`), as
    that block: :func:`concat_blocks`, each variable whose first dimension is realization
    concatenated by numpy in one copy."""
    if len(parts) == 1:
        return parts[0]
    first = parts[0]
    big = [n for n, v in first.data_vars.items() if v.dims[:1] == ("realization",)]
    ds = concat_blocks([p.drop_vars(big) for p in parts])
    for n in big:
        arrays = [np.asarray(p[n].values) for p in parts]
        ds[n] = xr.Variable(first[n].dims, np.concatenate(arrays, axis=0), first[n].attrs)
    return ds[list(first.data_vars)]


def run(point: RunPoint, progress: Callable[[int], None] | None = None) -> xr.Dataset:
    """Run one point (no sweep) in this process and return its finished result. A closed
    form is a run of one block (its point has one realization)."""
    model, scene = require_point(point, "run").model, point.scene
    parts = []
    for block in blocks(range(point.realizations), point.chunk):
        parts.append(model.run_block(scene, point.prepared, block))
        if progress is not None:
            progress(len(block))
    return cf_attributes(model.finish(scene, concat_blocks(parts), True))


def run_all(
    scene: Scene,
    progress: Callable[[int], None] | None = None,
    points: list[RunPoint] | None = None,
) -> xr.Dataset:
    """Run every sweep point; a sweep becomes one dataset with the swept axes as dimensions.
    ``points``: the scene's run points, if already resolved."""
    points = resolve_points(scene) if points is None else points
    if scene.sweep is None:
        return run(points[0], progress)
    return combine_points(scene, points, [run(p, progress) for p in points])


def combine_points(scene: Scene, points: list[RunPoint], results: list[xr.Dataset]) -> xr.Dataset:
    """One dataset from the results of a sweep's points, the swept axes as dimensions.

    ``ds.sigma_yy.sel(phi=30, delta=15)`` then selects a point; the coordinates the model
    names as derived from the swept parameters (alpha, the per-effect spreads) become
    coordinates along the sweep.
    """
    spec = spec_of(scene)
    axes = list(sweep_axes(scene))
    derived = tuple(spec.derived)
    parts = []
    for point, ds in zip(points, results, strict=True):
        ds = _label_requested_depths(point, ds)
        for axis in axes:
            sweep_axis = spec.sweep[axis]
            if sweep_axis.coordinate is not None:
                value = sweep_axis.coordinate(point.scene)
                ds = ds.assign_coords({axis: ((), value, dict(sweep_axis.attrs))})
        ds = ds.expand_dims(axes)
        scalar = [c for c in ds.coords if ds[c].ndim == 0 and c not in axes]
        varying = [c for c in scalar if c in derived or c.startswith(derived_prefixes(derived))]
        if "y_depth" in ds.coords:  # the level each point kept for a requested depth
            varying.append("y_depth")
        parts.append(ds.assign_coords({c: ds[c].expand_dims(axes) for c in varying}))
    combined = xr.combine_by_coords(
        parts,
        data_vars="all",
        coords="different",
        compat="no_conflicts",
        join="outer",
        combine_attrs="drop_conflicts",
    )
    first = {
        k: v for k, v in parts[0].attrs.items() if not ("geometry" in axes and k == "bin_geometry")
    }
    combined.attrs = {
        **first,
        "title": f"binstress sweep of scene {scene.name!r} over {', '.join(axes)}",
        "scene_name": scene.name,
        "scene_yaml": scene_yaml(scene),
        "sweep_axes": " ".join(axes),
        "sweep_points": len(points),
        **_sweep_summaries(parts),
    }
    return combined


def _sweep_summaries(parts: list[xr.Dataset]) -> dict:
    """The points' summary attributes over the whole sweep: a ``*_total`` summed, a
    ``*_max`` the largest, ``cap_fraction`` weighted by each point's cell updates."""
    attrs = [ds.attrs for ds in parts]
    out: dict = {}
    for k in attrs[0]:
        vals = [a.get(k) for a in attrs]
        if not all(isinstance(v, int | float | np.number) for v in vals):
            continue
        if k.endswith("_total"):
            out[k] = type(vals[0])(sum(vals))
        elif k.endswith("_max"):
            out[k] = max(vals)
    cells = [a.get("cell_updates_per_realization") for a in attrs]
    reals = [ds.sizes.get("realization", 1) for ds in parts]
    fracs = [a.get("cap_fraction") for a in attrs]
    if all(v is not None for v in (*cells, *reals, *fracs)):
        w = [float(c) * float(r) for c, r in zip(cells, reals, strict=True)]
        out["cap_fraction"] = sum(f * x for f, x in zip(fracs, w, strict=True)) / max(sum(w), 1)
    return out


def _label_requested_depths(point: RunPoint, ds: xr.Dataset) -> xr.Dataset:
    """A point that kept the depths ``output.y`` asked for, labelled by those depths.

    Each point of a sweep over phi or delta has its own depth step, so the level nearest a
    requested depth lies at a slightly different y in each: labelled by the requested depth
    (coordinate ``y``), with the depth each point kept as ``y_depth`` along the sweep, the
    points line up. Two requested depths that fall on one level are refused."""
    want = getattr(getattr(point.scene, "output", None), "y", None)
    if want is None or "y" not in ds.dims:
        return ds
    ys = sorted(set(want))
    if ds.sizes["y"] != len(ys):
        raise SceneError(
            f"output.y = {list(want)!r}: point {point.name!r} keeps {ds.sizes['y']} levels for "
            f"{len(ys)} depths (two fall on one level of its grid); give depths further apart"
        )
    kept = ds.y.variable.copy()
    kept.attrs = {**kept.attrs, "long_name": "depth of the level kept for y"}
    return ds.assign_coords(y_depth=kept).assign_coords(
        y=("y", np.asarray(ys, dtype=float), {**ds.y.attrs, "long_name": "requested depth"})
    )


def derived_prefixes(derived: tuple[str, ...]) -> tuple[str, ...]:
    """The prefixes (names ending in ``_``) among a spec's derived coordinates."""
    return tuple(d for d in derived if d.endswith("_"))


def total_realizations(points: list[RunPoint]) -> int:
    """Realizations over all run points (for progress bars)."""
    return sum(p.realizations for p in points)
