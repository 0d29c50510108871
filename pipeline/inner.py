"""Functions compiled only into the kernels that call them.

A kernel's inner function (a row of the march, a level's draws, a field's loop) is never
called from Python. Registered with :func:`numba.extending.register_jitable` rather than
made a dispatcher of its own, it is compiled once per signature when a kernel that calls
it is, and linked into that kernel as a dispatcher's callee is, but numba makes no Python
entry for it: no CPython wrapper is generated, optimized and emitted for every inner
function of a first run (docs/performance.md, "The first run", has what that saves).
The kernel's cache file holds its inner functions' code.

From Python, an inner function is the plain Python function (slow, and what the numpy
references do not call); a module that also needs one from Python compiles a dispatcher
of its own for it (:func:`pipeline.equilibrium.noise.uniform_field`).
"""

from __future__ import annotations

from collections.abc import Callable

from numba.extending import register_jitable

#: every inner function, for the tests that read the kernels (parameters, compiled IR)
REGISTERED: list[Callable] = []


def inner(**options) -> Callable[[Callable], Callable]:
    """Decorator: register ``fn`` as an inner function compiled with numba's jit
    ``options`` (``error_model``, ``fastmath``; ``inline``: numba's, "never" by default)."""

    def wrap(fn: Callable) -> Callable:
        register_jitable(**options, no_cfunc_wrapper=True)(fn)
        REGISTERED.append(fn)
        return fn

    return wrap
