"""The one table of models: scene ``model`` key -> :class:`~.base.Model`."""

from __future__ import annotations

from ..errors import SceneError
from . import equilibrium, janssen, sde
from .base import Model

MODELS: dict[str, Model] = {m.name: m for m in (janssen.MODEL, sde.MODEL, equilibrium.MODEL)}


def model_of(scene) -> Model:
    """The model a validated scene names."""
    try:
        return MODELS[scene.model]
    except KeyError:  # pragma: no cover - validation refuses unknown models first
        raise SceneError(f"model = {scene.model!r}: no such model") from None
