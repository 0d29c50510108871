"""Scenes: what to simulate, parsed and validated before any work starts.

A scene is a YAML mapping (see ``params/scenes/``). :func:`load_scene` reads it with a
safe loader, applies ``--set`` overrides, and validates it into a frozen, typed
:class:`Scene`. Every problem is reported as one line naming the key, the value and what
is allowed (:class:`SceneError`); nothing is run before validation has passed.

Only the effects a scene lists are simulated: the ``effects`` mapping is the whole of the
randomness a run draws.
"""

from __future__ import annotations

import difflib
import math
import os
import re
import stat
import warnings
from collections.abc import Iterable, Mapping
from functools import cached_property
from pathlib import Path
from typing import Annotated, Any, Literal

import yaml
from pydantic import (
    BaseModel,
    BeforeValidator,
    ConfigDict,
    Field,
    ValidationError,
    field_validator,
    model_validator,
)

from . import sweeps
from .chunking import scene_chunk
from .errors import InadmissibleSceneError, SceneError

MODELS = ("janssen", "janssen-sde", "equilibrium")
SWEEP_AXES = ("phi", "delta", "zeta", "eps", "ell")


# Limits on untrusted scene files (a scene is a few hundred bytes to a few kB)
MAX_SCENE_BYTES = 64 * 1024
MAX_SCENE_NODES = 10_000  # values after alias expansion
MAX_STRING = 4096  # characters of any one string (a description is a paragraph)


def _number(v: Any) -> float:
    """A real number as YAML gives it: int or float, finite; never a bool or a string."""
    if isinstance(v, bool) or not isinstance(v, int | float):
        raise ValueError(f"must be a number, got {type(v).__name__}")
    try:
        x = float(v)
    except OverflowError:
        raise ValueError("must be a finite number") from None
    if not math.isfinite(x):
        raise ValueError("must be a finite number")
    return x


def _integer(v: Any) -> int:
    """A whole number: an int, or a float with no fractional part (YAML's 1e6)."""
    if isinstance(v, bool) or not isinstance(v, int | float):
        raise ValueError(f"must be a whole number, got {type(v).__name__}")
    if isinstance(v, float):
        if not (math.isfinite(v) and v.is_integer()):
            raise ValueError("must be a whole number")
        return int(v)
    return v


Num = Annotated[float, BeforeValidator(_number)]
Int = Annotated[int, BeforeValidator(_integer)]


class _Strict(BaseModel):
    model_config = ConfigDict(extra="forbid", frozen=True)


# --- parts shared by every model ------------------------------------------------------------


class Material(_Strict):
    """Nominal friction angles in degrees and the stress state."""

    phi: Num = Field(gt=0, lt=90, description="internal friction angle phi [deg]")
    delta: Num = Field(ge=0, lt=90, description="wall friction angle delta [deg]")
    state: Literal["passive", "active"] = "passive"


class Bin(_Strict):
    """Dimensions that turn the non-dimensional result into SI units."""

    width_m: Num = Field(gt=0, description="bin width D [m]")
    density_kg_m3: Num = Field(gt=0, description="bulk density rho [kg m-3]")
    g_m_s2: Num = Field(default=9.81, gt=0, description="gravity g [m s-2]")

    @model_validator(mode="after")
    def _finite_scale(self) -> Bin:
        if not math.isfinite(self.stress_scale_pa):
            raise ValueError(
                f"rho g D = {self.density_kg_m3:g} x {self.g_m_s2:g} x {self.width_m:g} "
                "overflows; give physical sizes"
            )
        return self

    @property
    def stress_scale_pa(self) -> float:
        """rho g D [Pa]: the unit of every non-dimensional stress."""
        return self.density_kg_m3 * self.g_m_s2 * self.width_m


def _chunk(v: Any) -> int | str:
    if isinstance(v, str) and v == "auto":
        return v
    try:
        n = _integer(v)
    except ValueError:
        n = 0
    if n < 1:
        raise ValueError("must be a whole number >= 1 or 'auto'")
    return n


class Ensemble(_Strict):
    realizations: Int = Field(default=1, ge=1)
    chunk: Annotated[int | Literal["auto"], BeforeValidator(_chunk)] = Field(
        default="auto",
        description="realizations a task runs; auto: sized from the problem (pipeline.chunking)",
    )
    seed: Int = Field(default=1, ge=0, lt=2**64)


Length = Annotated[float, BeforeValidator(_number), Field(gt=0)]


def _positive_length(v: Any, axis: str = "") -> float:
    where = f"{axis}: " if axis else ""
    try:
        x = _number(v)
    except ValueError as exc:
        raise ValueError(f"{where}{exc} (a length in D)") from None
    if not x > 0:
        raise ValueError(f"{where}must be a length > 0 [D], got {x!r}")
    return x


class Ell(_Strict):
    """An anisotropic correlation length [D]: across (x) and down (y) the bin."""

    x: Length
    y: Length


class Zeta(_Strict):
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
        # checked here, so that a bad value gets one message rather than one per union member
        if v is None:
            return v
        if isinstance(v, Mapping):
            if set(v) != {"x", "y"}:
                raise ValueError(f"give one length or {{x: ..., y: ...}}, got keys {sorted(v)}")
            return {k: _positive_length(v[k], k) for k in ("x", "y")}
        return _positive_length(v)

    @property
    def ell(self) -> tuple[float, float] | None:
        """(ell_x, ell_y) [D], or None for the node-wise noise."""
        c = self.correlation_length
        if c is None:
            return None
        return (c.x, c.y) if isinstance(c, Ell) else (c, c)


class Eps(_Strict):
    eps: Num = Field(ge=0, description="noise intensity epsilon of the Janssen SDE")
    correlation_length: Num | None = Field(
        default=None,
        gt=0,
        description="ell [D] of Ornstein-Uhlenbeck noise (pipeline.sde_ou); absent: white "
        "noise, the paper's Ito SDE",
    )


# --- model-specific parts -------------------------------------------------------------------


class SdeEffects(_Strict):
    """Noise terms of the stochastic Janssen equation (paper eqs. randomjansen, randomdensity)."""

    friction_noise: Eps | None = None
    density_noise: Eps | None = None

    @property
    def eps_friction(self) -> float:
        """epsilon of the friction noise (0 when not listed)."""
        return self.friction_noise.eps if self.friction_noise else 0.0

    @property
    def eps_density(self) -> float:
        """epsilon of the density noise (0 when not listed)."""
        return self.density_noise.eps if self.density_noise else 0.0

    @property
    def correlated(self) -> bool:
        """Whether a listed noise term has a correlation length (Ornstein-Uhlenbeck noise);
        then every listed term must have one (white and coloured noise are not mixed)."""
        return any(
            e is not None and e.correlation_length
            for e in (self.friction_noise, self.density_noise)
        )

    @property
    def ell_friction(self) -> float:
        return (self.friction_noise.correlation_length or 0.0) if self.friction_noise else 0.0

    @property
    def ell_density(self) -> float:
        return (self.density_noise.correlation_length or 0.0) if self.density_noise else 0.0


class EquilibriumEffects(_Strict):
    """Random fields of the equilibrium problem, drawn per node per level."""

    internal_friction: Zeta | None = None
    wall_friction: Zeta | None = None
    density: Zeta | None = None

    @property
    def zeta_phi(self) -> float:
        """Relative spread of the internal friction angle (0 when not listed)."""
        return self.internal_friction.zeta if self.internal_friction else 0.0

    @property
    def zeta_delta(self) -> float:
        """Relative spread of the wall friction angle (0 when not listed)."""
        return self.wall_friction.zeta if self.wall_friction else 0.0

    @property
    def zeta_rho(self) -> float:
        """Relative spread of the density (0 when not listed)."""
        return self.density.zeta if self.density else 0.0

    @property
    def ell_phi(self) -> tuple[float, float] | None:
        """(ell_x, ell_y) of the internal friction field; None: node-wise or not random."""
        return self.internal_friction.ell if self.internal_friction else None

    @property
    def ell_delta(self) -> float | None:
        """ell_y of the wall friction along each wall (its x is not used)."""
        ell = self.wall_friction.ell if self.wall_friction else None
        return ell[1] if ell else None

    @property
    def ell_rho(self) -> tuple[float, float] | None:
        return self.density.ell if self.density else None


Precision = Literal["float64", "float32"]
PRECISION_HELP = (
    "compute precision of the kernel (float32: state, fluxes and random numbers in single "
    "precision; not the stored dtype, which is binstress run --float32)"
)


class SdeGrid(_Strict):
    depth: Num = Field(default=10.0, gt=0, description="bin depth H [D]")
    dy: Num = Field(default=0.01, gt=0, description="depth step [D]")
    scheme: Literal["euler", "milstein"] = "milstein"


class SdeSimulationGrid(SdeGrid):
    precision: Precision = Field(default="float64", description=PRECISION_HELP)


class EquilibriumGrid(_Strict):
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


class SdeOutput(_Strict):
    fields: tuple[Literal["sigma_bar"], ...] = ("sigma_bar",)
    y_every: Int = Field(default=1, ge=1, description="keep every k-th depth level")
    y: tuple[Num, ...] | None = Field(default=None, description="keep only these depths")
    reduce: Literal["none", "moments"] = Field(
        default="none", description="moments: keep only mean and std over realizations"
    )


class EquilibriumOutput(_Strict):
    fields: tuple[
        Literal["sigma_xx", "sigma_xy", "sigma_yy", "phi_field", "delta_field", "rho_field"], ...
    ] = ("sigma_yy",)
    x: Literal["all"] | tuple[Num, ...] = "all"
    y_every: Int = Field(default=1, ge=1)
    y: tuple[Num, ...] | None = None
    reduce: Literal["none", "moments"] = Field(
        default="none", description="moments: keep only mean and std over realizations"
    )


class Sweep(_Strict):
    phi: tuple[Num, ...] | None = None
    delta: tuple[Num, ...] | None = None
    zeta: tuple[Num, ...] | None = None
    eps: tuple[Num, ...] | None = None
    ell: tuple[Length, ...] | None = Field(
        default=None, description="correlation_length of every listed effect"
    )


class _SceneBase(_Strict):
    name: str = Field(pattern=r"^[A-Za-z0-9][A-Za-z0-9_.-]*$", max_length=100)
    model: str
    material: Material
    bin: Bin | None = None
    ensemble: Ensemble = Ensemble()
    sweep: Sweep | None = None
    description: str = Field(default="", max_length=MAX_STRING)

    def yaml(self) -> str:
        """The scene as canonical YAML text (what a result file records)."""
        return self._yaml_text

    @cached_property
    def _yaml_text(self) -> str:
        # made once per scene (it is frozen): every block's provenance records it, and
        # serializing it cost 3 ms a block (docs/performance.md, the run path)
        return yaml.safe_dump(self.model_dump(mode="json", exclude_none=True), sort_keys=False)


class JanssenScene(_SceneBase):
    """Closed forms only: the Janssen mean and the exact moments of the stochastic forms."""

    model: Literal["janssen"]
    effects: SdeEffects = SdeEffects()
    grid: SdeGrid = SdeGrid()


class SdeScene(_SceneBase):
    """Monte Carlo ensembles of the stochastic Janssen equation."""

    model: Literal["janssen-sde"]
    effects: SdeEffects = SdeEffects()
    grid: SdeSimulationGrid = SdeSimulationGrid()
    output: SdeOutput = SdeOutput()


class EquilibriumScene(_SceneBase):
    """The full Mohr-Coulomb equilibrium problem (solver issue)."""

    model: Literal["equilibrium"]
    effects: EquilibriumEffects = EquilibriumEffects()
    grid: EquilibriumGrid = EquilibriumGrid()
    wall: Literal["coulomb", "paper", "periodic"] = "coulomb"
    coupling: Literal["coefficient", "conservative"] = "coefficient"
    surcharge: Num = Field(default=0.0, ge=0, description="uniform sigma_yy at y = 0")
    output: EquilibriumOutput = EquilibriumOutput()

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
            "zeta_phi": e.zeta_phi,
            "zeta_delta": e.zeta_delta,
            "zeta_rho": e.zeta_rho,
            "surcharge": self.surcharge,
            "cap_speed": g.cap_speed,
            "ell_phi": e.ell_phi,
            "ell_delta": e.ell_delta,
            "ell_rho": e.ell_rho,
            "precision": g.precision,
        }


Scene = JanssenScene | SdeScene | EquilibriumScene
_BY_MODEL: dict[str, type[BaseModel]] = {
    "janssen": JanssenScene,
    "janssen-sde": SdeScene,
    "equilibrium": EquilibriumScene,
}


# --- errors as one line ---------------------------------------------------------------------


def _fields_at(cls: type[BaseModel], loc: tuple) -> list[str]:
    """Valid keys of the mapping at ``loc`` inside ``cls`` (for 'did you mean')."""
    for part in loc:
        field = cls.model_fields.get(str(part))
        if field is None:
            return []
        ann = field.annotation
        nxt = None
        for cand in (*getattr(ann, "__args__", ()), ann):
            if isinstance(cand, type) and issubclass(cand, BaseModel):
                nxt = cand
                break
        if nxt is None:
            return []
        cls = nxt
    return list(cls.model_fields)


def _given(raw: Any, loc: tuple) -> Any:
    """The value the user wrote at ``loc`` (pydantic reports the converted one)."""
    for part in loc:
        try:
            raw = raw[part]
        except (KeyError, IndexError, TypeError):
            return None
    return raw


def _one_line(cls: type[BaseModel], err: dict, raw: Any = None) -> str:
    loc = tuple(p for p in err["loc"] if not isinstance(p, int) or err["type"] != "extra_forbidden")
    key = ".".join(str(p) for p in err["loc"])
    value = err.get("input")
    given = _given(raw, tuple(err["loc"]))
    if given is not None and not isinstance(given, Mapping | list):
        value = given
    if err["type"] == "extra_forbidden":
        parent, bad = loc[:-1], str(loc[-1])
        valid = _fields_at(cls, parent)
        if parent == ("effects",):
            other = [m for m, c in _BY_MODEL.items() if bad in _fields_at(c, ("effects",))]
            model = cls.model_fields["model"].annotation.__args__[0]
            where = f" (it belongs to model {other[0]!r})" if other else ""
            return (
                f"effects.{bad}: not an effect of model {model!r}{where}; "
                f"allowed: {', '.join(valid)}"
            )
        hint = difflib.get_close_matches(bad, valid, n=1)
        did = f"; did you mean {hint[0]!r}?" if hint else ""
        return f"{key}: unknown key{did} (valid keys: {', '.join(valid)})"
    msg = err["msg"]
    if msg.startswith("Value error, "):
        msg = msg[len("Value error, ") :]
    shown = "" if isinstance(value, Mapping) else f" = {value!r}"
    return f"{key}{shown}: {msg}"


# --- cross-field rules the field types cannot say -------------------------------------------


def _check_consistency(scene: Scene) -> None:
    m = scene.material
    if isinstance(scene, EquilibriumScene):
        for eff, nominal, label in (
            (scene.effects.internal_friction, m.phi, "phi"),
            (scene.effects.wall_friction, m.delta, "delta"),
        ):
            if eff is None:
                continue
            which = "internal" if label == "phi" else "wall"
            if nominal * (1 + eff.zeta / 2) >= 90:
                raise SceneError(
                    f"effects.{which}_friction.zeta = {eff.zeta!r}: {label}*(1 + zeta/2) = "
                    f"{nominal * (1 + eff.zeta / 2):.4g} must stay below 90 degrees "
                    f"(zeta < {2 * (90 / nominal - 1):.4g})"
                )
            if eff.zeta >= 2 and (label == "phi" or nominal > 0):
                raise SceneError(
                    f"effects.{which}_friction.zeta = {eff.zeta!r}: {label}*(1 - zeta/2) must "
                    "stay positive (zeta < 2)"
                )
        if scene.effects.density is not None and scene.effects.density.zeta >= 2:
            raise SceneError(
                f"effects.density.zeta = {scene.effects.density.zeta!r}: the weight "
                "rho g (1 + zeta*xi) must stay positive (zeta < 2)"
            )
        if scene.wall == "periodic" and "delta_field" in scene.output.fields:
            raise SceneError(
                "output.fields: 'delta_field' is the wall friction at the walls, and "
                "wall = 'periodic' has none (drop it, or give wall: coulomb or paper)"
            )
        if out_x := scene.output.x:
            if not isinstance(out_x, str) and any(not -0.5 <= v <= 0.5 for v in out_x):
                raise SceneError(f"output.x = {list(out_x)!r}: positions must lie in [-0.5, 0.5]")
        # the admissibility bounds are plain numpy functions: no kernel is imported here
        from .equilibrium.problem import build_problem

        try:
            build_problem(**scene.problem_kwargs())
        except InadmissibleSceneError as exc:
            raise SceneError(str(exc)) from None
    else:
        g = scene.grid
        e = scene.effects
        if e.correlated:
            for name, eff in (
                ("friction_noise", e.friction_noise),
                ("density_noise", e.density_noise),
            ):
                if eff is not None and eff.eps > 0 and eff.correlation_length is None:
                    raise SceneError(
                        f"effects.{name}: give correlation_length too (the other noise term has "
                        "one; white and correlated noise are not mixed in one scene)"
                    )
        if isinstance(scene, JanssenScene):
            _check_closed_forms_finite(scene)
        n = g.depth / g.dy
        if abs(n - round(n)) > 1e-9 * max(1.0, n) or round(n) < 1:
            raise SceneError(
                f"grid.dy = {g.dy!r}: must divide grid.depth = {g.depth!r} into a whole "
                f"number of steps (depth/dy = {n:.6g})"
            )
    out = getattr(scene, "output", None)
    if out is not None and out.y is not None:
        bad = [v for v in out.y if not 0 <= v <= scene.grid.depth]
        if bad:
            raise SceneError(
                f"output.y = {list(out.y)!r}: depths must lie in [0, grid.depth = "
                f"{scene.grid.depth!r}]"
            )
    if scene.sweep is not None:
        for axis in SWEEP_AXES:
            values = getattr(scene.sweep, axis)
            if values is not None and len(values) == 0:
                raise SceneError(f"sweep.{axis} = []: give at least one value")
        if scene.sweep.zeta is not None and not isinstance(scene, EquilibriumScene):
            raise SceneError(f"sweep.zeta: model {scene.model!r} has no zeta (sweep eps instead)")
        if scene.sweep.eps is not None and isinstance(scene, EquilibriumScene):
            raise SceneError("sweep.eps: model 'equilibrium' has no eps (sweep zeta instead)")


def _check_closed_forms_finite(scene: JanssenScene) -> None:
    """The exact std grows like exp((eps^2 - 2 alpha) y / 2) once eps^2 > 2 alpha: refuse a
    depth at which it leaves the floating-point range, naming the bound."""
    import numpy as np

    from .janssen import alpha, moments

    m, e, depth = scene.material, scene.effects, scene.grid.depth
    a = alpha(m.phi, m.delta, m.state)
    try:
        with np.errstate(all="ignore"), warnings.catch_warnings():
            warnings.simplefilter("ignore")
            if e.correlated:
                from .janssen import correlated_moments

                mean, std = correlated_moments(
                    np.array([depth]), a, e.eps_friction, e.ell_friction or 1.0,
                    e.eps_density, e.ell_density or 1.0, n=16,
                )  # fmt: skip
            else:
                mean, std = moments(np.array([depth]), a, e.eps_friction, e.eps_density)
        if np.all(np.isfinite(mean)) and np.all(np.isfinite(std)):
            return
    except (OverflowError, FloatingPointError):
        pass
    rate = e.eps_friction * e.eps_friction - 2 * a
    limit = f"; keep (eps^2 - 2 alpha) depth below about 1400 (here {rate * depth:.4g})"
    raise SceneError(
        f"effects.friction_noise.eps = {e.eps_friction!r}: the exact std at grid.depth = "
        f"{depth!r} exceeds the floating-point range (it grows like "
        f"exp((eps^2 - 2 alpha) y / 2), 2 alpha = {2 * a:.4g}){limit if rate > 0 else ''}"
    )


# --- public API -----------------------------------------------------------------------------


def validate(raw: Mapping[str, Any]) -> Scene:
    """Validate a scene mapping into a frozen :data:`Scene`.

    Raises
    ------
    SceneError
        With one line naming the first offending key, its value and what is allowed.
    """
    if not isinstance(raw, Mapping):
        raise SceneError(f"scene: must be a mapping of keys, got {type(raw).__name__}")
    if "silo" in raw or "bulk" in raw:
        raise SceneError(
            "scene: has silo/bulk sections, a design-load scene: run it with binstress loads"
        )
    model = raw.get("model")
    if model not in _BY_MODEL:
        hint = difflib.get_close_matches(str(model), MODELS, n=1)
        did = f"; did you mean {hint[0]!r}?" if hint else ""
        raise SceneError(f"model = {model!r}: must be one of {', '.join(MODELS)}{did}")
    scene = validate_model(_BY_MODEL[model], raw)
    _check_consistency(scene)
    if scene.ensemble.chunk == "auto" and scene.sweep is None:
        # resolved here, so that the scene a result records says what ran; a sweep's
        # points resolve their own (their costs differ)
        ensemble = scene.ensemble.model_copy(update={"chunk": scene_chunk(scene)})
        scene = scene.model_copy(update={"ensemble": ensemble})
    return scene


def validate_model(cls: type[BaseModel], raw: Mapping[str, Any]) -> Any:
    """``cls.model_validate(raw)``, its first error as one :class:`SceneError` line."""
    try:
        return cls.model_validate(dict(raw))
    except ValidationError as exc:
        errors = exc.errors()
        # an unknown key first: 'materail' is the cause of 'material: Field required'
        errors.sort(key=lambda e: e["type"] != "extra_forbidden")
        raise SceneError(_one_line(cls, errors[0], raw)) from None


class _Loader(yaml.SafeLoader):
    """The safe loader, stricter: duplicate keys are refused, and floats are read as YAML 1.2
    reads them (``1e6`` is a number, not the string PyYAML's YAML 1.1 makes of it)."""


_Loader.add_implicit_resolver(
    "tag:yaml.org,2002:float",
    re.compile(r"^[-+]?(?:[0-9][0-9_]*)(?:\.[0-9_]*)?[eE][-+]?[0-9]+$"),
    list("-+0123456789"),
)


def _mapping_without_duplicates(loader: _Loader, node: yaml.MappingNode) -> dict:
    loader.flatten_mapping(node)
    seen = set()
    for key_node, _ in node.value:
        key = loader.construct_object(key_node, deep=False)
        try:
            duplicate = key in seen
        except TypeError:  # an unhashable key: the constructor below says so
            break
        if duplicate:
            raise SceneError(
                f"{key}: duplicate key (line {key_node.start_mark.line + 1}); give each key once"
            )
        seen.add(key)
    return loader.construct_mapping(node, deep=True)


_Loader.add_constructor(yaml.resolver.BaseResolver.DEFAULT_MAPPING_TAG, _mapping_without_duplicates)


def _yaml_error(exc: yaml.YAMLError) -> str:
    """One line from a YAML error: the problem and where."""
    problem = getattr(exc, "problem", None) or str(exc).splitlines()[0]
    mark = getattr(exc, "problem_mark", None)
    where = f" (line {mark.line + 1}, column {mark.column + 1})" if mark is not None else ""
    return f"{problem}{where}"


def _check_size(obj: Any, where: str = "scene") -> None:
    """Refuse a structure that expands (through aliases) beyond MAX_SCENE_NODES values, or
    holds a string longer than MAX_STRING: checked by a walk that stops at the limit, so an
    'alias bomb' costs nothing to refuse."""
    budget = [MAX_SCENE_NODES]

    def walk(x: Any, path: str) -> None:
        budget[0] -= 1
        if budget[0] < 0:
            raise SceneError(
                f"{where}: more than {MAX_SCENE_NODES} values after expanding its aliases; "
                "a scene is a few dozen"
            )
        if isinstance(x, str) and len(x) > MAX_STRING:
            raise SceneError(
                f"{path}: a string of {len(x)} characters; at most {MAX_STRING} are allowed"
            )
        if isinstance(x, Mapping):
            for k, v in x.items():
                walk(k, path)
                walk(v, f"{path}.{k}" if path != where else str(k))
        elif isinstance(x, list | tuple):
            for v in x:
                walk(v, path)

    walk(obj, where)


def parse_yaml(text: str, where: str = "scene") -> Any:
    """Parse untrusted YAML text: safe loader, no duplicate keys, bounded expansion."""
    try:
        data = yaml.load(text, Loader=_Loader)
    except yaml.YAMLError as exc:
        raise SceneError(f"{where}: not valid YAML: {_yaml_error(exc)}") from None
    except RecursionError:
        raise SceneError(f"{where}: nested too deeply") from None
    _check_size(data, where)
    return data


def parse_override(text: str) -> tuple[list[str], Any]:
    """Split ``a.b.c=value`` into its key path and a YAML-parsed (safe) value."""
    if "=" not in text:
        raise SceneError(f"--set {text!r}: expected KEY.PATH=VALUE")
    key, value = text.split("=", 1)
    parts = key.strip().split(".")
    if not all(re.fullmatch(r"[A-Za-z_][A-Za-z0-9_]*", p) for p in parts):
        raise SceneError(f"--set {text!r}: key must be dotted names like material.phi")
    return parts, parse_yaml(value, where=f"--set {key.strip()}")


def apply_overrides(raw: Mapping[str, Any], overrides: Iterable[str]) -> dict[str, Any]:
    """Return a copy of ``raw`` with each ``KEY.PATH=VALUE`` override applied."""
    _check_size(raw)
    out = _deep_copy(raw)
    for text in overrides:
        parts, value = parse_override(text)
        node = out
        for p in parts[:-1]:
            nxt = node.get(p)
            if nxt is None:
                nxt = node[p] = {}
            if not isinstance(nxt, dict):
                raise SceneError(f"--set {text!r}: {p!r} is not a mapping")
            node = nxt
        node[parts[-1]] = value
    return out


def _deep_copy(obj: Any) -> Any:
    if isinstance(obj, Mapping):
        return {k: _deep_copy(v) for k, v in obj.items()}
    if isinstance(obj, list):
        return [_deep_copy(v) for v in obj]
    return obj


def read_yaml(path: str | Path) -> dict[str, Any]:
    """Read a scene file: a regular file of at most MAX_SCENE_BYTES of UTF-8 text, parsed
    with the safe loader (no tags, no object construction, no duplicate keys)."""
    path = Path(path)
    name = str(path)
    try:
        st = os.stat(path)
    except OSError as exc:
        raise SceneError(f"scene file {name!r}: cannot be read ({exc.strerror})") from None
    if not stat.S_ISREG(st.st_mode):
        raise SceneError(f"scene file {name!r}: not a regular file")
    if st.st_size > MAX_SCENE_BYTES:
        raise SceneError(
            f"scene file {name!r}: {st.st_size} bytes; a scene is at most {MAX_SCENE_BYTES}"
        )
    try:
        with open(path, "rb") as f:
            data = f.read(MAX_SCENE_BYTES + 1)
    except OSError as exc:
        raise SceneError(f"scene file {name!r}: cannot be read ({exc.strerror})") from None
    if len(data) > MAX_SCENE_BYTES:
        raise SceneError(f"scene file {name!r}: more than {MAX_SCENE_BYTES} bytes")
    if data.startswith((b"\xff\xfe", b"\xfe\xff")):
        raise SceneError(f"scene file {name!r}: UTF-16 text; save it as UTF-8")
    if b"\0" in data:
        raise SceneError(f"scene file {name!r}: binary data, not a YAML text file")
    try:
        text = data.decode("utf-8")
    except UnicodeDecodeError as exc:
        raise SceneError(
            f"scene file {name!r}: not UTF-8 text (byte {exc.start}); save it as UTF-8"
        ) from None
    raw = parse_yaml(text.removeprefix("\ufeff"), where=f"scene file {name!r}")
    if not isinstance(raw, dict):
        raise SceneError(f"scene file {name!r}: must hold a mapping of keys")
    return raw


def load_scene(path: str | Path, overrides: Iterable[str] = ()) -> Scene:
    """Read, override and validate a scene file."""
    return validate(apply_overrides(read_yaml(path), overrides))


def scene_yaml(scene: Scene) -> str:
    """The scene as canonical YAML text (what a result file records)."""
    return scene.yaml()


def random_effects(scene: Scene) -> list[str]:
    """Names of the listed effects whose strength is non-zero: the only randomness drawn."""
    return [
        name
        for name, eff in scene.effects
        if eff is not None and getattr(eff, "zeta", getattr(eff, "eps", 0.0)) > 0
    ]


def sweep_points(scene: Scene) -> list[Scene]:
    """Expand ``sweep`` into one validated scene per combination (the scene itself if none).

    ``phi`` and ``delta`` set the material; ``eps`` sets every listed SDE noise term and
    ``zeta`` every listed random effect of the equilibrium model. Points and their names come
    from :mod:`pipeline.sweeps`, as the workflow's do.
    """
    if scene.sweep is None:
        return [scene]
    axes = {a: getattr(scene.sweep, a) for a in SWEEP_AXES if getattr(scene.sweep, a)}
    base = scene.model_dump(mode="json", exclude_none=True)
    base.pop("sweep")
    points = []
    for point in sweeps.expand(axes):
        raw = _deep_copy(base)
        for axis, value in point.items():
            if axis in ("phi", "delta"):
                raw["material"][axis] = value
            else:
                effects = raw.get("effects", {})
                if not effects:
                    raise SceneError(f"sweep.{axis}: the scene lists no effect to apply it to")
                key = "correlation_length" if axis == "ell" else axis
                for eff in effects.values():
                    eff[key] = value
        raw["name"] = f"{scene.name}_{sweeps.label(point)}"
        points.append(validate(raw))
    return points
