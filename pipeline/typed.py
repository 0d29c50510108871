"""numba typing of :func:`pipeline.precision.lit` and :func:`~pipeline.precision.tiny`:
compile-time casts into the floating type of their last argument, so that a float32 kernel
stays in float32 arithmetic (numba types a bare literal as float64, which promotes
everything it touches).

Imported for its side effect by every module whose kernels use them (the equilibrium
kernels, the SDE kernels).
"""

from __future__ import annotations

import numpy as np
from numba.core import types
from numba.extending import overload
from numba.np.numpy_support import as_dtype

from . import precision


def float_type(like):
    """The numpy floating type of a numba type (an array's dtype, or a scalar), float64 for
    anything else."""
    t = like.dtype if isinstance(like, types.Array) else like
    return as_dtype(t).type if isinstance(t, types.Float) else np.float64


@overload(precision.lit, inline="always")
def _ov_lit(value, like):
    cast = float_type(like)
    return lambda value, like: cast(value)


@overload(precision.tiny, inline="always")
def _ov_tiny(like):
    cast = float_type(like)
    floor = cast(1e-30 if cast is np.float32 else 1e-300)
    return lambda like: floor
