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
    check_scheme_step(scene)


def check_scheme_step(scene: SdeScene) -> None:
    """The step the ensemble's scheme takes stably, in the model's domain, and resolving
    the noise (:func:`pipeline.janssen.stability.check_step`)."""
    from ...janssen.closed_forms import alpha
    from ...janssen.stability import check_step

    m, e = scene.material, scene.effects
    check_step(
        alpha(m.phi, m.delta, m.state),
        scene.grid.dy,
        scheme="heun" if e.correlated else scene.grid.scheme,
        eps_friction=e.eps_friction,
        eps_density=e.eps_density,
        ell_friction=e.ell_friction or None,
        ell_density=e.ell_density or None,
    )
