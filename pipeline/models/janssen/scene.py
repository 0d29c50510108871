"""The scene of the Janssen family: its noise terms, its depth grid and its checks.

Shared by the closed forms (model ``janssen``, this package) and the ensembles (model
``janssen-sde``, :mod:`pipeline.models.janssen_sde`).
"""

from __future__ import annotations

import warnings
from typing import Literal

from pydantic import Field

from ...errors import SceneError
from ...schema import (
    Length,
    Material,
    MaterialSweep,
    Num,
    SceneBase,
    Strict,
    check_output_depths,
)
from ..spec import correlation_length_axis, effect_axis, material_axes


class Eps(Strict):
    """A noise term of the stochastic Janssen equation."""

    eps: Num = Field(ge=0, description="noise intensity epsilon of the Janssen SDE")
    correlation_length: Num | None = Field(
        default=None,
        gt=0,
        description="ell [D] of Ornstein-Uhlenbeck noise (pipeline.janssen.ou); absent: white "
        "noise, the paper's Ito SDE",
    )

    @property
    def strength(self) -> float:
        """The noise intensity (zero: the term draws nothing)."""
        return self.eps


class SdeEffects(Strict):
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


class SdeGrid(Strict):
    depth: Num = Field(default=10.0, gt=0, description="bin depth H [D]")
    dy: Num = Field(default=0.01, gt=0, description="depth step [D]")
    scheme: Literal["euler", "milstein"] = "milstein"


class JanssenSweep(MaterialSweep):
    """Axes of a Janssen-family sweep: phi, delta, the noise intensity, its correlation."""

    eps: tuple[Num, ...] | None = None
    ell: tuple[Length, ...] | None = Field(
        default=None, description="correlation_length of every listed noise term"
    )


class JanssenScene(SceneBase):
    """Closed forms only: the Janssen mean and the exact moments of the stochastic forms."""

    model: Literal["janssen"]
    material: Material
    effects: SdeEffects = SdeEffects()
    grid: SdeGrid = SdeGrid()
    sweep: JanssenSweep | None = None


def check_noise(scene: JanssenScene) -> None:
    """White and correlated noise are not mixed in one scene."""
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


def check_depth_step(scene: JanssenScene) -> None:
    """The depth step divides the depth, and the kept depths lie in the bin."""
    g = scene.grid
    n = g.depth / g.dy
    if abs(n - round(n)) > 1e-9 * max(1.0, n) or round(n) < 1:
        raise SceneError(
            f"grid.dy = {g.dy!r}: must divide grid.depth = {g.depth!r} into a whole "
            f"number of steps (depth/dy = {n:.6g})"
        )
    check_output_depths(scene, g.depth)


def check(scene: JanssenScene) -> None:
    check_noise(scene)
    check_closed_forms_finite(scene)
    check_depth_step(scene)


def check_closed_forms_finite(scene: JanssenScene) -> None:
    """The exact std grows like exp((eps^2 - 2 alpha) y / 2) once eps^2 > 2 alpha: refuse a
    depth at which it leaves the floating-point range, naming the bound."""
    import numpy as np

    from ...janssen.closed_forms import alpha, moments

    m, e, depth = scene.material, scene.effects, scene.grid.depth
    a = alpha(m.phi, m.delta, m.state)
    try:
        with np.errstate(all="ignore"), warnings.catch_warnings():
            warnings.simplefilter("ignore")
            if e.correlated:
                from ...janssen.closed_forms import correlated_moments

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


SWEEP = {**material_axes(), "eps": effect_axis("eps"), "ell": correlation_length_axis()}
# coordinates that follow from the swept parameters
DERIVED = ("alpha", "eps_", "ell_")
