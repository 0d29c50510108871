"""Mohr-Coulomb material at incipient yield, in the conserved variables u = (sigma_xy, sigma_yy).

Stress equilibrium (paper eq. stresequ; non-dimensional, rho g = 1, y = depth, compression
positive) marched in y is the conservation law

    d_y u + d_x f(u) = (0, rho g),    u = (c, b) = (sigma_xy, sigma_yy),   f(u) = (a(u), c),

with a = sigma_xx closed by tau/sigma = s = sin(phi). Squaring that condition,
(a - b)^2 + 4 c^2 = s^2 (a + b)^2, a quadratic in a whose two roots are the passive branch
(a major, the + root) and the active one (a minor):

    a(c, b) = [ (1 + s^2) b  +/-  2 sqrt(s^2 b^2 - (1 - s^2) c^2) ] / (1 - s^2).

Real roots need |c| <= tan(phi) b: that is the admissible cone. In the paper's variables
(sigma, psi), c = sigma s sin 2psi and b = sigma (1 - s cos 2psi); the cone edge is
cos 2psi = s, |psi| = mu = pi/4 - phi/2, where a characteristic turns horizontal.

The flux Jacobian J = [[a_c, a_b], [1, 0]] depends on the ratio t = c/b only (a is
homogeneous of degree one). Its eigenvalues are the characteristic slopes dx/dy,

    lambda_(+/-) = cot(psi +/- mu),

i.e. the characteristics are inclined at +/- mu to the major principal direction (paper,
Sec. 3), with right eigenvectors (lambda, 1).

Every function here is arithmetic on scalars or numpy arrays; the formulas shared with the
kernel live in :mod:`.pointwise`.
"""

from __future__ import annotations

import numpy as np

from . import pointwise as pw


def sigma_xx(c, b, s, branch=1.0):
    """sigma_xx = a(c, b) on the Mohr-Coulomb cone; branch +1 passive, -1 active.

    Parameters
    ----------
    c, b : float or ndarray
        sigma_xy and sigma_yy [rho g D].
    s : float or ndarray
        sin(phi) of the node.
    branch : float
        +1: sigma_xx major (passive, the paper's case); -1: sigma_xx minor (active).

    The square root is of max(., 0): callers keep states inside the cone (see
    :func:`cap_shear`), so the clamp only absorbs rounding at the edge.
    """
    return pw.sigma_xx_q(c, b, s, 1.0 / (1.0 - s * s), branch)


def jacobian(t, s, branch=1.0):
    """Entries (a_c, a_b) of the flux Jacobian at shear ratio t = sigma_xy / sigma_yy (a is
    homogeneous of degree one, so this is the Jacobian at (c, b) = (t, 1))."""
    return pw.jacobian_d(t, 1.0, s, 1.0 / (1.0 - s * s), branch)


def speeds(t, s, branch=1.0):
    """Characteristic slopes dx/dy (lambda_minus, lambda_plus) at t = sigma_xy / sigma_yy."""
    a_c, a_b = jacobian(t, s, branch)
    disc = np.sqrt(a_c * a_c + 4.0 * a_b)
    return 0.5 * (a_c - disc), 0.5 * (a_c + disc)


def max_speed(t, s, branch=1.0):
    """max |lambda| at t; grows without bound as |t| -> tan(phi)."""
    return pw.max_speed_d(*jacobian(t, s, branch))


def shear_ratio_of_angle(psi, s, branch=1.0):
    """t = sigma_xy / sigma_yy of the state whose major principal direction is at psi.

    On the passive branch psi is measured from the horizontal (sigma_xx major); the active
    branch uses the same formula with the roles of the axes exchanged (psi from vertical).
    """
    return s * np.sin(2.0 * psi) / (1.0 - branch * s * np.cos(2.0 * psi))


def edge_angle(phi_rad, branch=1.0):
    """Principal angle of the cone edge: mu = pi/4 - phi/2 (passive, from the horizontal);
    pi/4 + phi/2 (active, from the vertical). |psi| must stay below it for y to stay
    time-like."""
    return 0.25 * np.pi - branch * 0.5 * phi_rad


def cap_ratio(s, gamma, branch=1.0):
    """Largest |t| whose principal direction keeps the angle ``gamma`` from the cone edge.

    There every characteristic slope is at most cot(gamma) in magnitude.
    """
    return shear_ratio_of_angle(edge_angle(np.arcsin(s), branch) - gamma, s, branch)


def cap_shear(c, b, t_cap):
    """Return map onto the capped cone |c| <= t_cap b, keeping sigma_yy (the vertical load).

    Returns the capped shear and 1.0 where the cap acted (0.0 elsewhere).
    """
    capped = pw.clamp_shear(c, b, t_cap)
    return capped, (capped != c).astype(np.float64)


def saturated_profile(x, phi, psi_wall, rho_g=1.0):
    """The y-independent state between walls at principal angle +/- psi_wall.

    Deep in the bin nothing depends on y: d_x sigma_xx = 0 and d_x sigma_xy = rho g, so
    sigma_xy = rho g x and sigma_xx = A is uniform; the wall condition psi = psi_wall at
    x = 1/2 gives sigma_w = rho g / (2 s sin 2 psi_wall) and A = sigma_w (1 + s cos 2 psi_wall).
    sigma_yy is then the minor root of the Mohr-Coulomb quadratic for given (a, c).

    Returns
    -------
    sigma_xx, sigma_xy, sigma_yy : ndarray
        At the positions ``x`` (passive branch).
    """
    s = np.sin(np.radians(phi))
    s2 = s * s
    sig_w = 0.5 * rho_g / (s * np.sin(2.0 * psi_wall))
    a = sig_w * (1.0 + s * np.cos(2.0 * psi_wall))
    c = rho_g * np.asarray(x, dtype=float)
    b = ((1.0 + s2) * a - 2.0 * np.sqrt(np.maximum(s2 * a * a - (1.0 - s2) * c * c, 0.0))) / (
        1.0 - s2
    )
    return np.full_like(c, a), c, b
