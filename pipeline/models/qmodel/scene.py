"""The scene of model ``qmodel``: the lattice, the distribution of q, the walls, the density
effect and the output (pipeline.qmodel.problem says what the model computes)."""

from __future__ import annotations

from collections.abc import Mapping
from typing import Any, Literal

from pydantic import Field, field_validator

from ...errors import SceneError
from ...schema import (
    Int,
    Num,
    SceneBase,
    Strict,
    Sweep,
    check_output_depths,
    number,
)
from ..spec import SweepAxis, effect_axis

MAX_WIDTH = 1_000_000


class Lattice(Strict):
    """L sites a layer, D layers, N neighbours below each site."""

    width: Int = Field(ge=2, le=MAX_WIDTH, description="sites in a layer, L (one bin width)")
    depth: Int = Field(ge=1, description="layers, D (depth D/L bin widths)")
    neighbours: Literal[2, 3] = Field(
        default=2, description="sites below a site: 2 (the staggered lattice) or 3"
    )


class Q(Strict):
    """How a site's weight is split among its neighbours below."""

    distribution: Literal["uniform", "dirichlet", "fixed"] = Field(
        default="uniform",
        description="uniform on the simplex (Dirichlet(1, ..., 1)), Dirichlet(alpha), or q = 1/N",
    )
    alpha: Num | None = Field(
        default=None, gt=0, description="the Dirichlet parameter (distribution: dirichlet)"
    )


class Walls(Strict):
    """Walls that carry a fraction of what a site would pass outside the bin."""

    transfer: Num = Field(ge=0, le=1, description="fraction carried by the wall (0: frictionless)")


class Weight(Strict):
    """A random own weight 1 + zeta u of every site, u uniform on [-1/2, 1/2]."""

    zeta: Num = Field(ge=0, lt=2, description="relative spread of a site's own weight (< 2)")

    @property
    def strength(self) -> float:
        """The spread (zero: the effect draws nothing)."""
        return self.zeta


class QEffects(Strict):
    """The random effects a q-model scene may list besides q itself."""

    density: Weight | None = None


class QOutput(Strict):
    fields: tuple[Literal["w", "wall_load"], ...] = ("w",)
    x: Literal["all"] | tuple[Num, ...] = "all"
    y_every: Int = Field(default=1, ge=1, description="keep every k-th layer (the bottom one)")
    y: tuple[Num, ...] | None = Field(default=None, description="keep the layers at these depths")
    reduce: Literal["none", "moments"] = Field(
        default="none", description="moments: keep only mean and std over realizations"
    )


class QSweep(Sweep):
    """Axes of a q-model sweep."""

    zeta: tuple[Num, ...] | None = None
    alpha: tuple[Num, ...] | None = None
    transfer: tuple[Num, ...] | None = None


class QScene(SceneBase):
    """The q-model of Coppersmith et al. (1996) on a lattice of L sites and D layers."""

    model: Literal["qmodel"]
    lattice: Lattice
    q: Q = Q()
    wall: Literal["periodic"] | Walls = "periodic"
    effects: QEffects = QEffects()
    output: QOutput = QOutput()
    sweep: QSweep | None = None
    # any material is refused by check() with its reason, not by the Material schema (a
    # partial one would be told of a missing angle the q-model never takes)
    material: Any = None

    @field_validator("wall", mode="before")
    @classmethod
    def _wall(cls, v: Any) -> Any:
        # checked here, so that a bad value gets one message rather than one per union member
        if v == "periodic" or isinstance(v, Walls):
            return v
        if isinstance(v, Mapping) and set(v) == {"transfer"}:
            try:
                t = number(v["transfer"])
            except ValueError as exc:
                raise ValueError(f"transfer: {exc}") from None
            if not 0 <= t <= 1:
                raise ValueError(
                    f"transfer = {t!r}: must lie in [0, 1] (the fraction of what would leave "
                    "the bin that the wall carries)"
                )
            return v
        raise ValueError("must be 'periodic' or {transfer: f} with f in [0, 1]")

    def random_parts(self) -> list[str]:
        """q itself unless it is fixed, and the listed effects."""
        own = [] if self.q.distribution == "fixed" else ["q"]
        return own + super().random_parts()

    @property
    def periodic(self) -> bool:
        return self.wall == "periodic"

    @property
    def depth(self) -> float:
        """The bin's depth in bin widths, D / L."""
        return self.lattice.depth / self.lattice.width


def check(scene: QScene) -> None:
    """alpha exactly for the Dirichlet distribution; a wall load only where there are walls;
    kept positions inside the bin."""
    q = scene.q
    if q.distribution == "dirichlet" and q.alpha is None:
        raise SceneError("q.alpha: give the Dirichlet parameter (q.distribution = 'dirichlet')")
    if q.distribution != "dirichlet" and q.alpha is not None:
        raise SceneError(
            f"q.alpha = {q.alpha!r}: only the Dirichlet distribution has one "
            f"(q.distribution = {q.distribution!r})"
        )
    if scene.periodic and "wall_load" in scene.output.fields:
        raise SceneError(
            "output.fields: 'wall_load' is what the walls carry, and wall = 'periodic' has "
            "none (drop it, or give wall: {transfer: f})"
        )
    if scene.material is not None:
        raise SceneError(
            "material: the q-model has no friction angles (its walls carry wall.transfer)"
        )
    out_x = scene.output.x
    if not isinstance(out_x, str) and any(not -0.5 <= v <= 0.5 for v in out_x):
        raise SceneError(f"output.x = {list(out_x)!r}: positions must lie in [-0.5, 0.5]")
    check_output_depths(scene, scene.depth, "lattice.depth / lattice.width")


def _set_q(key: str):
    def apply(raw: dict, value) -> None:
        raw.setdefault("q", {})[key] = value

    return apply


def _set_transfer(raw: dict, value) -> None:
    if raw.get("wall", "periodic") == "periodic":
        raise SceneError("sweep.transfer: the scene's wall is periodic (give wall: {transfer: f})")
    raw["wall"] = {"transfer": value}


SWEEP = {
    "zeta": effect_axis("zeta"),
    "alpha": SweepAxis(_set_q("alpha"), lambda s: s.q.alpha),
    "transfer": SweepAxis(_set_transfer, lambda s: s.wall.transfer),
}
DERIVED = ("zeta_",)
FIELDS = ("w", "wall_load")
