"""The scene of model ``equilibrium``: its random effects, grid, walls and output, and the
rules that bound them (admissibility comes from :mod:`pipeline.equilibrium.problem`, plain
numpy: no kernel is imported to validate a scene)."""

from __future__ import annotations

from typing import Any, Literal

from pydantic import Field, create_model, field_validator

from ...equilibrium.effects import EFFECTS, OUTPUTS, WALLS, Effect
from ...errors import InadmissibleSceneError, SceneError
from ...schema import (
    PRECISION_HELP,
    Ell,
    Int,
    Length,
    Material,
    MaterialSweep,
    Num,
    Precision,
    SceneBase,
    Strict,
    check_output_depths,
    mapping_of_lengths,
)
from ..spec import SweepAxis, correlation_length_axis, effect_axis, material_axes


class Zeta(Strict):
    """A random effect of the equilibrium problem: a relative spread, node-wise or a field."""

    zeta: Num = Field(ge=0, description="relative spread: value*(1 + zeta*u), u~U[-1/2,1/2]")
    correlation_length: Length | Ell | None = Field(
        default=None,
        description="ell [D], one number or {x, y}: u = Phi(g) - 1/2 of a Gaussian field g with "
        "correlation exp(-|dx|/ell_x - |dy|/ell_y) (pipeline.equilibrium.fields); absent: a "
        "new value at every node of every level, the paper's noise",
    )

    @field_validator("correlation_length", mode="before")
    @classmethod
    def _length(cls, v: Any) -> Any:
        return mapping_of_lengths(v)

    @property
    def strength(self) -> float:
        """The spread (zero: the effect draws nothing)."""
        return self.zeta

    @property
    def ell(self) -> tuple[float, float] | None:
        """(ell_x, ell_y) [D], or None for the node-wise noise."""
        c = self.correlation_length
        if c is None:
            return None
        return (c.x, c.y) if isinstance(c, Ell) else (c, c)


class _Effects(Strict):
    """The random effects a scene lists (one optional field per row of
    :data:`pipeline.equilibrium.effects.EFFECTS`), and what the problem reads of them."""

    def spread(self, effect: Effect) -> float:
        """The relative spread zeta of an effect (0 when not listed)."""
        eff = getattr(self, effect.name)
        return eff.zeta if eff else 0.0

    def lengths(self, effect: Effect) -> tuple[float, float] | float | None:
        """The correlation lengths of an effect's field along its axes: (ell_x, ell_y), or
        ell_y for a wall effect; None for node-wise noise or an effect not listed."""
        eff = getattr(self, effect.name)
        ell = eff.ell if eff else None
        if ell is None:
            return None
        return ell if effect.axes == "xy" else ell[1]

    def problem_kwargs(self) -> dict[str, Any]:
        """``zeta_<symbol>`` and ``ell_<symbol>`` of every effect, for the problem."""
        out: dict[str, Any] = {}
        for e in EFFECTS:
            out[f"zeta_{e.symbol}"] = self.spread(e)
            out[f"ell_{e.symbol}"] = self.lengths(e)
        return out


EquilibriumEffects = create_model(
    "EquilibriumEffects",
    __base__=_Effects,
    __doc__="Random effects of the equilibrium problem, drawn per node per level or as fields.",
    **{e.name: (Zeta | None, None) for e in EFFECTS},
)


class EquilibriumGrid(Strict):
    dx: Num = Field(default=0.02, gt=0, le=0.5, description="node spacing across the bin [D]")
    depth: Num = Field(default=10.0, gt=0, description="bin depth H [D]")
    cfl: Num = Field(
        default=0.45, gt=0, le=0.5, description="|lambda| dy/dx of the fastest wall state (<= 1/2)"
    )
    dy: Num | None = Field(default=None, gt=0, description="fixed depth step [D], overrides cfl")
    scheme: Literal["nt", "lxf"] = "nt"
    limiter: Literal["minmod", "mc", "gminmod"] = "minmod"
    theta: Num = Field(default=1.5, ge=1, le=2, description="generalized minmod parameter")
    cap_speed: Num | None = Field(
        default=None, ge=1, description="return-map cap, in units of the wall-state speed"
    )
    precision: Precision = Field(default="float64", description=PRECISION_HELP)

    @field_validator("dx")
    @classmethod
    def _divides_width(cls, dx: float) -> float:
        n = round(1.0 / dx)
        if abs(n * dx - 1.0) > 1e-9:
            raise ValueError(f"must divide the bin width 1 exactly (1/dx = {1 / dx:.6g})")
        return dx


class SdeOutput(Strict):
    fields: tuple[Literal["sigma_bar"], ...] = ("sigma_bar",)
    y_every: Int = Field(default=1, ge=1, description="keep every k-th depth level")
    y: tuple[Num, ...] | None = Field(default=None, description="keep only these depths")
    reduce: Literal["none", "moments"] = Field(
        default="none", description="moments: keep only mean and std over realizations"
    )


STRESSES = ("sigma_xx", "sigma_xy", "sigma_yy")
HOOP = "sigma_tt"  # the hoop stress, of a round bin only
FIELDS = (*STRESSES, HOOP, *OUTPUTS)  # what a realization can keep: stresses, effects
GEOMETRIES = ("plane", "axisymmetric")


class EquilibriumOutput(Strict):
    fields: tuple[Literal[FIELDS], ...] = ("sigma_yy",)
    x: Literal["all"] | tuple[Num, ...] = "all"
    y_every: Int = Field(default=1, ge=1)
    y: tuple[Num, ...] | None = None
    reduce: Literal["none", "moments"] = Field(
        default="none", description="moments: keep only mean and std over realizations"
    )


class EquilibriumSweep(MaterialSweep):
    """Axes of an equilibrium sweep: phi, delta, the spread and the correlation length."""

    zeta: tuple[Num, ...] | None = None
    ell: tuple[Length, ...] | None = Field(
        default=None, description="correlation_length of every listed effect"
    )
    geometry: tuple[Literal[GEOMETRIES], ...] | None = Field(
        default=None, description="plane and round bins side by side"
    )


class EquilibriumScene(SceneBase):
    """The full Mohr-Coulomb equilibrium problem (solver issue)."""

    model: Literal["equilibrium"]
    material: Material
    effects: EquilibriumEffects = EquilibriumEffects()
    grid: EquilibriumGrid = EquilibriumGrid()
    wall: Literal["coulomb", "paper", "periodic"] = "coulomb"
    coupling: Literal["coefficient", "conservative"] = "coefficient"
    geometry: Literal[GEOMETRIES] = Field(
        default="plane",
        description="plane (a slot) or axisymmetric (a round bin of diameter 1: x is the "
        "signed radius, sigma_xx, sigma_xy, sigma_yy are s_rr, s_rz, s_zz, sigma_tt the hoop "
        "stress)",
    )
    surcharge: Num = Field(
        default=0.0,
        ge=0,
        le=1e6,
        description="uniform sigma_yy at y = 0 [rho g D]; at most 1e6 (a million bin widths "
        "of material on top: beyond it the squared stresses of the yield condition leave "
        "float32's range)",
    )
    output: EquilibriumOutput = EquilibriumOutput()
    sweep: EquilibriumSweep | None = None

    def problem_kwargs(self) -> dict[str, Any]:
        """Arguments of :func:`pipeline.equilibrium.problem.build_problem` for this scene."""
        g, m, e = self.grid, self.material, self.effects
        return {
            "phi_deg": m.phi,
            "delta_deg": m.delta,
            "wall": self.wall,
            "state": m.state,
            "dx": g.dx,
            "depth": g.depth,
            "cfl": g.cfl,
            "dy": g.dy,
            "scheme": g.scheme,
            "limiter": g.limiter,
            "theta": g.theta,
            "coupling": self.coupling,
            "surcharge": self.surcharge,
            "cap_speed": g.cap_speed,
            "precision": g.precision,
            "geometry": self.geometry,
            **e.problem_kwargs(),
        }


def check(scene: EquilibriumScene) -> None:
    """Spreads that keep the angles in (0, 90) and the weight positive, outputs that exist,
    and the admissibility of the wall state (the bounds of pipeline.equilibrium.problem)."""
    m = scene.material
    for effect in EFFECTS:
        eff = getattr(scene.effects, effect.name)
        if eff is None:
            continue
        key = f"effects.{effect.name}.zeta = {eff.zeta!r}"
        if effect.nominal is None:  # the weight rho g (1 + zeta*xi)
            if eff.zeta >= 2:
                raise SceneError(
                    f"{key}: the weight rho g (1 + zeta*xi) must stay positive (zeta < 2)"
                )
            continue
        label, nominal = effect.nominal, getattr(m, effect.nominal)
        if nominal * (1 + eff.zeta / 2) >= 90:
            raise SceneError(
                f"{key}: {label}*(1 + zeta/2) = {nominal * (1 + eff.zeta / 2):.4g} must stay "
                f"below 90 degrees (zeta < {2 * (90 / nominal - 1):.4g})"
            )
        if eff.zeta >= 2 and (label == "phi" or nominal > 0):
            raise SceneError(f"{key}: {label}*(1 - zeta/2) must stay positive (zeta < 2)")
    if scene.wall == "periodic":
        for effect in WALLS:
            if effect.output in scene.output.fields:
                raise SceneError(
                    f"output.fields: {effect.output!r} is the {effect.name.replace('_', ' ')} "
                    "at the walls, and wall = 'periodic' has none (drop it, or give wall: "
                    "coulomb or paper)"
                )
    if HOOP in scene.output.fields and scene.geometry != "axisymmetric":
        raise SceneError(
            f"output.fields: {HOOP!r} is the hoop stress of a round bin; give geometry: "
            "axisymmetric, or drop it"
        )
    if out_x := scene.output.x:
        if not isinstance(out_x, str) and any(not -0.5 <= v <= 0.5 for v in out_x):
            raise SceneError(f"output.x = {list(out_x)!r}: positions must lie in [-0.5, 0.5]")
    # the admissibility bounds are plain numpy functions: no kernel is imported here
    from ...equilibrium.problem import build_problem

    try:
        build_problem(**scene.problem_kwargs())
    except InadmissibleSceneError as exc:
        raise SceneError(str(exc)) from None
    check_output_depths(scene, scene.grid.depth)


def _set_geometry(raw: dict, value: str) -> None:
    raw["geometry"] = value


SWEEP = {
    **material_axes(),
    "zeta": effect_axis("zeta"),
    "ell": correlation_length_axis(),
    "geometry": SweepAxis(
        _set_geometry, lambda s: s.geometry, {"long_name": "bin geometry (plane slot, round)"}
    ),
}
# coordinates that follow from the swept parameters
DERIVED = ("alpha", "zeta_", "ell_")
