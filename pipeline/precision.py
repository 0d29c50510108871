"""Compute precision (``grid.precision``): constants in the state's floating type.

A kernel compiled for float32 arrays stays in float32 arithmetic only if its constants are
float32 too: numba types a bare literal as float64 and promotes whatever it touches.
Kernels write a constant as ``lit(value, x)``, the value in the floating type of x; numpy
callers get the same from these plain functions, numba kernels a compile-time cast from
:mod:`pipeline.typed`. In float64 ``lit`` is the literal itself, bit for bit.

No numba here: scenes are validated without loading a kernel.
"""

from __future__ import annotations

import numpy as np


def lit(value, like):
    """``value`` in the floating type of ``like`` (an array or a scalar): a literal, or a
    float64 value to round (a random number made in double)."""
    return np.result_type(like).type(value)


def compute_precision(scene) -> str:
    """The kernel arithmetic a scene asks for (``grid.precision``; float64 for models without
    it, such as the closed forms)."""
    return getattr(getattr(scene, "grid", None), "precision", "float64")


def tiny(like):
    """A positive floor below every squared stress scale, representable in like's type
    (1e-300 in float64; 1e-30 in float32, whose smallest normal is 1.2e-38)."""
    return lit(1e-30 if np.result_type(like) == np.float32 else 1e-300, like)
