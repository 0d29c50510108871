"""Model ``qmodel``: the q-model of Coppersmith et al. (1996), weights ``w(realization, y,
x)`` on a lattice (:mod:`pipeline.qmodel`), beside the continuum it is contrasted with.

``scene``: the schema and checks; ``model``: the runtime.
"""

from __future__ import annotations

from ..spec import ModelSpec
from . import scene


def _load():
    from .model import MODEL

    return MODEL


SPEC = ModelSpec(
    name="qmodel",
    scene=scene.QScene,
    check=scene.check,
    sweep=scene.SWEEP,
    derived=scene.DERIVED,
    fields=scene.FIELDS,
    load=_load,
    compile_seconds=12,
)
