"""The interface every model offers to the controllers."""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass
from typing import Any

import xarray as xr

STRESS_UNITS = "rho g D"


@dataclass(frozen=True)
class Model:
    """What a controller may ask of a model, and nothing more.

    Attributes
    ----------
    name : str
        The scene's ``model`` key.
    simulates : bool
        False for closed forms: one evaluation, no realizations, no chunks.
    prepare : callable(scene) -> problem
        The discrete problem of a validated scene (cheap; each ensemble task calls it).
    run_block : callable(scene, problem, realizations: range) -> Dataset
        Realizations ``realizations`` of the scene, labelled (the realization coordinate
        is the random-stream key, so a block is the same numbers wherever it runs).
    finish : callable(scene, Dataset, whole: bool) -> Dataset
        The combined result of all blocks: totals of the per-realization diagnostics and
        their warnings (``whole``: the dataset holds every realization of the run).
    """

    name: str
    simulates: bool
    prepare: Callable[[Any], Any]
    run_block: Callable[[Any, Any, range], xr.Dataset]
    finish: Callable[[Any, xr.Dataset, bool], xr.Dataset]


def y_coord(values) -> xr.Variable:
    """The depth coordinate every model labels its levels with."""
    return xr.Variable(
        "y", values, {"units": "D", "long_name": "depth below the fill surface", "positive": "down"}
    )


def realization_coord(start: int, n: int):
    import numpy as np

    return (
        "realization",
        np.arange(start, start + n),
        {"long_name": "realization index (random stream key)"},
    )
