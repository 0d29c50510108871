"""The numba kernel of the staggered central scheme, batched over realizations.

It is the algorithm of :mod:`pipeline.equilibrium.reference` (read that module's docstring for
the scheme), written as loops with the realization axis innermost and contiguous so that the
inner loops vectorize. Working memory is O(nodes x realizations); only the kept levels at the
kept nodes are written out. Thin by design: no validation, no labels, no I/O; the controller in
:mod:`pipeline.equilibrium.solver` does that.
"""

from __future__ import annotations

import numba
import numpy as np

from ..streams import STREAM_DENSITY, STREAM_INTERNAL_FRICTION, STREAM_WALL_FRICTION
from . import constitutive as _mc
from .noise import fill_uniform, sincos_offset_jit

_jit = numba.njit(inline="always", cache=True, nogil=True, error_model="numpy")
sigma_xx = _jit(_mc.sigma_xx)

WALL_CODES = {"coulomb": 0, "paper": 1, "periodic": 2}


@_jit
def _minmod3(a, b, c):
    if a > 0.0 and b > 0.0 and c > 0.0:
        return min(a, b, c)
    if a < 0.0 and b < 0.0 and c < 0.0:
        return max(a, b, c)
    return 0.0


@_jit
def _jac(t, s, br):
    s2 = s * s
    root = np.sqrt(max(s2 - (1.0 - s2) * t * t, 1e-300))
    return -br * 2.0 * t / root, ((1.0 + s2) + br * 2.0 * s2 / root) / (1.0 - s2)


@_jit
def _ratio(c, b):
    return c / b if b > 0.0 else 0.0


@_jit
def _cap(c, b, tc):
    lim = tc * max(b, 0.0)
    if c > lim:
        return lim, 1.0
    if c < -lim:
        return -lim, 1.0
    return c, 0.0


@_jit
def _wall_ratio(s, delta, wall, br):
    if wall == 1:
        psi = delta
    else:
        omega = np.arcsin(min(np.sin(delta) / s, 1.0))
        psi = 0.5 * (omega + br * delta)
    return s * np.sin(2.0 * psi) / (1.0 - br * s * np.cos(2.0 * psi))


@_jit
def _wall_state(c, b, s, r_w, side, br):
    t = _ratio(c, b)
    a_c, a_b = _jac(t, s, br)
    disc = np.sqrt(a_c * a_c + 4.0 * a_b)
    lam_in = 0.5 * (a_c + disc) if side < 0 else 0.5 * (a_c - disc)
    beta = -(c - side * r_w * b) / (lam_in - side * r_w)
    b_w = max(b + beta, 0.0)
    return side * r_w * b_w, b_w


@numba.njit(cache=True, nogil=True, error_model="numpy")
def _fill_level(s, w, tc, xi, m, level, r0, k0, k1, prm):
    """sin(phi), density factor and cap ratio of the m cells of one level."""
    phi, zphi, zrho, g2 = prm[0], prm[1], prm[2], prm[3]
    s0, c0 = np.sin(phi), np.cos(phi)
    cg, sg = np.cos(g2), np.sin(g2)
    n_real = s.shape[1]
    if zphi > 0.0:
        fill_uniform(xi[:m], level, r0, STREAM_INTERNAL_FRICTION, k0, k1)
        for k in range(m):
            for r in range(n_real):
                sk, ck = sincos_offset_jit(s0, c0, phi * zphi * xi[k, r])
                s[k, r] = sk
                tc[k, r] = sk * (ck * cg - sk * sg) / (1.0 - sk * (sk * cg + ck * sg))
    else:
        t0 = s0 * (c0 * cg - s0 * sg) / (1.0 - s0 * (s0 * cg + c0 * sg))
        s[:m] = s0
        tc[:m] = t0
    if zrho > 0.0:
        fill_uniform(xi[:m], level, r0, STREAM_DENSITY, k0, k1)
        for k in range(m):
            for r in range(n_real):
                w[k, r] = 1.0 + zrho * xi[k, r]
    else:
        w[:m] = 1.0


@numba.njit(cache=True, nogil=True, error_model="numpy")
def _wall_ratios(rl, rr, xiw, level, s_l, s_r, tc_l, tc_r, r0, k0, k1, prm, wall, caps_w):
    delta, zdel, br = prm[5], prm[6], prm[4]
    n_real = rl.shape[0]
    if zdel > 0.0:
        fill_uniform(xiw, level, r0, STREAM_WALL_FRICTION, k0, k1)
    for r in range(n_real):
        dl = delta * (1.0 + zdel * xiw[0, r]) if zdel > 0.0 else delta
        dr = delta * (1.0 + zdel * xiw[1, r]) if zdel > 0.0 else delta
        a = _wall_ratio(s_l[r], dl, wall, br)
        b = _wall_ratio(s_r[r], dr, wall, br)
        if a > tc_l[r]:
            a = tc_l[r]
            caps_w[r] += 1.0
        if b > tc_r[r]:
            b = tc_r[r]
            caps_w[r] += 1.0
        rl[r] = a
        rr[r] = b


BLOCK = 128  # realizations marched together: the working set stays in the L2 cache


@numba.njit(cache=True, nogil=True, error_model="numpy")
def march_kernel(
    prm,
    nx,
    n_half,
    dy,
    theta,
    conservative,
    wall,
    init_c,
    init_b,
    keep,
    x_idx,
    out_xy,
    out_yy,
    out_xx,
    caps,
    caps_w,
    cfl_max,
    load,
    wall_shear,
    r0,
    k0,
    k1,
):
    """Advance realizations r0 .. r0+R-1 through n_half half steps, BLOCK at a time.

    prm = (phi, zeta_phi, zeta_rho, branch*2*gamma, branch, delta, zeta_delta); init_c,
    init_b the stresses of the nodes at y = 0 (the same for every realization). Returns
    (realization, half step, node) of the first non-finite value, or (-1, -1, -1).
    """
    n_real = caps.shape[0]
    for a in range(0, n_real, BLOCK):
        e = min(a + BLOCK, n_real)
        res = _march_block(
            prm,
            nx,
            n_half,
            dy,
            theta,
            conservative,
            wall,
            init_c,
            init_b,
            keep,
            x_idx,
            out_xy[:, :, a:e],
            out_yy[:, :, a:e],
            out_xx[:, :, a:e],
            caps[a:e],
            caps_w[a:e],
            cfl_max[a:e],
            load[:, a:e],
            wall_shear[:, :, a:e],
            r0 + a,
            k0,
            k1,
        )
        if res[0] >= 0:
            return res
    return -1, -1, -1


@numba.njit(cache=True, nogil=True, error_model="numpy")
def _march_block(
    prm,
    nx,
    n_half,
    dy,
    theta,
    conservative,
    wall,
    init_c,
    init_b,
    keep,
    x_idx,
    out_xy,
    out_yy,
    out_xx,
    caps,
    caps_w,
    cfl_max,
    load,
    wall_shear,
    r0,
    k0,
    k1,
):
    n_real = caps.shape[0]
    br = prm[4]
    per = wall == 2
    m_nodes = nx if per else nx + 1
    lam = dy * nx
    diag = load.shape[0] > 0
    mmax = nx + 1
    c = np.zeros((mmax, n_real))
    b = np.zeros((mmax, n_real))
    s = np.empty((mmax, n_real))
    w = np.empty((mmax, n_real))
    tc = np.empty((mmax, n_real))
    c2 = np.empty((mmax, n_real))
    b2 = np.empty((mmax, n_real))
    s2 = np.empty((mmax, n_real))
    w2 = np.empty((mmax, n_real))
    tc2 = np.empty((mmax, n_real))
    sc = np.zeros((mmax, n_real))
    sb = np.zeros((mmax, n_real))
    ch = np.empty((mmax, n_real))
    bh = np.empty((mmax, n_real))
    fa = np.empty((mmax, n_real))
    xi = np.empty((mmax, n_real))
    xiw = np.zeros((2, n_real))
    rl = np.empty(n_real)
    rr = np.empty(n_real)
    fl_a = np.empty(n_real)
    fl_c = np.empty(n_real)
    fr_a = np.empty(n_real)
    fr_c = np.empty(n_real)

    for k in range(m_nodes):
        c[k, :] = init_c[k]
        b[k, :] = init_b[k]
    _fill_level(s, w, tc, xi, m_nodes, 0, r0, k0, k1, prm)
    j_keep = 0
    if keep.shape[0] > 0 and keep[0] == 0:
        _store(
            0,
            0,
            c,
            b,
            s,
            tc,
            m_nodes,
            per,
            x_idx,
            out_xy,
            out_yy,
            out_xx,
            rl,
            rr,
            xiw,
            r0,
            k0,
            k1,
            prm,
            wall,
            caps_w,
            br,
        )
        j_keep = 1
    if diag:
        _load(load, 0, b, m_nodes, per, nx)

    on_nodes = True
    for n in range(n_half):
        m_src = m_nodes if on_nodes else nx
        m_dst = nx if (on_nodes or per) else nx + 1

        # slopes, realized CFL, predictor
        for k in range(m_src):
            km = k - 1 if k > 0 else (m_src - 1 if per else k)
            kp = k + 1 if k < m_src - 1 else (0 if per else k)
            edge = (not per) and (k == 0 or k == m_src - 1)
            for r in range(n_real):
                if theta > 0.0 and not edge:
                    dm = c[k, r] - c[km, r]
                    dp = c[kp, r] - c[k, r]
                    sc[k, r] = _minmod3(theta * dm, 0.5 * (dm + dp), theta * dp)
                    dm = b[k, r] - b[km, r]
                    dp = b[kp, r] - b[k, r]
                    sb[k, r] = _minmod3(theta * dm, 0.5 * (dm + dp), theta * dp)
                else:
                    sc[k, r] = 0.0
                    sb[k, r] = 0.0
        if conservative:
            for k in range(m_src):
                for r in range(n_real):
                    fa[k, r] = sigma_xx(c[k, r], b[k, r], s[k, r], br)
        for k in range(m_src):
            km = k - 1 if k > 0 else (m_src - 1 if per else k)
            kp = k + 1 if k < m_src - 1 else (0 if per else k)
            edge = (not per) and (k == 0 or k == m_src - 1)
            for r in range(n_real):
                t = _ratio(c[k, r], b[k, r])
                a_c, a_b = _jac(t, s[k, r], br)
                speed = 0.5 * (abs(a_c) + np.sqrt(a_c * a_c + 4.0 * a_b))
                cfl_max[r] = max(cfl_max[r], lam * speed)
                if conservative:
                    if theta > 0.0 and not edge:
                        dm = fa[k, r] - fa[km, r]
                        dp = fa[kp, r] - fa[k, r]
                        sfa = _minmod3(theta * dm, 0.5 * (dm + dp), theta * dp)
                    else:
                        sfa = 0.0
                else:
                    sfa = a_c * sc[k, r] + a_b * sb[k, r]
                chk = c[k, r] - 0.5 * lam * sfa
                bhk = b[k, r] - 0.5 * lam * sc[k, r] + 0.5 * dy * w[k, r]
                chk, _ = _cap(chk, bhk, tc[k, r])
                ch[k, r] = chk
                bh[k, r] = bhk
        if conservative:
            for k in range(m_src):
                for r in range(n_real):
                    fa[k, r] = sigma_xx(ch[k, r], bh[k, r], s[k, r], br)

        if not per:
            _wall_ratios(
                rl,
                rr,
                xiw,
                n,
                s[0],
                s[m_src - 1],
                tc[0],
                tc[m_src - 1],
                r0,
                k0,
                k1,
                prm,
                wall,
                caps_w,
            )
            for r in range(n_real):
                cl, bl = _wall_state(ch[0, r], bh[0, r], s[0, r], rl[r], -1.0, br)
                cr, brr = _wall_state(
                    ch[m_src - 1, r], bh[m_src - 1, r], s[m_src - 1, r], rr[r], 1.0, br
                )
                fl_a[r] = sigma_xx(cl, bl, s[0, r], br)
                fl_c[r] = cl
                fr_a[r] = sigma_xx(cr, brr, s[m_src - 1, r], br)
                fr_c[r] = cr
                if diag:
                    wall_shear[n, 0, r] = cl
                    wall_shear[n, 1, r] = cr

        _fill_level(s2, w2, tc2, xi, m_dst, n + 1, r0, k0, k1, prm)

        # corrector
        for j in range(m_dst):
            if per:
                il = (j - (0 if on_nodes else 1)) % m_src
                ir = (il + 1) % m_src
                kind = 0
            elif on_nodes:
                il, ir = j, j + 1
                kind = 1 if j == 0 else (2 if j == m_dst - 1 else 0)
            else:
                il, ir = j - 1, j
                kind = 3 if j == 0 else (4 if j == m_dst - 1 else 0)
            for r in range(n_real):
                fal = 0.0
                far = 0.0
                if kind == 0 or kind == 1 or kind == 2:
                    if kind == 1:
                        # cell next to the left wall: the half cell il=0 enters whole
                        rc = 0.5 * (c[il, r] + (c[ir, r] - 0.25 * sc[ir, r]))
                        rb = 0.5 * (b[il, r] + (b[ir, r] - 0.25 * sb[ir, r]))
                    elif kind == 2:
                        rc = 0.5 * ((c[il, r] + 0.25 * sc[il, r]) + c[ir, r])
                        rb = 0.5 * ((b[il, r] + 0.25 * sb[il, r]) + b[ir, r])
                    else:
                        rc = 0.5 * ((c[il, r] + 0.25 * sc[il, r]) + (c[ir, r] - 0.25 * sc[ir, r]))
                        rb = 0.5 * ((b[il, r] + 0.25 * sb[il, r]) + (b[ir, r] - 0.25 * sb[ir, r]))
                    if conservative:
                        fal = fa[il, r]
                        far = fa[ir, r]
                    else:
                        se, tce = s2[j, r], tc2[j, r]
                        if kind != 1:
                            cl_, _ = _cap(ch[il, r], bh[il, r], tce)
                            fal = sigma_xx(cl_, bh[il, r], se, br)
                        if kind != 2:
                            cr_, _ = _cap(ch[ir, r], bh[ir, r], tce)
                            far = sigma_xx(cr_, bh[ir, r], se, br)
                    fcl = ch[il, r]
                    fcr = ch[ir, r]
                    if kind == 1:
                        fal = fl_a[r]
                        fcl = fl_c[r]
                    elif kind == 2:
                        far = fr_a[r]
                        fcr = fr_c[r]
                    cn = rc - lam * (far - fal)
                    bn = rb - lam * (fcr - fcl) + dy * w2[j, r]
                elif kind == 3:
                    k = ir
                    if conservative:
                        fin = fa[k, r]
                    else:
                        cc_, _ = _cap(ch[k, r], bh[k, r], tc2[j, r])
                        fin = sigma_xx(cc_, bh[k, r], s2[j, r], br)
                    cn = (c[k, r] - 0.25 * sc[k, r]) - 2.0 * lam * (fin - fl_a[r])
                    bn = (
                        (b[k, r] - 0.25 * sb[k, r])
                        - 2.0 * lam * (ch[k, r] - fl_c[r])
                        + dy * w2[j, r]
                    )
                else:
                    k = il
                    if conservative:
                        fin = fa[k, r]
                    else:
                        cc_, _ = _cap(ch[k, r], bh[k, r], tc2[j, r])
                        fin = sigma_xx(cc_, bh[k, r], s2[j, r], br)
                    cn = (c[k, r] + 0.25 * sc[k, r]) - 2.0 * lam * (fr_a[r] - fin)
                    bn = (
                        (b[k, r] + 0.25 * sb[k, r])
                        - 2.0 * lam * (fr_c[r] - ch[k, r])
                        + dy * w2[j, r]
                    )
                cn, hit = _cap(cn, bn, tc2[j, r])
                caps[r] += hit
                c2[j, r] = cn
                b2[j, r] = bn
        # stop at the first non-finite value, saying where
        for j in range(m_dst):
            ok = True
            for r in range(n_real):
                ok &= np.isfinite(c2[j, r]) and np.isfinite(b2[j, r])
            if not ok:
                for r in range(n_real):
                    if not (np.isfinite(c2[j, r]) and np.isfinite(b2[j, r])):
                        return r0 + r, n + 1, j
        c, c2 = c2, c
        b, b2 = b2, b
        s, s2 = s2, s
        w, w2 = w2, w
        tc, tc2 = tc2, tc
        on_nodes = not on_nodes
        if diag:
            _load(load, n + 1, b, m_dst, per, nx)
        if on_nodes and j_keep < keep.shape[0] and keep[j_keep] == n + 1:
            _store(
                j_keep,
                n + 1,
                c,
                b,
                s,
                tc,
                m_nodes,
                per,
                x_idx,
                out_xy,
                out_yy,
                out_xx,
                rl,
                rr,
                xiw,
                r0,
                k0,
                k1,
                prm,
                wall,
                caps_w,
                br,
            )
            j_keep += 1
    return -1, -1, -1


@numba.njit(cache=True, nogil=True, error_model="numpy")
def _load(load, lev, b, m, per, nx):
    n_real = load.shape[1]
    dx = 1.0 / nx
    for r in range(n_real):
        tot = 0.0
        for k in range(m):
            wk = 0.5 if (not per and m == nx + 1 and (k == 0 or k == m - 1)) else 1.0
            tot += wk * b[k, r]
        load[lev, r] = tot * dx


@numba.njit(cache=True, nogil=True, error_model="numpy")
def _store(
    j,
    lev,
    c,
    b,
    s,
    tc,
    m_nodes,
    per,
    x_idx,
    out_xy,
    out_yy,
    out_xx,
    rl,
    rr,
    xiw,
    r0,
    k0,
    k1,
    prm,
    wall,
    caps_w,
    br,
):
    n_real = c.shape[1]
    if not per:
        dummy = np.zeros(n_real)
        _wall_ratios(
            rl,
            rr,
            xiw,
            lev,
            s[0],
            s[m_nodes - 1],
            tc[0],
            tc[m_nodes - 1],
            r0,
            k0,
            k1,
            prm,
            wall,
            dummy,
        )
    for q in range(x_idx.shape[0]):
        k = x_idx[q]
        if per and k == m_nodes:
            k = 0
        for r in range(n_real):
            cc, bb = c[k, r], b[k, r]
            if not per and k == 0:
                cc, bb = _wall_state(cc, bb, s[k, r], rl[r], -1.0, br)
            elif not per and k == m_nodes - 1:
                cc, bb = _wall_state(cc, bb, s[k, r], rr[r], 1.0, br)
            if out_xy.shape[0] > 0:
                out_xy[j, q, r] = cc
            if out_yy.shape[0] > 0:
                out_yy[j, q, r] = bb
            if out_xx.shape[0] > 0:
                out_xx[j, q, r] = sigma_xx(cc, bb, s[k, r], br)
