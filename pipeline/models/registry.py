"""The one table of models: scene ``model`` key -> :class:`~.spec.ModelSpec`.

A model is a package of :mod:`pipeline.models` whose ``SPEC`` says what its scenes are; it
joins the table here (its import, and its name in ``SPECS``). Importing this module imports
the specs only (pydantic schemas: no numpy, xarray or kernel), so a scene validates without
them; a model's runtime is imported the first time a run asks for it (:func:`model_of`).
"""

from __future__ import annotations

import functools
import operator
from typing import TYPE_CHECKING, Any

from ..errors import SceneError
from .equilibrium import SPEC as EQUILIBRIUM
from .janssen import SPEC as JANSSEN
from .janssen_sde import SPEC as JANSSEN_SDE
from .qmodel import SPEC as QMODEL
from .spec import ModelSpec, runtime

if TYPE_CHECKING:  # pragma: no cover
    from .base import Model

SPECS: dict[str, ModelSpec] = {s.name: s for s in (JANSSEN, JANSSEN_SDE, EQUILIBRIUM, QMODEL)}

# the scene of any model (for annotations; validation dispatches on ``model``)
Scene = functools.reduce(operator.or_, (s.scene for s in SPECS.values()))


def spec_of(scene: Any) -> ModelSpec:
    """The spec of the model a validated scene names."""
    try:
        return SPECS[scene.model]
    except KeyError:  # pragma: no cover - validation refuses unknown models first
        raise SceneError(f"model = {scene.model!r}: no such model") from None


def model_of(scene: Any) -> Model:
    """The runtime of the model a validated scene names (imported on first use)."""
    return runtime(spec_of(scene))


def models() -> dict[str, Model]:
    """Every model's runtime (imports them all)."""
    return {name: runtime(spec) for name, spec in SPECS.items()}
