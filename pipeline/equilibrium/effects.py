"""The random effects of the equilibrium problem, as one table.

Each row says what the rest of the package needs to know of an effect: its scene key, the
symbol of its spread and correlation lengths in the problem (``zeta_<symbol>``,
``ell_<symbol>``), where it acts, along which axes its correlated field is correlated, its
random streams, and the output field that shows it. The scene's ``effects`` schema, the
problem's keyword arguments, :func:`pipeline.equilibrium.solver.correlation`, the labelling of
a result and the products read this table; a new effect is one row here plus the lines of
physics that use its values (the kernels, the reference solver and :class:`.BinProblem`).

An effect multiplies a nominal value by ``1 + zeta u``: u uniform on [-1/2, 1/2] at every
node of every level (the paper's noise), or u = Phi(g) - 1/2 of a Gaussian field g with
correlation ``exp(-|dx|/ell_x - |dy|/ell_y)`` (:mod:`.fields`).

Pure data: nothing here imports numpy, numba or a kernel.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Literal


@dataclass(frozen=True)
class Effect:
    """One random effect of the equilibrium problem.

    Attributes
    ----------
    name : str
        Its key under the scene's ``effects``.
    symbol : str
        The randomized quantity's symbol (``phi``: the problem's ``zeta_phi``, ``ell_phi``).
    label : str
        Its name in a result's coordinates (``zeta_internal``, ``ell_internal_x``).
    acts : {'cells', 'walls'}
        Where its values are drawn: at every node and cell centre, or at the two walls.
    axes : {'xy', 'y'}
        The axes its correlated field is correlated along (a wall field: down the wall).
    nominal : str or None
        The material angle it randomizes (``phi`` or ``delta``; kept below 90 degrees and
        above 0), or None for the weight rho g (kept positive).
    stream : int
        Philox stream of its node-wise noise (:mod:`pipeline.streams`).
    field_stream : int
        Philox stream of the normals of its correlated field.
    output : str
        The output field that shows the realization's values.
    units : str
        Units of that field (angles in degrees).
    long_name : str
        Long name of that field.
    """

    name: str
    symbol: str
    label: str
    acts: Literal["cells", "walls"]
    axes: Literal["xy", "y"]
    nominal: str | None
    stream: int
    field_stream: int
    output: str
    units: str
    long_name: str

    @property
    def angle(self) -> bool:
        """Whether its values are angles (computed in radians, written in degrees)."""
        return self.nominal is not None


EFFECTS: tuple[Effect, ...] = (
    Effect(
        "internal_friction",
        "phi",
        "internal",
        "cells",
        "xy",
        "phi",
        stream=2,
        field_stream=5,
        output="phi_field",
        units="degree",
        long_name="internal friction angle phi(x, y) of the realization",
    ),
    Effect(
        "wall_friction",
        "delta",
        "wall",
        "walls",
        "y",
        "delta",
        stream=3,
        field_stream=6,
        output="delta_field",
        units="degree",
        long_name="wall friction angle delta(y) of the realization at each wall",
    ),
    Effect(
        "density",
        "rho",
        "density",
        "cells",
        "xy",
        None,
        stream=4,
        field_stream=7,
        output="rho_field",
        units="1",
        long_name="density factor rho(x, y)/rho of the realization",
    ),
)

BY_NAME = {e.name: e for e in EFFECTS}
BY_SYMBOL = {e.symbol: e for e in EFFECTS}
CELLS = tuple(e for e in EFFECTS if e.acts == "cells")
WALLS = tuple(e for e in EFFECTS if e.acts == "walls")
OUTPUTS = tuple(e.output for e in EFFECTS)

# the streams the kernels name (compile-time constants there)
STREAM_INTERNAL_FRICTION = BY_NAME["internal_friction"].stream
STREAM_WALL_FRICTION = BY_NAME["wall_friction"].stream
STREAM_DENSITY = BY_NAME["density"].stream
STREAM_INTERNAL_FRICTION_FIELD = BY_NAME["internal_friction"].field_stream
STREAM_WALL_FRICTION_FIELD = BY_NAME["wall_friction"].field_stream
STREAM_DENSITY_FIELD = BY_NAME["density"].field_stream
