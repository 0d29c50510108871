"""The discrete bin problem: everything the scheme needs, derived once from a scene.

The depth step is fixed for the whole run, dy = cfl dx / lambda_bound, with lambda_bound the
largest characteristic speed any admissible state of the run can have. The fastest states are
the wall states (their principal direction is closest to the cone edge); with random friction
the extremes phi (1 -/+ zeta/2), delta (1 +/- zeta/2) are included. Depth samples are then
uniform, which the spectra need.

Random friction can still push a node's state towards its own cone edge, where a characteristic
turns horizontal and the march would lose stability. The solver's treatment is a return map
(radial in sigma_xy at fixed sigma_yy, so the vertical force balance is untouched) onto the
cone whose principal directions keep the angle ``gamma`` from the edge, with
cot(gamma) = lambda_bound / (2 cfl): every state then has |lambda| dy / dx <= 1/2, the stability
limit of the staggered scheme, and the realized CFL number is bounded by construction. Each use
of the map is counted and recorded.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..errors import InadmissibleSceneError
from . import walls

LIMITER_THETA = {"minmod": 1.0, "mc": 2.0}


@dataclass(frozen=True)
class BinProblem:
    """A fully specified discrete bin problem (non-dimensional: D = 1, rho g = 1).

    Attributes
    ----------
    phi, delta : float
        Nominal friction angles [rad].
    branch : float
        +1 passive (sigma_xx major), -1 active.
    wall : {"coulomb", "paper", "periodic"}
    nx : int
        Cells across the bin, 1/dx; the node grid has nx + 1 nodes including the walls.
    dy : float
        Depth step of one (staggered) half step [D].
    n_half : int
        Number of half steps (even); depth = n_half * dy.
    theta : float
        Limiter parameter of minmod(theta d-, (d- + d+)/2, theta d+): 0 gives the first-order
        staggered Lax-Friedrichs scheme, 1 minmod, 2 MC.
    conservative : bool
        Coupling of a random friction angle: True, each node's flux uses its own sin(phi);
        False ("coefficient"), each update uses the new node's sin(phi) for every flux.
    zeta_phi, zeta_delta, zeta_rho : float
        Relative spreads of the random effects (0: not simulated).
    ell_phi, ell_rho : (float, float)
        Correlation lengths (ell_x, ell_y) [D] of the internal friction and density fields
        (:mod:`.fields`); (0, 0): the paper's node-wise noise.
    ell_delta : float
        Correlation length ell_y [D] of the wall friction along each wall; 0: node-wise.
    gamma : float
        Cap angle [rad] of the return map (see module docstring).
    lambda_bound : float
        Largest characteristic speed of the run's admissible states.
    surcharge : float
        Uniform sigma_yy at y = 0 [rho g D].
    precision : {'float64', 'float32'}
        Compute precision of the kernel (``grid.precision``; not the stored dtype).
    geometry : {'plane', 'axisymmetric'}
        A plane slot, or a round bin of diameter 1 marched on its whole diameter with
        r = |x| (:mod:`.geometry`).
    """

    phi: float
    delta: float
    branch: float
    wall: str
    nx: int
    dy: float
    n_half: int
    theta: float
    conservative: bool
    zeta_phi: float
    zeta_delta: float
    zeta_rho: float
    gamma: float
    lambda_bound: float
    surcharge: float = 0.0
    ell_phi: tuple[float, float] = (0.0, 0.0)
    ell_delta: float = 0.0
    ell_rho: tuple[float, float] = (0.0, 0.0)
    precision: str = "float64"
    geometry: str = "plane"

    @property
    def round(self) -> bool:
        return self.geometry == "axisymmetric"

    @property
    def dx(self) -> float:
        return 1.0 / self.nx

    @property
    def depth(self) -> float:
        return self.n_half * self.dy

    @property
    def cfl(self) -> float:
        """Design CFL number lambda_bound dy / dx."""
        return self.lambda_bound * self.dy / self.dx

    @property
    def periodic(self) -> bool:
        return self.wall == "periodic"

    @property
    def psi_wall(self) -> float:
        """Nominal principal angle at the right wall [rad] (0 for periodic)."""
        if self.periodic:
            return 0.0
        return float(walls.wall_angle(self.phi, self.delta, self.wall, self.branch))


def _extremes(value: float, zeta: float) -> np.ndarray:
    return value * (1.0 + zeta * np.linspace(-0.5, 0.5, 5))


def speed_bound(phi, delta, wall, branch, zeta_phi=0.0, zeta_delta=0.0) -> tuple[float, float]:
    """(lambda_bound, nominal wall margin) over the states the run can reach.

    Raises
    ------
    InadmissibleSceneError
        If the nominal wall state is not time-like (delta at or beyond its bound).
    """
    from .constitutive import edge_angle

    if wall == "periodic":
        # no walls: the fastest regular state is the stress-free-shear one, psi = 0
        margin = float(np.min(edge_angle(_extremes(phi, zeta_phi), branch)))
        return 1.0 / np.tan(margin), margin
    nominal = float(walls.wall_margin(phi, delta, wall, branch))
    if not nominal > 0:
        bound = np.degrees(walls.max_wall_friction(phi, wall, branch))
        other = "paper" if wall == "coulomb" else "coulomb"
        alt = np.degrees(walls.max_wall_friction(phi, other, branch))
        raise InadmissibleSceneError(
            f"material.delta = {np.degrees(delta):.10g}: the {wall} wall is not time-like for "
            f"phi = {np.degrees(phi):.10g} (delta must be below {bound:.10g} degrees); use a "
            f"smaller delta, wall: {other} (delta < {alt:.10g}) or wall: periodic"
        )
    # a wall state made with one node's friction angle is carried to neighbours with another:
    # the worst case is the largest wall angle (smallest phi, largest delta) seen by the node
    # with the narrowest cone (largest phi)
    phis = _extremes(phi, zeta_phi)
    p, d = np.meshgrid(phis, _extremes(delta, zeta_delta))
    with np.errstate(invalid="ignore"):
        psi_max = float(np.nanmax(walls.wall_angle(p, d, wall, branch)))
    margin = float(np.min(edge_angle(phis, branch))) - psi_max
    # beyond half the nominal margin, random wall states are capped (and counted) instead of
    # shrinking every step of the run
    margin = min(max(margin, 0.5 * nominal), nominal)
    return 1.0 / np.tan(margin), nominal


def build_problem(
    phi_deg: float,
    delta_deg: float,
    *,
    wall: str = "coulomb",
    state: str = "passive",
    dx: float = 0.02,
    depth: float = 10.0,
    cfl: float = 0.5,
    dy: float | None = None,
    scheme: str = "nt",
    limiter: str = "minmod",
    theta: float = 1.5,
    coupling: str = "coefficient",
    zeta_phi: float = 0.0,
    zeta_delta: float = 0.0,
    zeta_rho: float = 0.0,
    surcharge: float = 0.0,
    cap_speed: float | None = None,
    ell_phi: tuple[float, float] | None = None,
    ell_delta: float | None = None,
    ell_rho: tuple[float, float] | None = None,
    precision: str = "float64",
    geometry: str = "plane",
) -> BinProblem:
    """Derive the discrete problem; refuse what cannot be marched stably.

    ``dy`` given explicitly is honoured only if lambda_bound dy / dx <= 1/2. ``cap_speed``
    places the return map: states are kept to |lambda| <= cap_speed * lambda_bound; the
    default, and the largest stable value, is 1 / (2 cfl) (|lambda| dy/dx <= 1/2).
    """
    if geometry not in ("plane", "axisymmetric"):
        raise InadmissibleSceneError(f"geometry = {geometry!r}: must be 'plane' or 'axisymmetric'")
    if geometry == "axisymmetric" and wall == "periodic":
        raise InadmissibleSceneError(
            "geometry = 'axisymmetric' with wall = 'periodic': a round bin has a wall "
            "(coulomb or paper)"
        )
    phi, delta = np.radians(phi_deg), np.radians(delta_deg)
    branch = 1.0 if state == "passive" else -1.0
    try:
        lam, _ = speed_bound(
            phi, delta, wall, branch, zeta_phi, zeta_delta if wall != "periodic" else 0.0
        )
    except InadmissibleSceneError as exc:
        if geometry != "axisymmetric":
            raise
        # a round bin has no periodic form: the advice names only what it can take
        text = str(exc).replace(" or wall: periodic", "").replace("delta, wall:", "delta or wall:")
        raise InadmissibleSceneError(text) from None
    nx = round(1.0 / dx)
    dx = 1.0 / nx
    if dy is None:
        dy_max = cfl * dx / lam
    else:
        if lam * dy / dx > 0.5 + 1e-12:
            raise InadmissibleSceneError(
                f"grid.dy = {dy!r}: above the stable limit of the staggered scheme, "
                f"dy <= 0.5 dx / lambda_max = {0.5 * dx / lam:.6g} here (the fastest "
                f"characteristic, at the wall states, has slope {lam:.4g})"
            )
        dy_max = dy
    n_half = 2 * int(np.ceil(depth / (2.0 * dy_max) - 1e-9))
    step = depth / n_half
    design_cfl = lam * step / dx
    stable = 0.5 / design_cfl
    if cap_speed is None:
        cap_speed = stable
    if not 1.0 <= cap_speed <= stable * (1 + 1e-12):
        raise InadmissibleSceneError(
            f"grid.cap_speed = {cap_speed!r}: must lie in [1, 1/(2 cfl) = {stable:.6g}] (1: cap at "
            "the fastest wall state; 1/(2 cfl): at the stability limit)"
        )
    gamma = float(np.arctan(1.0 / (cap_speed * lam)))
    th = 0.0 if scheme == "lxf" else (theta if limiter == "gminmod" else LIMITER_THETA[limiter])
    return BinProblem(
        phi=float(phi),
        delta=float(delta),
        branch=branch,
        wall=wall,
        nx=nx,
        dy=float(step),
        n_half=n_half,
        theta=float(th),
        conservative=coupling == "conservative",
        zeta_phi=float(zeta_phi),
        zeta_delta=float(zeta_delta) if wall != "periodic" else 0.0,
        zeta_rho=float(zeta_rho),
        gamma=gamma,
        lambda_bound=float(lam),
        surcharge=surcharge,
        ell_phi=tuple(float(v) for v in ell_phi) if ell_phi and zeta_phi > 0 else (0.0, 0.0),
        ell_delta=float(ell_delta) if ell_delta and zeta_delta > 0 and wall != "periodic" else 0.0,
        ell_rho=tuple(float(v) for v in ell_rho) if ell_rho and zeta_rho > 0 else (0.0, 0.0),
        precision=precision,
        geometry=geometry,
    )
