"""Functions compiled only into the kernels that call them.

A kernel's inner function (a row of the march, a level's draws, a field's loop) is never
called from Python. Registered with :func:`numba.extending.register_jitable` rather than
made a dispatcher of its own, it is compiled once per signature when a kernel that calls
it is, and linked into that kernel as a dispatcher's callee is, but numba makes no Python
entry for it: no CPython wrapper is generated, optimized and emitted for every inner
function of a first run (docs/performance.md, "The first run", has what that saves).
The kernel's cache file holds its inner functions' code.

One caller kind: numba keys an overload's compiled implementation by the flags of the
function being compiled when it is called, and a dispatcher's flags differ from an inner
function's. An inner function called both by a dispatcher (``march_block``) and by an
inner function is compiled twice; such a function is a dispatcher itself, or its callers
are all of one kind.

From Python, an inner function is the plain Python function, uncompiled. What calls one
from Python (the numpy reference's uniforms, a test or benchmark of one loop) takes
:func:`entry`, a dispatcher compiled with the function's own options.
"""

from __future__ import annotations

from collections.abc import Callable

import numba
from numba.extending import register_jitable

#: every inner function and its jit options (the tests read the kernels by it, entry
#: compiles by it)
REGISTERED: dict[Callable, dict] = {}
_ENTRIES: dict[Callable, Callable] = {}


def inner(**options) -> Callable[[Callable], Callable]:
    """Decorator: register ``fn`` as an inner function compiled with numba's jit
    ``options`` (``error_model``, ``fastmath``; ``inline``: numba's, "never" by default)."""

    def wrap(fn: Callable) -> Callable:
        register_jitable(**options, no_cfunc_wrapper=True)(fn)
        REGISTERED[fn] = options
        return fn

    return wrap


def entry(fn: Callable) -> Callable:
    """A dispatcher of the inner function ``fn``, to call it from Python: compiled (and
    cached) with the options ``fn`` was registered with, once per process."""
    if fn not in REGISTERED:
        raise ValueError(f"{fn.__qualname__} is not an inner function (pipeline.inner.inner)")
    if fn not in _ENTRIES:
        _ENTRIES[fn] = numba.njit(cache=True, nogil=True, **REGISTERED[fn])(fn)
    return _ENTRIES[fn]
