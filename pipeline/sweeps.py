"""Parameter sweeps: the one place where axes become points and points get their names.

A sweep is an ordered mapping of axes to value lists; its points are the cartesian product in
that order, each named by its values (``paper_both_phi30_delta15_zeta0.1``). Both the scene's
own ``sweep:`` (:func:`pipeline.scene.sweep_points`, one process) and the workflow's figure
sweeps (``pipeline/rules/common.smk``, one job per point) expand through here, so a point is
the same point, under the same name, whichever runs it.
"""

from __future__ import annotations

import itertools
from collections.abc import Mapping, Sequence
from typing import Any

from .errors import SceneError

# axes whose value is named with the axis in front (phi30); the others stand alone (paper)
NUMERIC_AXES = ("phi", "delta", "zeta", "eps", "ell")


def check(axes: Mapping[str, Sequence[Any]], where: str = "sweep") -> None:
    """Refuse, before any work, axes whose points would collide: no axis, an axis without
    values, a value given twice, or two values that give one point name (names keep 6
    significant digits, so 0.1 and 0.1000001 would write one file)."""
    if not axes:
        raise SceneError(f"{where}: names no axis; give at least one, or leave {where} out")
    for axis, values in axes.items():
        values = list(values)
        if not values:
            raise SceneError(f"{where}.{axis} = []: give at least one value")
        seen: dict[str, Any] = {}
        for v in values:
            name = fmt(v)
            if name in seen:
                other = seen[name]
                why = (
                    f"{v!r} is given twice"
                    if other == v
                    else f"{other!r} and {v!r} both name the point '{axis}{name}' (a name "
                    "keeps 6 significant digits)"
                )
                raise SceneError(
                    f"{where}.{axis} = {values!r}: {why}; give each value once, distinct in "
                    "its first 6 significant digits"
                )
            seen[name] = v


def expand(axes: Mapping[str, Sequence[Any]]) -> list[dict[str, Any]]:
    """Every combination of the axes' values, in axis order (the last axis varies fastest)."""
    names = list(axes)
    return [dict(zip(names, combo, strict=True)) for combo in itertools.product(*axes.values())]


def fmt(value: Any) -> str:
    """A value as it stands in a name: ``30``, ``0.1``, ``m5`` for -5."""
    text = f"{value:g}" if isinstance(value, int | float) else str(value)
    return text.replace("-", "m")


def label(point: Mapping[str, Any]) -> str:
    """The point's name: its values in axis order, numeric ones behind their axis."""
    return "_".join(
        f"{axis}{fmt(v)}" if axis in NUMERIC_AXES else fmt(v) for axis, v in point.items()
    )
