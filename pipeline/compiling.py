"""Saying that the kernels compile, while they do: the one line of a first run.

numba compiles a kernel the first time a process calls it with new argument types, unless
the cache (:mod:`pipeline.jitcache`) holds it. numba's event API (``numba.core.event``)
fires ``numba:compile`` for a compile and never for a load from the cache, so a listener on
it speaks exactly when there is something to wait for, and a warm run says nothing.
"""

from __future__ import annotations

import contextlib
import sys
import threading
from collections.abc import Callable, Iterator


def message(what: str, seconds: float) -> str:
    """The line: what compiles, and about how long it takes."""
    return (
        f"binstress: compiling the {what} kernels for this CPU "
        f"(first run only, about {seconds:.0f} s)"
    )


@contextlib.contextmanager
def _on_compile(callback: Callable[[object], None]) -> Iterator[None]:
    """Within the block, ``callback(dispatcher)`` at the start of every numba compile."""
    from numba.core import event

    class Listener(event.Listener):
        def on_start(self, ev: event.Event) -> None:
            callback(ev.data["dispatcher"])

        def on_end(self, ev: event.Event) -> None:
            pass

    with event.install_listener("numba:compile", Listener()):
        yield


@contextlib.contextmanager
def announced(
    what: str, seconds: float, say: Callable[[str], None] | None = None
) -> Iterator[None]:
    """Within the block, the first numba compile (in any thread of this process) prints
    :func:`message` once, by ``say`` (default: a line on stderr).

    ``seconds`` <= 0: the model compiles nothing (a closed form), and nothing is installed
    or imported.
    """
    if seconds <= 0:
        yield
        return
    say = say or (lambda line: print(line, file=sys.stderr, flush=True))
    once = threading.Lock()
    said = []

    def first(_dispatcher) -> None:
        with once:
            if not said:
                said.append(True)
                say(message(what, seconds))

    with _on_compile(first):
        yield


# The scenes ``binstress warm`` runs, a model each: small, and together the kernels a run of
# that model compiles by default (float64; both layouts of the plane bin, and the round bin;
# white and correlated noise). ``every``: float32 and correlated fields too.
_EQ = {
    "model": "equilibrium",
    "material": {"phi": 30, "delta": 15},
    "effects": {"internal_friction": {"zeta": 0.1}, "wall_friction": {"zeta": 0.1},
                "density": {"zeta": 0.1}},
    "grid": {"dx": 0.1, "depth": 0.2},
    "output": {"fields": ["sigma_yy"], "x": [0.0]},
}  # fmt: skip
_FIELDS = {
    "internal_friction": {"zeta": 0.1, "correlation_length": 0.2},
    "wall_friction": {"zeta": 0.1, "correlation_length": 0.2},
    "density": {"zeta": 0.1, "correlation_length": 0.2},
}
_SDE = {
    "model": "janssen-sde",
    "material": {"phi": 30, "delta": 15},
    "effects": {"friction_noise": {"eps": 0.2}, "density_noise": {"eps": 0.1}},
    "grid": {"depth": 0.5, "dy": 0.01},
}
_Q = {
    "model": "qmodel",
    "lattice": {"width": 8, "depth": 8, "neighbours": 2},
    "q": {"distribution": "uniform"},
    "output": {"fields": ["w"]},
}


def _variants(model: str, every: bool) -> list[dict]:
    """The scenes that warm ``model``'s kernels."""
    precisions = ("float64", "float32") if every else ("float64",)
    out: list[dict] = []
    for precision in precisions:
        if model == "equilibrium":
            grid = _EQ["grid"] | {"precision": precision}
            for effects in (_EQ["effects"], _FIELDS) if every else (_EQ["effects"],):
                for geometry, n in (("plane", 24), ("plane", 2), ("axisymmetric", 24)):
                    ens = {"realizations": n, "seed": 1}
                    out.append(_EQ | {"effects": effects, "geometry": geometry, "grid": grid,
                                      "ensemble": ens})  # fmt: skip
        elif model == "janssen-sde":
            ens = {"realizations": 8, "seed": 1}
            for scheme in ("milstein", "euler"):
                grid = _SDE["grid"] | {"scheme": scheme, "precision": precision}
                out.append(_SDE | {"grid": grid, "ensemble": ens})
            ou = {k: v | {"correlation_length": 0.2} for k, v in _SDE["effects"].items()}
            grid = _SDE["grid"] | {"precision": precision}
            out.append(_SDE | {"effects": ou, "grid": grid, "ensemble": ens})
        elif model == "qmodel" and precision == "float64":
            out.append(_Q | {"ensemble": {"realizations": 8, "seed": 1}})
    return [v | {"name": f"warm_{i}"} for i, v in enumerate(out)]


def compiling_models() -> list[str]:
    """The models whose runs compile kernels (a closed-form model compiles nothing)."""
    from .models.registry import SPECS

    return sorted(name for name, spec in SPECS.items() if spec.compile_seconds > 0)


def warm(model: str, every: bool = False) -> int:
    """Compile ``model``'s kernels into the cache by running its warm scenes; returns how
    many kernels were compiled (0: the cache held them all)."""
    import warnings

    from .runs import run_all
    from .scene import validate

    compiled = []
    with _on_compile(compiled.append), warnings.catch_warnings():
        warnings.simplefilter("ignore")  # a tiny scene's resolution notes are not the point
        for raw in _variants(model, every):
            run_all(validate(raw))
    return len(compiled)
