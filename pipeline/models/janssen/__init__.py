"""Model ``janssen``: the Janssen mean and the exact moments of its stochastic forms, in
closed form (:mod:`pipeline.janssen.closed_forms`); nothing is simulated.

``scene``: the Janssen family's schema and checks; ``model``: the runtime.
"""

from __future__ import annotations

from ..spec import ModelSpec
from . import scene


def _load():
    from .model import MODEL

    return MODEL


SPEC = ModelSpec(
    name="janssen",
    scene=scene.JanssenScene,
    check=scene.check,
    sweep=scene.SWEEP,
    derived=scene.DERIVED,
    fields=(),
    load=_load,
)
