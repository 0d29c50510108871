"""Wall conditions at x = +/- 1/2 and how much friction each mobilises.

Both wall readings fix the principal angle at the wall, psi = +/- psi_w (sign such that the
walls carry the weight: sigma_xy > 0 at x = +1/2, < 0 at x = -1/2), which on the yield cone
is one linear condition on u = (sigma_xy, sigma_yy):

    sigma_xy = +/- r_w sigma_yy,   r_w = t(psi_w) = s sin 2psi_w / (1 - s cos 2psi_w).

* ``coulomb``: the wall shear is tan(delta) times the wall normal stress,
  |sigma_xy| = tan(delta) sigma_xx, hence s sin(2 psi_w - delta) = sin(delta) and
  psi_w = (delta + omega)/2 with sin(omega) = sin(delta)/sin(phi) (passive). It mobilises
  the full wall friction delta, needs delta <= phi, and keeps y time-like only while
  psi_w < mu = pi/4 - phi/2, i.e. tan(delta) < sin(phi) cos(phi) / (1 + sin^2 phi).
* ``paper``: the paper's literal statement psi = delta. It mobilises only
  tan(delta_mob) = s sin 2delta / (1 + s cos 2delta) (9.9 deg for phi = 30, delta = 15) and
  stays time-like while delta < pi/4 - phi/2.
* ``periodic``: no walls.

The active branch uses the same construction with psi measured from the vertical:
coulomb psi_w = (omega - delta)/2, paper psi_w = delta.
"""

from __future__ import annotations

import numpy as np

from . import pointwise as pw
from .constitutive import edge_angle

WALLS = ("coulomb", "paper", "periodic")


def wall_angle(phi, delta, wall: str, branch=1.0):
    """Principal angle psi_w [rad] at the right wall (the left wall has -psi_w).

    Parameters
    ----------
    phi, delta : float or ndarray
        Internal and wall friction angles [rad].
    wall : {"coulomb", "paper"}
    branch : float
        +1 passive, -1 active.

    Where the Coulomb condition has no solution (delta > phi) the result is the cone edge,
    which the solver's cap then keeps off.
    """
    if wall == "paper":
        return delta + 0.0 * phi
    if wall == "coulomb":
        ratio = np.minimum(np.sin(delta) / np.sin(phi), 1.0)
        omega = np.arcsin(ratio)
        return 0.5 * (omega + branch * delta)
    raise ValueError(f"wall = {wall!r}: no wall angle (must be 'coulomb' or 'paper')")


def wall_ratio(phi, delta, wall: str, branch=1.0):
    """r_w = sigma_xy / sigma_yy at the right wall (:func:`.pointwise.wall_ratio`, the form
    the kernel uses, without inverse trigonometry)."""
    if wall not in ("coulomb", "paper"):
        raise ValueError(f"wall = {wall!r}: no wall ratio (must be 'coulomb' or 'paper')")
    return pw.wall_ratio(np.sin(phi), np.sin(delta), np.cos(delta), pw.WALL_KINDS[wall], branch)


def mobilised_friction(phi, delta, wall: str, branch=1.0):
    """The wall friction angle actually mobilised, atan(|sigma_xy| / sigma_xx) [rad]."""
    s = np.sin(phi)
    psi = wall_angle(phi, delta, wall, branch)
    return np.arctan(s * np.sin(2 * psi) / (1 + branch * s * np.cos(2 * psi)))


def max_wall_friction(phi, wall: str, branch=1.0):
    """Largest delta [rad] for which y stays time-like at the wall (psi_w < edge angle).

    coulomb, passive: tan(delta) = sin(phi) cos(phi) / (1 + sin^2 phi), well below phi at
    large phi (19.1 deg at phi = 30, 13.2 deg at phi = 15); paper: pi/4 - phi/2. The active
    coulomb wall is time-like for every delta <= phi (then the bound is phi itself).
    """
    s = np.sin(phi)
    if wall == "periodic":
        return np.pi / 2
    if wall == "paper":
        return edge_angle(phi, branch)
    if branch > 0:
        return np.arctan(s * np.cos(phi) / (1 + s * s))
    return phi + 0.0


def wall_margin(phi, delta, wall: str, branch=1.0):
    """Angle [rad] between the wall state's principal direction and the cone edge."""
    return edge_angle(phi, branch) - wall_angle(phi, delta, wall, branch)
