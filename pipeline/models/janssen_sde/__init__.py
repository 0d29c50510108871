"""Model ``janssen-sde``: Monte Carlo ensembles ``sigma_bar(realization, y)`` of the
stochastic Janssen equations (:mod:`pipeline.janssen.sde`, :mod:`pipeline.janssen.ou`).

``scene``: the schema and checks; ``model``: the runtime.
"""

from __future__ import annotations

from ..janssen.scene import DERIVED, SWEEP
from ..spec import ModelSpec
from . import scene


def _load():
    from .model import MODEL

    return MODEL


SPEC = ModelSpec(
    name="janssen-sde",
    scene=scene.SdeScene,
    check=scene.check,
    sweep=SWEEP,
    derived=DERIVED,
    fields=("sigma_bar",),
    load=_load,
    compile_seconds=6,
)
