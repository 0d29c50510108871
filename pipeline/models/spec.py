"""What a model tells the rest of the package before anything runs: its scene schema, its
consistency checks, its sweep axes and the fields it keeps per realization.

A model is a package under :mod:`pipeline.models` whose ``__init__`` defines ``SPEC``, a
:class:`ModelSpec`; :mod:`pipeline.models.registry` lists the packages. A spec imports no
numpy, xarray or kernel: scenes validate without them. The model's runtime (a
:class:`~pipeline.models.base.Model`: prepare, run a block, finish, footprint) is loaded the
first time a run asks for it.
"""

from __future__ import annotations

from collections.abc import Callable, Mapping
from dataclasses import dataclass, field
from functools import cache
from typing import TYPE_CHECKING, Any

from ..schema import SweepSetter, effect_value, set_material, set_on_every_effect

if TYPE_CHECKING:  # pragma: no cover
    from .base import Model


@dataclass(frozen=True)
class SweepAxis:
    """One axis of a scene's ``sweep:``.

    Attributes
    ----------
    apply : callable(raw: dict, value) -> None
        Puts a point's value into the scene mapping.
    coordinate : callable(scene) -> value, or None
        The axis's coordinate value for a validated point; None where the point's result
        already has the axis as a coordinate (``phi``, ``delta``).
    attrs : dict
        Attributes of the coordinate (units, long name) where ``coordinate`` makes it.
    """

    apply: SweepSetter
    coordinate: Callable[[Any], Any] | None = None
    attrs: Mapping[str, str] = field(default_factory=dict)


def material_axes() -> dict[str, SweepAxis]:
    """The sweep axes of a model with a material: phi and delta (already coordinates of
    every point's result)."""
    return {"phi": SweepAxis(set_material("phi")), "delta": SweepAxis(set_material("delta"))}


def effect_axis(key: str) -> SweepAxis:
    """A sweep axis that sets ``key`` of every listed effect (a spread, an intensity)."""
    return SweepAxis(set_on_every_effect(key), lambda s: effect_value(s, key))


def correlation_length_axis() -> SweepAxis:
    """The sweep axis ``ell``: the correlation length of every listed effect."""
    return SweepAxis(
        set_on_every_effect("ell", "correlation_length"),
        lambda s: effect_value(s, "correlation_length"),
        {"units": "D", "long_name": "correlation length"},
    )


@dataclass(frozen=True, eq=False)  # compared and hashed by identity: one spec a model
class ModelSpec:
    """A model as the scene, the sweeps and the products see it.

    Attributes
    ----------
    name : str
        The scene's ``model`` key.
    scene : type
        The pydantic class a scene of this model validates into.
    check : callable(scene) -> None
        Cross-field rules the field types cannot say; raises
        :class:`~pipeline.errors.SceneError` with one line.
    sweep : mapping of axis name -> :class:`SweepAxis`
        The axes ``sweep:`` may list, in the order points expand (the last fastest).
    derived : tuple of str
        Scalar coordinates of a result that follow from swept parameters (a name, or a
        prefix ending in ``_``): a combined sweep carries them along the swept axes.
    fields : tuple of str
        Per-realization output fields (their moments are what ``reduce: moments`` keeps).
    load : callable() -> Model
        Imports and returns the runtime; called once (cached by :func:`runtime`).
    compile_seconds : float
        About how long a first run compiles the model's kernels on two cores, as the line
        that says so states it (0: nothing compiles). The figures: docs/performance.md.
    """

    name: str
    scene: type
    check: Callable[[Any], None]
    sweep: Mapping[str, SweepAxis]
    derived: tuple[str, ...]
    fields: tuple[str, ...]
    load: Callable[[], Model]
    compile_seconds: float = 0.0


@cache
def runtime(spec: ModelSpec) -> Model:
    """The model's runtime, imported on first use."""
    return spec.load()
