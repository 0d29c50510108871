"""Model ``equilibrium``: the Mohr-Coulomb equilibrium problem marched down the bin
(:mod:`pipeline.equilibrium`), stresses on ``(realization, y, x)``.

``scene``: the schema and checks; ``model``: the runtime.
"""

from __future__ import annotations

from ..spec import ModelSpec
from . import scene


def _load():
    from .model import MODEL

    return MODEL


SPEC = ModelSpec(
    name="equilibrium",
    scene=scene.EquilibriumScene,
    check=scene.check,
    sweep=scene.SWEEP,
    derived=scene.DERIVED,
    fields=scene.FIELDS,
    load=_load,
    compile_seconds=25,
)
