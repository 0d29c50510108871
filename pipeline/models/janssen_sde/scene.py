"""The scene of model ``janssen-sde``: the Janssen family's scene (noise terms, depth grid,
checks; :mod:`pipeline.models.janssen.scene`) with a compute precision and an output."""

from __future__ import annotations

from typing import Literal

from pydantic import Field

from ...schema import PRECISION_HELP, Int, Material, Num, Precision, SceneBase, Strict
from ..janssen.scene import JanssenSweep, SdeEffects, SdeGrid, check_depth_step, check_noise


class SdeSimulationGrid(SdeGrid):
    precision: Precision = Field(default="float64", description=PRECISION_HELP)


class SdeOutput(Strict):
    fields: tuple[Literal["sigma_bar"], ...] = ("sigma_bar",)
    y_every: Int = Field(default=1, ge=1, description="keep every k-th depth level")
    y: tuple[Num, ...] | None = Field(default=None, description="keep only these depths")
    reduce: Literal["none", "moments"] = Field(
        default="none", description="moments: keep only mean and std over realizations"
    )


class SdeScene(SceneBase):
    """Monte Carlo ensembles of the stochastic Janssen equation."""

    model: Literal["janssen-sde"]
    material: Material
    effects: SdeEffects = SdeEffects()
    grid: SdeSimulationGrid = SdeSimulationGrid()
    output: SdeOutput = SdeOutput()
    sweep: JanssenSweep | None = None


def check(scene: SdeScene) -> None:
    check_noise(scene)
    check_depth_step(scene)
