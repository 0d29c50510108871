"""Jenike's radial stress field in a converging wedge (plane flow) or cone.

Coordinates: r the distance from the apex, theta the angle from the (upward) axis, the wall
at theta = theta_w. Stresses are compressive-positive and self-similar,
sigma_ij = rho_b g r S_ij(theta), with the material at yield (Mohr-Coulomb, cohesionless,
effective angle of internal friction delta):

    S_rr = s (1 + sin delta cos 2 psi),  S_tt = s (1 - sin delta cos 2 psi),
    S_rt = s sin delta sin 2 psi,        S_pp = s (1 + sin delta)   (cone only),

s(theta) the mean stress per rho_b g r and psi the angle from e_r to the major principal
direction. The hoop stress of the cone is the major principal stress (Haar-von Karman, as
in converging flow). Equilibrium, with m = 0 (wedge) or 1 (cone):

    S_rt' = -cos theta - (2 + m) S_rr + S_tt + m S_pp - m S_rt cot theta
    S_tt' =  sin theta - (3 + m) S_rt - m (S_tt - S_pp) cot theta

On the axis psi = pi/2 (the major stress across the axis) and s = s0; the cone starts from
the axis series psi = pi/2 + a theta, s = s0 + c theta^2 (docs/hopper.md). At the wall the
solid slides down on a wall of friction angle phi_w: S_rt = -tan(phi_w) S_tt, that is
psi_w = pi/2 + beta with 2 beta = phi_w + asin(sin phi_w / sin delta).

Every field of a given delta is one member of the family in s0; a wall angle is where
psi(theta) meets psi_w. A field is kinematically admissible while cos 2 psi <= 0 (the
co-axial flow rule then compresses the solid along its major stress), psi <= 3 pi / 4.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Literal

import numpy as np
from scipy.integrate import solve_ivp
from scipy.optimize import brentq

Geometry = Literal["conical", "wedge"]
RTOL = 1e-10
ATOL = 1e-12
THETA_START = 1e-5  # [rad] where the cone leaves its axis series (error O((a theta)^3))
THETA_END = np.radians(89.5)
PSI_LIMIT = 0.75 * np.pi  # kinematic admissibility: cos 2 psi <= 0


def m_of(geometry: Geometry) -> int:
    """m = 1 for a cone, 0 for a wedge (the geometric terms of equilibrium)."""
    if geometry not in ("conical", "wedge"):
        raise ValueError(f"geometry = {geometry!r}: must be 'conical' or 'wedge'")
    return 1 if geometry == "conical" else 0


def wall_psi_offset(delta: float, phi_w: float) -> float:
    """beta = (phi_w + asin(sin phi_w / sin delta)) / 2 [rad]: psi_w = pi/2 + beta, the wall
    at yield with friction angle phi_w < delta (both in radians)."""
    return 0.5 * (phi_w + np.arcsin(np.sin(phi_w) / np.sin(delta)))


def s0_upper(delta: float, m: int) -> float:
    """The axis stress above which psi leaves the axis downwards (a <= 0): no converging
    field with wall shear upwards exists there; 1 / ((3 + 2m) sin delta - 1)."""
    return 1.0 / ((3 + 2 * m) * np.sin(delta) - 1.0)


def axis_series(s0, delta: float, m: int):
    """(a, c) of psi = pi/2 + a theta + O(theta^3), s = s0 + c theta^2 + O(theta^4)."""
    sd = np.sin(delta)
    s0 = np.asarray(s0, dtype=float)
    if m == 1:
        a = (1.0 - s0 * (5 * sd - 1)) / (4 * s0 * sd)
        c = (1.0 + 8 * a * s0 * sd + 6 * a * a * s0 * sd) / (2 * (1 + sd))
    else:
        a = (1.0 + s0 * (1 - 3 * sd)) / (2 * s0 * sd)
        c = (1.0 + 6 * a * s0 * sd + 2 * a * a * s0 * sd) / (2 * (1 + sd))
    return a, c


def stresses(theta, s, psi, delta: float, m: int):
    """(S_rr, S_tt, S_rt, S_pp) per rho_b g r from (s, psi); S_pp is 0 in a wedge."""
    sd = np.sin(delta)
    c2, s2 = np.cos(2 * psi), np.sin(2 * psi)
    return s * (1 + sd * c2), s * (1 - sd * c2), s * sd * s2, m * s * (1 + sd)


def derivatives(theta, s, psi, delta: float, m: int):
    """(s', psi') from the two equilibrium equations solved for the derivatives; the
    determinant 2 s sin delta (sin delta - cos 2 psi) vanishes only on a characteristic."""
    sd = np.sin(delta)
    c2, s2 = np.cos(2 * psi), np.sin(2 * psi)
    srr, stt, srt, spp = stresses(theta, s, psi, delta, m)
    cot = np.cos(theta) / np.sin(theta) if m else 0.0
    r1 = -np.cos(theta) - (2 + m) * srr + stt + m * spp - m * srt * cot
    r2 = np.sin(theta) - (3 + m) * srt - m * (stt - spp) * cot
    den = sd - c2
    ds = (r1 * s2 - r2 * c2) / den
    dpsi = (sd * s2 * r2 - (1 - sd * c2) * r1) / (2 * s * sd * den)
    return ds, dpsi


def _rhs(theta, y, delta, m):
    n = y.size // 2
    s, psi = y[:n], y[n:]
    ds, dpsi = derivatives(theta, s, psi, delta, m)
    # a member past kinematic admissibility is frozen: it counts no further wall angle, and
    # it never reaches the characteristic where the system is singular
    frozen = psi >= PSI_LIMIT
    return np.concatenate([np.where(frozen, 0.0, ds), np.where(frozen, 0.0, dpsi)])


def _rhs_free(theta, y, delta, m):
    ds, dpsi = derivatives(theta, y[:1], y[1:], delta, m)
    return np.concatenate([ds, dpsi])


def _start(s0, delta, m: int):
    s0 = np.atleast_1d(np.asarray(s0, dtype=float))
    t0 = THETA_START if m else 0.0
    a, c = axis_series(s0, delta, m)
    return t0, np.concatenate([s0 + c * t0 * t0, np.pi / 2 + a * t0])


@dataclass(frozen=True)
class Family:
    """Members (delta_k, s0_k) of the radial fields of one geometry, sampled on ``theta``:
    ``s`` and ``psi`` of shape (members, len(theta)); ``admissible`` is False from where a
    member passes kinematic admissibility on."""

    delta: np.ndarray
    m: int
    s0: np.ndarray
    theta: np.ndarray
    s: np.ndarray
    psi: np.ndarray
    admissible: np.ndarray


def default_s0(delta, m: int, n_s0: int = 48) -> np.ndarray:
    """``n_s0`` axis stresses log-spaced from 1e-3 to just below :func:`s0_upper`, the range
    where converging fields with the wall shear upwards exist; shape (len(delta), n_s0)."""
    delta = np.atleast_1d(np.asarray(delta, dtype=float))
    u = np.linspace(0.0, 1.0, n_s0)
    lo, hi = np.log(1e-3), np.log(0.995 * s0_upper(delta, m))
    return np.exp(lo + u[None, :] * (hi - lo)[:, None])


def family(delta, s0, geometry: Geometry, dtheta_deg: float = 0.05, rtol: float = 1e-9):
    """Integrate every member (delta_k, s0_k) at once: one vectorised solve_ivp call
    (DOP853), sampled every ``dtheta_deg`` from the axis to 89.5 deg."""
    m = m_of(geometry)
    delta = np.broadcast_to(np.asarray(delta, dtype=float), np.shape(s0)).ravel()
    s0 = np.asarray(s0, dtype=float).ravel()
    t0, y0 = _start(s0, delta, m)
    theta = np.arange(t0, THETA_END, np.radians(dtheta_deg))
    sol = solve_ivp(
        _rhs,
        (t0, THETA_END),
        y0,
        method="DOP853",
        t_eval=theta,
        args=(delta, m),
        rtol=rtol,
        atol=rtol * 1e-2,
    )
    if not sol.success:
        raise FloatingPointError(f"radial field family: {sol.message}")
    n = s0.size
    s, psi = sol.y[:n], sol.y[n:]
    admissible = np.maximum.accumulate(psi, axis=1) < PSI_LIMIT
    return Family(delta, m, s0, sol.t, s, psi, admissible)


def crossings(fam: Family, beta):
    """Every wall angle of every member: arrays (member index, theta_w, s_w, rising) where
    psi meets pi/2 + beta (``beta`` a scalar or one per member) while the member is
    admissible, linear between samples; ``rising`` where psi grows through the wall value
    (the branch of narrow hoppers), else it falls back through it (the branch that ends
    at theta_c)."""
    beta = np.broadcast_to(np.asarray(beta, dtype=float), fam.s0.shape)
    g = fam.psi - (np.pi / 2 + beta)[:, None]
    ok = fam.admissible[:, 1:]
    hit = (np.sign(g[:, :-1]) != np.sign(g[:, 1:])) & (g[:, :-1] != 0) & ok
    i, j = np.nonzero(hit)
    w = g[i, j] / (g[i, j] - g[i, j + 1])
    th = fam.theta[j] + w * (fam.theta[j + 1] - fam.theta[j])
    sw = fam.s[i, j] + w * (fam.s[i, j + 1] - fam.s[i, j])
    return i, th, sw, g[i, j + 1] > g[i, j]


def member_wall_angle(
    s0: float, delta: float, beta: float, m: int, last: bool, admissible: bool = True
):
    """(theta_w, s_w) of one member: its first (or, ``last``, its last) meeting with psi_w,
    up to where it leaves admissibility (``admissible`` False: to 89.5 deg regardless, the
    family as mathematics); NaN where it has none."""
    t0, y0 = _start(s0, delta, m)

    def ev(t, y, *a):
        return y[1] - (np.pi / 2 + beta)

    def inadmissible(t, y, *a):
        return y[1] - PSI_LIMIT

    inadmissible.terminal = True
    ev.terminal = not last
    rhs = _rhs if admissible else _rhs_free
    sol = solve_ivp(
        rhs,
        (t0, THETA_END),
        y0,
        method="DOP853",
        args=(delta, m),
        events=(ev, inadmissible) if admissible else (ev,),
        rtol=RTOL,
        atol=ATOL,
    )
    if sol.t_events[0].size == 0:
        return np.nan, np.nan
    k = -1 if last else 0
    return float(sol.t_events[0][k]), float(sol.y_events[0][k][0])


@dataclass(frozen=True)
class RadialField:
    """One radial field that meets the wall at ``theta_w`` [rad]: ``theta``, ``s`` and
    ``psi`` from the axis to the wall, the axis stress ``s0`` and the geometry's m."""

    delta: float
    phi_w: float
    theta_w: float
    m: int
    s0: float
    theta: np.ndarray
    s: np.ndarray
    psi: np.ndarray
    dense: object = None  # (s, psi) at any theta in the field, scipy's OdeSolution

    @property
    def wall(self) -> dict[str, float]:
        """Wall values per rho_b g r: s_w, psi_w, the normal stress S_tt and the shear
        stress |S_rt| (the shear acts up the wall on the solid)."""
        _, stt, srt, _ = stresses(self.theta_w, self.s[-1], self.psi[-1], self.delta, self.m)
        return {
            "s_w": float(self.s[-1]),
            "psi_w": float(self.psi[-1]),
            "normal": float(stt),
            "shear": float(-srt),
        }

    def components(self) -> dict[str, np.ndarray]:
        """S_rr, S_tt, S_rt, S_pp on ``theta`` (per rho_b g r)."""
        srr, stt, srt, spp = stresses(self.theta, self.s, self.psi, self.delta, self.m)
        return {"S_rr": srr, "S_tt": stt, "S_rt": srt, "S_pp": spp * np.ones_like(srr)}


def wall_psi(s0: float, delta: float, theta_w: float, m: int, dense: bool = False):
    """psi(theta_w) of member s0 (and the solution itself with ``dense``)."""
    t0, y0 = _start(s0, delta, m)
    sol = solve_ivp(
        _rhs_free,
        (t0, theta_w),
        y0,
        method="DOP853",
        args=(delta, m),
        rtol=RTOL,
        atol=ATOL,
        dense_output=dense,
    )
    return (float(sol.y[1, -1]), sol) if dense else float(sol.y[1, -1])


def bracket(fam: Family, beta: float, theta_w: float) -> tuple[float, float] | None:
    """(s0_lo, s0_hi): the consecutive members of ``fam`` of largest s0 whose psi at theta_w
    lies on either side of pi/2 + beta (a wall angle of the family passes theta_w between
    them: the branch continued from narrow hoppers); None where there is none."""
    psi_w = np.pi / 2 + beta
    j = int(np.searchsorted(fam.theta, theta_w))
    if beta >= np.pi / 4 or not 0 < j < fam.theta.size:
        return None
    w = (theta_w - fam.theta[j - 1]) / (fam.theta[j] - fam.theta[j - 1])
    f = fam.psi[:, j - 1] + w * (fam.psi[:, j] - fam.psi[:, j - 1]) - psi_w
    ok = fam.admissible[:, j]
    pair = ok[:-1] & ok[1:] & (f[:-1] * f[1:] <= 0)
    if not pair.any():
        return None
    k = int(np.nonzero(pair)[0][-1])
    return float(fam.s0[k]), float(fam.s0[k + 1])


def axis_stress(fam: Family, beta: float, theta_w: float) -> float:
    """s0 of the field meeting the wall value pi/2 + beta exactly at theta_w (brentq within
    :func:`bracket`); NaN where no admissible field does."""
    b = bracket(fam, beta, theta_w)
    if b is None:
        return np.nan
    psi_w = np.pi / 2 + beta
    delta = float(fam.delta[0])
    return float(
        brentq(lambda x: wall_psi(x, delta, theta_w, fam.m) - psi_w, *b, xtol=1e-15, rtol=1e-15)
    )


def solve(
    delta: float,
    phi_w: float,
    theta_w: float,
    geometry: Geometry,
    n_theta: int = 201,
    fam: Family | None = None,
) -> RadialField:
    """The radial field of a hopper of half-angle ``theta_w`` (all angles in radians), s0
    by :func:`axis_stress` on the family of ``delta`` (``fam``, integrated here if not
    given). Raises ValueError where no admissible radial field meets this wall (the hopper
    is too flat: funnel flow)."""
    m = m_of(geometry)
    beta = wall_psi_offset(delta, phi_w)
    if fam is None:
        fam = family(delta, default_s0(delta, m)[0], geometry)
    s0 = axis_stress(fam, beta, theta_w)
    if not np.isfinite(s0):
        raise ValueError(
            f"no radial stress field meets a wall at {np.degrees(theta_w):.4g} deg "
            f"(delta {np.degrees(delta):.4g}, phi_w {np.degrees(phi_w):.4g}): funnel flow"
        )
    _, sol = wall_psi(s0, delta, theta_w, m, dense=True)
    theta = np.linspace(sol.t[0], theta_w, n_theta)
    s, psi = sol.sol(theta)
    if psi.max() >= PSI_LIMIT:
        raise ValueError(
            f"the radial field at {np.degrees(theta_w):.4g} deg is kinematically inadmissible "
            "(psi passes 3 pi / 4): funnel flow"
        )
    return RadialField(delta, phi_w, theta_w, m, float(s0), theta, s, psi, sol.sol)


def wall_stress_table(delta: float, theta_w: float, phi_w, geometry: Geometry) -> np.ndarray:
    """s_w of the field at ``theta_w`` for each wall friction angle of ``phi_w`` (radians),
    NaN where none meets the wall: one family, one brentq per angle."""
    m = m_of(geometry)
    fam = family(delta, default_s0(delta, m)[0], geometry)
    out = np.full(np.shape(phi_w), np.nan)
    for q, p in enumerate(np.ravel(phi_w)):
        if not 0 <= p < delta:
            continue
        s0 = axis_stress(fam, wall_psi_offset(delta, p), theta_w)
        if np.isfinite(s0):
            _, sol = wall_psi(s0, delta, theta_w, m, dense=True)
            out.flat[q] = sol.y[0, -1]
    return out
