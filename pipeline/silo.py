"""Engineering scenes: a silo and its bulk solid in the units of the design code (EN 1991-4).

A scene with ``silo`` and ``bulk`` sections is a design-load scene, run by ``binstress loads``:

    name: wheat
    model: janssen            # or janssen-sde for the stochastic loads
    silo: {shape: circular, diameter_m: 6, height_m: 24}
    bulk: {unit_weight_kN_m3: 9.0, K_m: 0.54, a_K: 1.11, mu_m: 0.38, a_mu: 1.16,
           phi_im: 30, a_phi: 1.12, C_op: 0.5}
    grid: {dz_m: 0.1}
    effects: {wall_friction_noise: {cov: 0.1, correlation_length_m: 0.5}}   # janssen-sde

Units are in the key names. ``material`` may be left out: phi = phi_im, delta = atan(mu_m).
The silo may also say its action class (1, 2, 3), wall thickness, outlet eccentricity e_o,
and its bottom: ``bottom: flat`` or a ``hopper: {height_m, outlet_diameter_m}`` (conical in
a circular silo, a wedge in a plane one; C_b, mu_m and a_mu of the hopper wall optional).
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from typing import Any, Literal, Self

from pydantic import Field, model_validator

from .errors import SceneError
from .eurocode.classify import RETAINING as SQUAT
from .eurocode.classify import slenderness as _slenderness
from .scene import validate_model
from .schema import Ensemble, Material, Num, Strict


class Hopper(Strict):
    """A hopper below the vertical wall: conical (circular silo) or a wedge (plane silo)."""

    height_m: Num = Field(gt=0, description="vertical height, transition to outlet [m]")
    outlet_diameter_m: Num = Field(ge=0, description="outlet diameter (a slot: width) [m]")
    C_b: Num | None = Field(
        default=None, ge=1, le=2, description="bottom load magnifier (default from the class)"
    )
    mu_m: Num | None = Field(
        default=None, gt=0, le=1, description="hopper wall friction, mean (default: the wall's)"
    )
    a_mu: Num | None = Field(default=None, ge=1, le=2, description="its scatter factor")
    p_vft: Literal["table_row", "max_vertical_load"] = Field(
        default="table_row",
        description="the discharge case's p_vft: from its own row of Table 3.1 (K upper, mu "
        "lower: the max-normal-pressure wall's p_vf) or, conservatively, the max-vertical-load "
        "case's (K lower) as the filling case takes it",
    )


class Silo(Strict):
    shape: Literal["circular", "rectangular", "plane"]
    diameter_m: Num | None = Field(default=None, gt=0, description="inner diameter d [m]")
    width_m: Num | None = Field(default=None, gt=0, description="inner width a [m]")
    length_m: Num | None = Field(default=None, gt=0, description="inner length b [m]")
    height_m: Num = Field(gt=0, description="height h_c of the vertical wall [m]")
    eccentricity_m: Num = Field(default=0.0, ge=0, description="filling eccentricity e_f [m]")
    outlet_eccentricity_m: Num = Field(default=0.0, ge=0, description="outlet eccentricity e_o [m]")
    action_class: Literal[1, 2, 3] | None = Field(
        default=None, description="action assessment class 1, 2 or 3 (EN 1991-4, 2.5)"
    )
    wall_thickness_m: Num | None = Field(default=None, gt=0, description="wall thickness t [m]")
    bottom: Literal["flat", "hopper"] | None = Field(
        default=None, description="flat, or hopper (default: hopper if one is given)"
    )
    hopper: Hopper | None = None

    @model_validator(mode="after")
    def _dimensions(self) -> Self:
        needs = {"circular": ("diameter_m",), "rectangular": ("width_m", "length_m")}
        need = needs.get(self.shape, ("width_m",))
        missing = [k for k in need if getattr(self, k) is None]
        if missing:
            raise ValueError(f"a {self.shape} silo needs {' and '.join(missing)}")
        extra = [
            k
            for k in ("diameter_m", "width_m", "length_m")
            if k not in need and getattr(self, k) is not None
        ]
        if extra:
            raise ValueError(f"a {self.shape} silo takes {', '.join(need)}, not {extra[0]}")
        if self.bottom == "hopper" and self.hopper is None:
            raise ValueError("bottom: hopper needs a hopper: {height_m, outlet_diameter_m}")
        if self.bottom == "flat" and self.hopper is not None:
            raise ValueError("bottom: flat, but a hopper is given (leave one out)")
        return self

    @property
    def bottom_kind(self) -> str:
        return self.bottom or ("hopper" if self.hopper is not None else "flat")

    @property
    def area_m2(self) -> float:
        """Cross-section A [m2] (a plane silo: per metre of length)."""
        if self.shape == "circular":
            return math.pi * self.diameter_m**2 / 4.0
        if self.shape == "rectangular":
            return self.width_m * self.length_m
        return self.width_m

    @property
    def hydraulic_radius_m(self) -> float:
        """A/U [m]: d/4 for a circle, ab/(2(a + b)) for a rectangle, a/2 for a plane (slot)
        silo per unit length (its two walls)."""
        if self.shape == "circular":
            return self.diameter_m / 4.0
        if self.shape == "rectangular":
            a, b = self.width_m, self.length_m
            return a * b / (2.0 * (a + b))
        return self.width_m / 2.0

    @property
    def d_c(self) -> float:
        """Characteristic inner dimension d_c [m] (EN 1991-4, 1.7): the diameter, the
        smaller side of a rectangle, the width of a plane silo."""
        if self.shape == "circular":
            return self.diameter_m
        if self.shape == "rectangular":
            return min(self.width_m, self.length_m)
        return self.width_m

    @property
    def aspect(self) -> float:
        return self.height_m / self.d_c

    @property
    def slenderness(self) -> str:
        """slender, intermediate or squat (EN 1991-4, 1.5, 5.1)."""
        return _slenderness(self.aspect)


MIN_PHI_DEG = 10.0  # below it no granular solid: an angle typed in radians, most likely
MAX_REPOSE_GAP_DEG = 20.0
MIN_DIAMETER_M = 0.05  # narrower than a pipe: no silo, no continuum of grains


class Bulk(Strict):
    """Mean values and scatter factors of EN 1991-4 Annex E, Table E.1.

    Bounded by what a stored solid can be, with room around the table's ranges (gamma 6-22
    kN/m3, K_m 0.36-0.65, mu_m 0.24-0.57, scatter factors 1.02-1.50, C_op 0.3-1.0): a
    value outside is a typing error, not a solid."""

    unit_weight_kN_m3: Num = Field(
        gt=0, le=50, description="upper characteristic gamma_u [kN m-3] (at most 50: ore)"
    )
    K_m: Num = Field(gt=0, lt=1, description="mean lateral pressure ratio K_m (below 1)")
    a_K: Num = Field(ge=1, le=2, description="scatter factor of K (1 to 2)")
    mu_m: Num = Field(gt=0, le=1, description="mean wall friction coefficient mu_m (at most 1)")
    a_mu: Num = Field(ge=1, le=2, description="scatter factor of mu (1 to 2)")
    phi_im: Num = Field(gt=0, lt=90, description="mean angle of internal friction [deg]")
    a_phi: Num = Field(ge=1, le=2, description="scatter factor of phi_i (1 to 2)")
    C_op: Num = Field(ge=0, le=2, description="patch load solid reference factor (0 to 2)")
    phi_r: Num | None = Field(
        default=None, gt=0, lt=90, description="angle of repose [deg] (squat silos need it)"
    )

    @model_validator(mode="after")
    def _upper_values(self) -> Self:
        if self.K_m * self.a_K >= 1:
            raise ValueError(
                f"K_m a_K = {self.K_m:g} x {self.a_K:g} = {self.K_m * self.a_K:.4g}: the upper "
                "characteristic lateral pressure ratio must stay below 1 (a solid at rest "
                "presses less sideways than down)"
            )
        if self.phi_im * self.a_phi >= 90:
            raise ValueError(
                f"phi_im a_phi = {self.phi_im:g} x {self.a_phi:g}: the upper characteristic "
                "angle of internal friction must stay below 90 degrees"
            )
        if self.phi_im < MIN_PHI_DEG:
            raise ValueError(
                f"phi_im = {self.phi_im:g}: an angle of internal friction in degrees, at "
                f"least {MIN_PHI_DEG:g} for a granular solid (Table E.1: 20-45; radians?)"
            )
        mu_up, phi_up = self.mu_m * self.a_mu, self.phi_im * self.a_phi
        if mu_up > math.tan(math.radians(phi_up)):
            raise ValueError(
                f"mu_m a_mu = {mu_up:.4g}: the upper wall friction exceeds the solid's own, "
                f"tan(phi_im a_phi) = {math.tan(math.radians(phi_up)):.4g}; a wall that rough "
                "shears the solid, not the wall"
            )
        if self.phi_r is not None and abs(self.phi_r - self.phi_im) > MAX_REPOSE_GAP_DEG:
            raise ValueError(
                f"phi_r = {self.phi_r:g}: the angle of repose lies within "
                f"{MAX_REPOSE_GAP_DEG:g} degrees of phi_im = {self.phi_im:g} for a stored solid "
                "(Table E.1 gives both close together)"
            )
        return self

    def outside_table(self) -> list[str]:
        """What lies outside Table E.1's ranges (a limitation, not an error)."""
        out = []
        for what, v, lo, hi in (
            ("unit_weight_kN_m3", self.unit_weight_kN_m3, 6.0, 22.0),
            ("K_m", self.K_m, 0.36, 0.65),
            ("mu_m", self.mu_m, 0.24, 0.57),
            ("phi_im", self.phi_im, 20.0, 45.0),
            ("a_K", self.a_K, 1.02, 1.5),
            ("a_mu", self.a_mu, 1.02, 1.5),
            ("a_phi", self.a_phi, 1.02, 1.5),
            ("C_op", self.C_op, 0.3, 1.0),
        ):
            if not lo <= v <= hi:
                out.append(
                    f"bulk.{what} = {v:g} lies outside EN 1991-4 Table E.1's range "
                    f"({lo:g}-{hi:g}, as recalled): check the value"
                )
        return out


class LoadsGrid(Strict):
    dz_m: Num = Field(default=0.1, gt=0, description="depth step [m]")


class WallFrictionNoise(Strict):
    cov: Num = Field(ge=0, lt=1, description="coefficient of variation of mu")
    correlation_length_m: Num = Field(gt=0, description="correlation length of mu(z) [m]")


class LoadsEffects(Strict):
    wall_friction_noise: WallFrictionNoise | None = None


class LoadsScene(Strict):
    name: str = Field(pattern=r"^[A-Za-z0-9][A-Za-z0-9_.-]*$", max_length=100)
    model: Literal["janssen", "janssen-sde"]
    silo: Silo
    bulk: Bulk
    material: Material | None = None
    grid: LoadsGrid = LoadsGrid()
    effects: LoadsEffects = LoadsEffects()
    ensemble: Ensemble = Ensemble(realizations=2000)
    description: str = ""

    @property
    def stochastic(self) -> bool:
        n = self.effects.wall_friction_noise
        return self.model == "janssen-sde" and n is not None and n.cov > 0

    @property
    def phi(self) -> float:
        return self.material.phi if self.material else self.bulk.phi_im

    @property
    def delta(self) -> float:
        return self.material.delta if self.material else math.degrees(math.atan(self.bulk.mu_m))

    def yaml(self) -> str:
        import yaml

        return yaml.safe_dump(self.model_dump(mode="json", exclude_none=True), sort_keys=False)


def _check_bottom(scene: LoadsScene) -> None:
    """Eccentricities inside the geometry, the hopper inside the silo, the 5.2.4 range."""
    s = scene.silo
    h = s.hopper
    outlet = h.outlet_diameter_m if h is not None else 0.0
    if h is not None and s.shape == "rectangular":
        raise SceneError(
            "silo.hopper: a pyramidal hopper (rectangular silo) is not computed; binstress "
            "loads takes a conical hopper in a circular silo and a wedge in a plane one"
        )
    if h is not None and outlet >= s.d_c:
        raise SceneError(
            f"silo.hopper.outlet_diameter_m = {outlet:g}: the outlet must be narrower than "
            f"the silo, d_c = {s.d_c:g} m"
        )
    room = s.d_c / 2 - outlet / 2
    if s.outlet_eccentricity_m > room:
        raise SceneError(
            f"silo.outlet_eccentricity_m = {s.outlet_eccentricity_m:g}: the outlet must lie "
            f"inside the silo, e_o at most (d_c - outlet)/2 = {room:g} m"
        )
    if h is not None and s.outlet_eccentricity_m > 0:
        raise SceneError(
            f"silo.outlet_eccentricity_m = {s.outlet_eccentricity_m:g}: a hopper's outlet is "
            "at its apex (e_o = 0); an eccentric outlet goes with a flat bottom"
        )
    large = max(s.eccentricity_m, s.outlet_eccentricity_m) > 0.25 * s.d_c
    aac = s.action_class or 2
    if large and s.shape == "circular" and s.slenderness == "slender" and aac > 1:
        raise SceneError(
            f"silo: e = max(e_f, e_o) = {max(s.eccentricity_m, s.outlet_eccentricity_m):g} m "
            f"> 0.25 d_c = {0.25 * s.d_c:g} m in a slender circular silo of action class "
            f"{aac}: the large-eccentricity discharge of EN 1991-4 5.2.4 is not computed"
        )


def _check_pile(scene: LoadsScene) -> None:
    from .eurocode.walls import janssen_depth, pile_depth

    s, b = scene.silo, scene.bulk
    h_o = pile_depth(s.shape, s.d_c, b.phi_r)
    z_o = min(
        janssen_depth(s.hydraulic_radius_m, k, m)
        for k in (b.K_m * b.a_K, b.K_m / b.a_K)
        for m in (b.mu_m * b.a_mu, b.mu_m / b.a_mu)
    )
    if h_o >= z_o:
        raise SceneError(
            f"bulk.phi_r = {b.phi_r:g}: the filling pile reaches h_o = {h_o:.4g} m below the "
            f"equivalent surface, not above the Janssen depth z_o = {z_o:.4g} m that the "
            "squat-silo pressures (5.3.1.1) need"
        )
    if h_o >= s.height_m:
        raise SceneError(
            f"bulk.phi_r = {b.phi_r:g}: the filling pile (h_o = {h_o:.4g} m) is deeper than "
            f"the wall, silo.height_m = {s.height_m:g}"
        )


def is_loads_scene(raw: Any) -> bool:
    return isinstance(raw, Mapping) and ("silo" in raw or "bulk" in raw)


def validate_loads(raw: Mapping[str, Any]) -> LoadsScene:
    """Validate a design-load scene (one-line errors, as :func:`pipeline.scene.validate`)."""
    scene = validate_model(LoadsScene, raw)
    s = scene.silo
    if s.d_c < MIN_DIAMETER_M:
        key = "diameter_m" if s.shape == "circular" else "width_m"
        raise SceneError(
            f"silo.{key} = {s.d_c:g}: a silo is at least {MIN_DIAMETER_M:g} m across (a "
            "narrower one holds no continuum of grains)"
        )
    if s.eccentricity_m > s.d_c / 2:
        raise SceneError(
            f"silo.eccentricity_m = {s.eccentricity_m:g}: the filling eccentricity e_f must "
            f"lie inside the silo, at most d_c/2 = {s.d_c / 2:g} m"
        )
    _check_bottom(scene)
    if scene.stochastic:
        from .janssen.stability import check_step

        length = 2.0 * s.hydraulic_radius_m  # the model's unit of length (pipeline.loads)
        noise = scene.effects.wall_friction_noise
        check_step(
            2.0 * scene.bulk.K_m * scene.bulk.mu_m,
            scene.grid.dz_m / length,
            scheme="heun",
            eps_friction=noise.cov,  # only whether it is on matters for the check
            ell_friction=noise.correlation_length_m / length,
            key="grid.dz_m",
            scale=length,
            unit="m",
        )
    if scene.stochastic and scene.ensemble.realizations < 2:
        raise SceneError(
            f"ensemble.realizations = {scene.ensemble.realizations}: the stochastic loads "
            "report a spread and an exceedance; give at least 2 (thousands for a 95% value)"
        )
    if s.aspect <= SQUAT and s.bottom_kind == "flat":
        raise SceneError(
            f"silo: h_c/d_c = {s.height_m:g}/{s.d_c:g} = {s.aspect:.4g} with a flat bottom is "
            f"a retaining silo (h_c/d_c <= {SQUAT}, EN 1991-4 5.4), which binstress loads "
            "does not compute (with a hopper it is a squat silo)"
        )
    if s.slenderness != "slender":
        if scene.bulk.phi_r is None:
            raise SceneError(
                f"bulk.phi_r: {'an' if s.slenderness == 'intermediate' else 'a'} "
                f"{s.slenderness} silo (h_c/d_c = {s.aspect:.4g} < 2) needs the angle of repose"
                " for its filling pile (EN 1991-4 5.3.1.1; Table E.1: wheat 34)"
            )
        _check_pile(scene)
    if scene.model == "janssen-sde" and scene.effects.wall_friction_noise is None:
        raise SceneError(
            "effects.wall_friction_noise: model 'janssen-sde' needs {cov, correlation_length_m}"
        )
    if scene.model == "janssen" and scene.effects.wall_friction_noise is not None:
        raise SceneError("effects.wall_friction_noise: stochastic loads need model: janssen-sde")
    return scene


__all__ = ["Bulk", "LoadsScene", "Silo", "is_loads_scene", "validate_loads"]
