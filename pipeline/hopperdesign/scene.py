"""A hopper scene: the hopper, its bulk solid and, optionally, random wall friction.

    name: coal_hopper
    hopper: {shape: conical, half_angle_deg: 27.5, outlet_m: 0.3}   # conical | wedge
    bulk:
      effective_friction_deg: 30        # Jenike's delta
      wall_friction_deg: 19             # phi_w, of the hopper wall
      density_kg_m3: 1300
      flow_function: {sigma1_kPa: [1, 2, 4, 8], sigma_c_kPa: [0.6, 0.7, 0.9, 1.3]}
    random: {wall_friction_deg: {std: 2}, realizations: 100000, seed: 1}

``half_angle_deg`` left out: the hopper is designed at theta_c minus ``margin_deg`` (3 deg
by default). The flow function is measured pairs or ``{slope, intercept_kPa}``.
"""

from __future__ import annotations

import itertools
from collections.abc import Mapping
from typing import Any, Literal, Self

import yaml
from pydantic import Field, model_validator

from ..errors import SceneError
from ..scene import validate_model
from ..schema import Int, Num, Strict

MAX_REALIZATIONS = 10**7
MAX_POINTS = 64  # pairs of a flow function, measured wall friction values: 4096


class HopperGeometry(Strict):
    shape: Literal["conical", "wedge"]
    half_angle_deg: Num | None = Field(
        default=None, gt=0, lt=90, description="wall angle from the vertical theta [deg]"
    )
    outlet_m: Num | None = Field(
        default=None, gt=0, le=100, description="outlet diameter (a slot: width) [m]"
    )
    margin_deg: Num = Field(
        default=3.0, ge=0, lt=30, description="design angle below theta_c if not given [deg]"
    )
    height_m: Num | None = Field(
        default=None, gt=0, le=100, description="vertical height, outlet to transition [m]"
    )
    surcharge_kPa: Num = Field(
        default=0.0, ge=0, le=1e4, description="mean vertical stress p_vft at the transition"
    )


class FlowFunctionSpec(Strict):
    sigma1_kPa: list[Num] | None = Field(default=None, max_length=MAX_POINTS)
    sigma_c_kPa: list[Num] | None = Field(default=None, max_length=MAX_POINTS)
    slope: Num | None = Field(default=None, ge=0, lt=10)
    intercept_kPa: Num | None = Field(default=None, ge=0, le=1e4)

    @model_validator(mode="after")
    def _one_form(self) -> Self:
        pairs = self.sigma1_kPa is not None or self.sigma_c_kPa is not None
        line = self.slope is not None or self.intercept_kPa is not None
        if pairs == line:
            raise ValueError(
                "give either sigma1_kPa and sigma_c_kPa (measured pairs) or slope and "
                "intercept_kPa (a line)"
            )
        if line and (self.slope is None or self.intercept_kPa is None):
            raise ValueError("a line needs both slope and intercept_kPa")
        if pairs:
            s1, sc = self.sigma1_kPa or [], self.sigma_c_kPa or []
            if len(s1) < 2 or len(s1) != len(sc):
                raise ValueError(
                    f"sigma1_kPa ({len(s1)} values) and sigma_c_kPa ({len(sc)}): give at least "
                    "two pairs, as many of each"
                )
            if any(b <= a for a, b in itertools.pairwise(s1)) or min(s1) <= 0:
                raise ValueError(f"sigma1_kPa = {s1}: must be positive and increasing")
            if min(sc) < 0:
                raise ValueError(f"sigma_c_kPa = {sc}: must not be negative")
        return self


class Bulk(Strict):
    effective_friction_deg: Num = Field(
        ge=30, le=70, description="Jenike's effective angle of internal friction delta [deg]"
    )
    wall_friction_deg: Num = Field(ge=0, lt=70, description="wall friction angle phi_w [deg]")
    density_kg_m3: Num = Field(gt=0, le=2e4, description="bulk density rho_b [kg m-3]")
    flow_function: FlowFunctionSpec
    static_friction_deg: Num | None = Field(
        default=None, ge=30, le=70, description="static angle phi_t of the rathole (default delta)"
    )
    internal_friction_deg: Num | None = Field(
        default=None, gt=0, lt=90, description="angle of internal friction phi_i for EN 1991-4"
    )
    consolidation_kPa: Num | None = Field(
        default=None, gt=0, le=1e4, description="sigma_1 of the stagnant solid (rathole)"
    )

    @model_validator(mode="after")
    def _wall_smoother_than_solid(self) -> Self:
        if self.wall_friction_deg >= self.effective_friction_deg:
            raise ValueError(
                f"wall_friction_deg = {self.wall_friction_deg:g}: must be below "
                f"effective_friction_deg = {self.effective_friction_deg:g} (a rougher wall "
                "shears the solid, not the wall: no mass flow)"
            )
        return self


class Spread(Strict):
    std: Num | None = Field(default=None, gt=0, le=20, description="standard deviation [deg]")
    values: list[Num] | None = Field(
        default=None, min_length=2, max_length=4096, description="measured values to resample"
    )

    @model_validator(mode="after")
    def _one(self) -> Self:
        if (self.std is None) == (self.values is None):
            raise ValueError("give std (normal about the bulk value) or values (resampled)")
        return self


class ScaleSpread(Strict):
    cov: Num = Field(gt=0, le=1, description="coefficient of variation of sigma_c")


class Random(Strict):
    wall_friction_deg: Spread
    effective_friction_deg: Spread | None = None
    flow_function_scale: ScaleSpread | None = None
    realizations: Int = Field(default=100_000, ge=100, le=MAX_REALIZATIONS)
    seed: Int = Field(default=1, ge=0, lt=2**64)
    target: Num = Field(default=1e-3, gt=0, lt=0.5, description="target P(funnel flow)")


class HopperScene(Strict):
    name: str = Field(min_length=1, max_length=200, pattern=r"^[A-Za-z0-9_.-]+$")
    description: str | None = Field(default=None, max_length=4096)
    hopper: HopperGeometry
    bulk: Bulk
    random: Random | None = None

    def yaml(self) -> str:
        return yaml.safe_dump(self.model_dump(exclude_none=True), sort_keys=False)


def is_hopper_scene(raw: Any) -> bool:
    return isinstance(raw, Mapping) and "hopper" in raw and "bulk" in raw and "silo" not in raw


def validate_hopper(raw: Mapping[str, Any]) -> HopperScene:
    """Validate a hopper scene (one-line errors naming key, value and what is allowed)."""
    if not is_hopper_scene(raw):
        raise SceneError("a hopper scene has hopper and bulk sections (and no silo)")
    scene = validate_model(HopperScene, raw)
    r = scene.random
    if r is not None and r.wall_friction_deg.values is not None:
        d = scene.bulk.effective_friction_deg
        bad = [v for v in r.wall_friction_deg.values if not 0 <= v < d]
        if bad:
            raise SceneError(
                f"random.wall_friction_deg.values: {bad[0]:g} is not in [0, delta = {d:g}) deg"
            )
    if r is not None and r.effective_friction_deg is not None:
        v = r.effective_friction_deg.values
        if v is not None and any(not 30 <= x <= 70 for x in v):
            raise SceneError(
                f"random.effective_friction_deg.values = {v}: each must be in 30-70 deg"
            )
    return scene
