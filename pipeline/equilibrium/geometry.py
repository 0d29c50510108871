"""The round (axisymmetric) bin: its equations, its cells and the hoop stress.

Equations. A cylinder of diameter 1 (length unit D), r the radius, z = y the depth, stresses
by rho g D, compression positive (issue #27):

    d_r s_rr + d_z s_rz + (s_rr - s_tt) / r = 0,      d_r s_rz + d_z s_zz + s_rz / r = 1.

Solved on the whole diameter x in [-1/2, 1/2] with r = |x|: the fields mirrored about the
axis (s_rr, s_zz, s_tt even in x, s_rz odd) satisfy the same two equations with r replaced by
the signed x, and in the r-weighted conservation form

    d_y (|x| c) + d_x (|x| a) = sign(x) s_tt,       d_y (|x| b) + d_x (|x| c) = |x| w,

with (c, b, a) = (sigma_xy, sigma_yy, sigma_xx) = (s_rz, s_zz, s_rr) as in the plane bin. The
axis is then an interior point of the grid (no boundary condition there): the mirror
symmetry makes c odd about it exactly (the scheme's arithmetic is mirror-symmetric), so
c = 0 on the axis at every level, and the r-weighted content int |x| b dx obeys an exact
discrete balance with the two walls' shear. Random effects are drawn on the left half and
mirrored: a field of an axisymmetric model is a field of rings, the same at every theta.

Hoop stress (Haar-von Karman): s_tt is the major principal stress of the meridional plane in
the passive state and the minor one in the active state. On the Mohr-Coulomb cone the
meridional principal stresses are p (1 +/- sin phi), p = (a + b) / 2, so
s_tt = p (1 + br sin phi). On the axis c = 0 and a is the major (passive) or minor (active)
principal stress itself, so s_tt = a = s_rr there: Haar-von Karman agrees with the
symmetry condition (docs/equilibrium.md).

Cells. The state of a cell is its r-weighted mean, u_C = int_C |x| u / int_C |x|; inside a
cell u is reconstructed linearly about the r-weighted centroid x~_C, so that the two parts a
cell is split into by the staggered grid carry exactly its weighted content. A destination
cell D gets, from each source cell S it overlaps in the part P,
u_S I0(P) + (u'_S / dx) I1(P) with I0 = int_P |x|, I1 = int_P |x| (x - x~_S).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np


def hoop_stress(a, b, s, br):
    """s_tt = p (1 + br sin phi), p = (s_rr + s_zz) / 2: Haar-von Karman on the cone."""
    return 0.5 * (a + b) * (1.0 + br * s)


def _f0(x):
    """Antiderivative of |x|."""
    return 0.5 * x * np.abs(x)


def _f1(x):
    """Antiderivative of |x| x."""
    return np.abs(x) ** 3 / 3.0


def weight(p0, p1):
    """int_p0^p1 |x| dx."""
    return _f0(p1) - _f0(p0)


def first_moment(p0, p1, about):
    """int_p0^p1 |x| (x - about) dx."""
    return (_f1(p1) - _f1(p0)) - about * weight(p0, p1)


@dataclass(frozen=True)
class Level:
    """The cells of one grid (nodes or cell centres) of the round bin: their bounds, their
    weights int |x| and their r-weighted centroids."""

    lo: np.ndarray
    hi: np.ndarray
    x: np.ndarray  # the grid points (node positions or cell centres)

    @property
    def w(self) -> np.ndarray:
        return weight(self.lo, self.hi)

    @property
    def centroid(self) -> np.ndarray:
        return first_moment(self.lo, self.hi, 0.0) / self.w


def _points(k, nx):
    """x = k / (2 nx) - 1/2 as (2 k' - nx) / (2 nx): mirror images are exact negatives (the
    scheme's symmetry about the axis is then bitwise, so c = 0 on it exactly)."""
    return (k - nx) / (2.0 * nx)


def node_cells(nx: int) -> Level:
    """The nx + 1 node cells [x_k - dx/2, x_k + dx/2], halved at the walls."""
    k = 2 * np.arange(nx + 1)
    lo, hi = np.maximum(_points(k - 1, nx), -0.5), np.minimum(_points(k + 1, nx), 0.5)
    return Level(lo, hi, _points(k, nx))


def centre_cells(nx: int) -> Level:
    """The nx cells [x_k, x_(k+1)] of the cell-centred levels."""
    k = 2 * np.arange(nx)
    return Level(_points(k, nx), _points(k + 2, nx), _points(k + 1, nx))


@dataclass(frozen=True)
class Step:
    """What the corrector of one half step needs of the geometry, per destination cell j:
    the left and right source cells (il, ir; -1 where a wall cell has one part only), the
    parts' I0 and I1, the radii of the two edges the fluxes cross, the split point m of the
    hoop-stress source and the destination cell's weight."""

    il: np.ndarray
    ir: np.ndarray
    i0_l: np.ndarray
    i1_l: np.ndarray
    i0_r: np.ndarray
    i1_r: np.ndarray
    r_left: np.ndarray  # |x| of the left edge
    r_right: np.ndarray
    hoop_left: np.ndarray  # int sign(x) dx over the left-state part of the cell
    hoop_right: np.ndarray
    w: np.ndarray  # int |x| over the destination cell


def step(nx: int, from_nodes: bool) -> Step:
    """The geometry of a half step from the node grid to the cell grid (``from_nodes``) or
    back. Interior destination cells take the adjoining halves of their two source cells;
    a wall node cell (to the nodes) takes half of one cell, its outer edge being the wall."""
    h = 0.5 / nx
    src = node_cells(nx) if from_nodes else centre_cells(nx)
    dst = centre_cells(nx) if from_nodes else node_cells(nx)
    m = len(dst.x)
    if from_nodes:
        il, ir = np.arange(m), np.arange(m) + 1
    else:
        il, ir = np.arange(-1, m - 1), np.arange(m)
        ir[-1] = -1  # the right wall node cell: one part, from the last cell
    cen = src.centroid
    i0_l, i1_l, i0_r, i1_r = (np.zeros(m) for _ in range(4))
    has_l, has_r = il >= 0, ir >= 0
    mid = dst.x if from_nodes else np.clip(dst.x, -0.5 + 0.5 * h, 0.5 - 0.5 * h)
    # the parts: [lo_D, split] from the left source cell, [split, hi_D] from the right one
    split = np.where(has_l & has_r, dst.x, np.where(has_l, dst.hi, dst.lo))
    i0_l[has_l] = weight(dst.lo[has_l], split[has_l])
    i1_l[has_l] = first_moment(dst.lo[has_l], split[has_l], cen[il[has_l]])
    i0_r[has_r] = weight(split[has_r], dst.hi[has_r])
    i1_r[has_r] = first_moment(split[has_r], dst.hi[has_r], cen[ir[has_r]])
    # the fluxes cross the destination cell's two edges: source points, or a wall
    e_lo = np.where(has_l, src.x[np.maximum(il, 0)], -0.5)
    e_hi = np.where(has_r, src.x[np.maximum(ir, 0)], 0.5)
    return Step(
        il, ir, i0_l, i1_l, i0_r, i1_r,
        np.abs(e_lo), np.abs(e_hi),
        np.abs(mid) - np.abs(e_lo), np.abs(e_hi) - np.abs(mid),
        dst.w,
    )  # fmt: skip


def kernel_coefficients(nx: int) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """The round bin's geometry as the kernel reads it, index 0 for a half step from the
    nodes and 1 for one from the cells:

    corr (2, 8, nx + 1): per destination cell, (alpha_l, beta_l, alpha_r, beta_r, rho_l,
        rho_r, eta_l, eta_r) of  u_D = alpha_l u_l + beta_l u'_l + alpha_r u_r + beta_r u'_r
        - lam (rho_r f_r - rho_l f_l) + lam (eta_l s_tt,l + eta_r s_tt,r) (+ dy w_D for b):
        alpha = I0 / W, beta = I1 / (dx W), rho = |x_edge| dx / W, eta = H dx / W. A wall
        cell's missing part has alpha = beta = 0. In the plane bin these would be 1/2,
        +-1/8, 1 and 0.
    pred (2, 2, nx + 1): per source point, 1/x (0 on the axis) and the factor of c' in c/x's
        limit on the axis (1/dx there, 0 elsewhere).
    wts (2, nx + 1): int |x| of the node cells and of the cells (the r-weighted content).
    """
    dx = 1.0 / nx
    corr = np.zeros((2, 8, nx + 1))
    pred = np.zeros((2, 2, nx + 1))
    wts = np.zeros((2, nx + 1))
    for k, from_nodes in enumerate((True, False)):
        st = step(nx, from_nodes)
        m = len(st.w)
        w = st.w
        corr[k, :, :m] = (
            st.i0_l / w, st.i1_l / (dx * w), st.i0_r / w, st.i1_r / (dx * w),
            st.r_left * dx / w, st.r_right * dx / w, st.hoop_left * dx / w,
            st.hoop_right * dx / w,
        )  # fmt: skip
        src = node_cells(nx) if from_nodes else centre_cells(nx)
        x = src.x
        on_axis = x == 0.0
        pred[k, 0, : len(x)] = np.where(on_axis, 0.0, 1.0 / np.where(on_axis, 1.0, x))
        pred[k, 1, : len(x)] = np.where(on_axis, float(nx), 0.0)
        wts[k, : len(x)] = src.w
    return corr, pred, wts
