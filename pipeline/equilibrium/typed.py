"""numba typing of :func:`pointwise.lit` and :func:`pointwise.tiny`: compile-time constants
in the floating type of their second argument, so that a float32 kernel stays in float32
arithmetic (a bare literal is float64 in numba and promotes everything it touches).

Imported for its side effect by the modules that compile pointwise formulas
(:mod:`.noise`, :mod:`.kernel`).
"""

from __future__ import annotations

import numpy as np
from numba.core import types
from numba.extending import overload
from numba.np.numpy_support import as_dtype

from . import pointwise as pw


def _float_type(like):
    t = like.dtype if isinstance(like, types.Array) else like
    return as_dtype(t).type if isinstance(t, types.Float) else np.float64


@overload(pw.lit, inline="always")
def _ov_lit(value, like):
    cast = _float_type(like)
    return lambda value, like: cast(value)


@overload(pw.tiny, inline="always")
def _ov_tiny(like):
    cast = _float_type(like)
    floor = cast(1e-30 if cast is np.float32 else 1e-300)
    return lambda like: floor
