"""A run point: one validated scene point, resolved once for every controller.

:func:`resolve` asks the point's model for its problem, its footprint and so its chunk, and
counts its realizations; :mod:`pipeline.limits`, :mod:`pipeline.runs`,
:mod:`pipeline.ensemble` and :mod:`pipeline.cli` are handed the :class:`RunPoint` and never
rebuild the problem or recompute the chunk. The point's scene records the chunk that ran
(``ensemble.chunk: auto`` resolved), so a result's ``scene_yaml`` reruns as itself.
"""

from __future__ import annotations

import hashlib
from dataclasses import dataclass
from functools import cached_property
from typing import Any

import numpy as np

from .chunking import auto_chunk
from .errors import SceneError
from .models.base import Footprint, Model
from .models.registry import Scene, model_of
from .precision import compute_precision
from .scene import random_effects, scene_yaml, sweep_points
from .sources import source_hash


@dataclass(frozen=True)
class RunPoint:
    """What a run of one scene point needs, worked out once.

    Attributes
    ----------
    scene : Scene
        The validated point, its ``ensemble.chunk`` resolved.
    model : Model
        The runtime of the scene's model.
    problem : object
        The model's problem, built once (cheap: nothing of the run's size).
    chunk : int
        Realizations a task runs.
    footprint : Footprint
        What one realization costs.
    realizations : int
        Realizations to run (1 for a scene without random effects).
    note : str
        Why ``realizations`` differs from what the scene asked for ('' when it does not).
    """

    scene: Scene
    model: Model
    problem: Any
    chunk: int
    footprint: Footprint
    realizations: int
    note: str = ""

    @cached_property
    def prepared(self) -> Any:
        """What the model's ``run_block`` advances, made once on first use: after the limits
        are checked, since it may hold arrays that grow with the run (the kept levels)."""
        return self.model.prepare(self.scene, self.problem)

    @property
    def name(self) -> str:
        return self.scene.name

    @property
    def reduced(self) -> bool:
        """Whether the run's blocks are moments (output.reduce: moments), not realizations."""
        out = getattr(self.scene, "output", None)
        return out is not None and getattr(out, "reduce", "none") == "moments"

    def key(self, float32: bool = False) -> str:
        """The run's identity, which its blocks carry (:func:`scene_key`)."""
        return scene_key(self.scene, float32)

    @property
    def simulates(self) -> bool:
        return self.model.simulates


def scene_key(scene: Scene, float32: bool = False) -> str:
    """Identity of a run for its shards: everything that changes their numbers. The
    canonical scene (seed, chunk and the compute precision grid.precision included), the
    stored dtype (``float32``: rounded on writing), and the package's source hash (an
    edited checkout is another code, whatever its version says)."""
    text = "\n".join(
        [
            scene_yaml(scene),
            f"compute={compute_precision(scene)}",
            f"stored_float32={float32}",
            source_hash(),
        ]
    )
    return hashlib.sha256(text.encode()).hexdigest()[:16]


def resolve(scene: Scene) -> RunPoint:
    """The run point of a validated scene point (a scene without ``sweep``)."""
    if scene.sweep is not None:
        raise ValueError(f"scene {scene.name!r} is a sweep: resolve each of its points")
    model = model_of(scene)
    problem = model.build(scene)
    footprint = model.footprint(scene, problem)
    chunk = scene.ensemble.chunk
    if chunk == "auto":
        item = 4 if compute_precision(scene) == "float32" else 8
        chunk = auto_chunk(footprint, item)
        ensemble = scene.ensemble.model_copy(update={"chunk": chunk})
        scene = scene.model_copy(update={"ensemble": ensemble})
    n, note = scene.ensemble.realizations, ""
    if n > 1 and not random_effects(scene):
        n, note = (
            1,
            (
                f"scene {scene.name!r} has no random effect: ensemble.realizations = {n} would "
                "repeat one deterministic solution, running 1 realization"
            ),
        )
    if not model.simulates:
        n = 1  # closed forms: one evaluation
    return RunPoint(scene, model, problem, chunk, footprint, n, note)


def resolve_points(scene: Scene) -> list[RunPoint]:
    """One run point per sweep point of ``scene`` (the scene's own if it has no sweep).

    A sweep's points line up on one depth axis: where each point's depth step follows from
    its physics and no depths were requested (``output.y``), points whose kept depths differ
    are refused before any work (they cannot be labelled on one axis)."""
    points = [resolve(p) for p in sweep_points(scene)]
    if scene.sweep is not None and len(points) > 1:
        _check_same_depths(points)
    return points


def _check_same_depths(points: list[RunPoint]) -> None:
    grids = []
    for pt in points:
        depths = pt.model.depths
        if depths is None or getattr(getattr(pt.scene, "output", None), "y", None) is not None:
            return
        grids.append(np.asarray(depths(pt.scene, pt.problem)))
    first = grids[0]
    for pt, g in zip(points[1:], grids[1:], strict=True):
        if g.shape != first.shape or not np.allclose(g, first, rtol=0, atol=1e-12):
            raise SceneError(
                f"sweep: the points keep different depths ({points[0].name!r}: {first.size} "
                f"levels to y = {first[-1]:.6g}; {pt.name!r}: {g.size} levels to "
                f"{g[-1]:.6g}: each point's depth step follows from its phi and delta); give "
                "output.y, the depths to keep, and every point is labelled on them"
            )


def require_point(value: object, who: str) -> RunPoint:
    """``value`` if it is a run point, else a TypeError naming ``who`` and the way to one:
    below the command only resolved points flow (a scene is resolved once, here)."""
    if not isinstance(value, RunPoint):
        raise TypeError(
            f"{who} takes a RunPoint, not {type(value).__name__}: "
            "pipeline.point.resolve(scene) makes one of a scene point "
            "(pipeline.runs.run_all runs a scene, sweeps included)"
        )
    return value
