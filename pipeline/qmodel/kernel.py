"""The q-model march, batched over realizations (numba; realizations innermost, the SIMD axis).

Each layer: its sites' own weights (1, or 1 + zeta u), then every site of the layer above
passes its weight on in fractions q (:mod:`.problem` says where). Random numbers come from
the project's Philox streams with counter (layer, index, realization, stream), so a
realization is the same numbers whatever block it runs in:

- uniform q, N = 2: q = (u, 1 - u), one 32-bit word a site, four sites a Philox block;
- uniform q, N = 3: q_k = E_k / (E_1 + E_2 + E_3), E_k = -log u_k (Dirichlet(1, 1, 1));
- Dirichlet(alpha): q_k = G_k / sum G, G_k ~ Gamma(alpha) by Marsaglia and Tsang (2000),
  one Philox block an attempt (a Box-Muller normal, the acceptance uniform; for alpha < 1
  the boost U^(1/alpha) from the block's fourth word);
- fixed q = 1/N draws nothing, and a scene without the density effect draws no weight.
"""

from __future__ import annotations

import numba
import numpy as np

from ..streams import centered_uniform, philox4x32
from ..vecmath import log_unit
from .problem import DIRICHLET, FIXED, MAX_ATTEMPTS, STREAM_DENSITY, STREAM_Q, UNIFORM

_jit = numba.njit(cache=True, nogil=True, error_model="numpy")


@numba.njit(inline="always", cache=True)
def _unit(x):
    """uint32 -> a uniform number in (0, 1): (k + 1/2) 2^-32."""
    return centered_uniform(x) + 0.5


@_jit
def _fill_words(u, n_rows, layer, r0, stream, k0, k1):
    """u[i, r] = a uniform in (0, 1) for the rows 0 <= i < n_rows, four rows a Philox block
    (counter (layer, i // 4, realization, stream))."""
    n_real = u.shape[1]
    for b in range((n_rows + 3) // 4):
        i = 4 * b
        m = min(4, n_rows - i)
        for r in range(n_real):
            x0, x1, x2, x3 = philox4x32(layer, b, r0 + r, stream, k0, k1)
            u[i, r] = _unit(x0)
            if m > 1:
                u[i + 1, r] = _unit(x1)
            if m > 2:
                u[i + 2, r] = _unit(x2)
            if m > 3:
                u[i + 3, r] = _unit(x3)


@numba.njit(cache=True)
def _gamma(alpha, layer, site, realization, stream, k0, k1, log_scale):
    """One Gamma(alpha) variate (its logarithm with ``log_scale``), or NaN if MAX_ATTEMPTS
    attempts were all rejected. For alpha < 1 the boost U^(1/alpha) underflows to 0 for
    small alpha (at alpha 1e-3 whenever U < 0.5): its logarithm log U / alpha does not."""
    a = alpha + 1.0 if alpha < 1.0 else alpha
    d = a - 1.0 / 3.0
    c = 1.0 / np.sqrt(9.0 * d)
    for k in range(MAX_ATTEMPTS):
        x0, x1, x2, x3 = philox4x32(layer, site, realization, stream + k, k0, k1)
        z = np.sqrt(-2.0 * np.log(_unit(x0))) * np.cos(6.283185307179586 * _unit(x1))
        t = 1.0 + c * z
        if t <= 0.0:
            continue
        v = t * t * t
        if np.log(_unit(x2)) < 0.5 * z * z + d - d * v + d * np.log(v):
            if log_scale:
                lg = np.log(d * v)
                if alpha < 1.0:
                    lg += np.log(_unit(x3)) / alpha
                return lg
            g = d * v
            if alpha < 1.0:
                g *= _unit(x3) ** (1.0 / alpha)
            return g
    return np.nan


@_jit
def _fractions(q, p, layer, r0, k0, k1, scratch):
    """q[j * N + k, r]: the fraction site j of ``layer`` passes to its k-th neighbour."""
    n, width = p[2], p[0]
    dist, alpha = p[3], p[4]
    n_real = q.shape[1]
    if dist == FIXED:
        q[: width * n, :] = 1.0 / n
        return
    # uniform q on the staggered lattice (N = 2) never comes here: _march passes it on
    # straight from its uniforms (_pass_on_uniform2)
    if dist == UNIFORM:  # N = 3: normalized exponentials
        _fill_words(scratch, width * n, layer, r0, STREAM_Q, k0, k1)
        for j in range(width):
            for r in range(n_real):
                e0 = -log_unit(scratch[n * j, r])
                e1 = -log_unit(scratch[n * j + 1, r])
                e2 = -log_unit(scratch[n * j + 2, r])
                inv = 1.0 / (e0 + e1 + e2)
                q[n * j, r] = e0 * inv
                q[n * j + 1, r] = e1 * inv
                q[n * j + 2, r] = e2 * inv
        return
    if dist == DIRICHLET:
        for j in range(width):
            for r in range(n_real):
                total = 0.0
                for k in range(n):
                    s = STREAM_Q + MAX_ATTEMPTS * k
                    g = _gamma(alpha, layer, j, r0 + r, s, k0, k1, False)
                    q[n * j + k, r] = g
                    total += g
                # a sum this small (every boost underflowed: 0/0) loses its digits
                if total < 1e-290:
                    # the same draws (counter-based), normalized from their logarithms
                    top = -np.inf
                    for k in range(n):
                        s = STREAM_Q + MAX_ATTEMPTS * k
                        lg = _gamma(alpha, layer, j, r0 + r, s, k0, k1, True)
                        q[n * j + k, r] = lg
                        top = max(top, lg)
                    total = 0.0
                    for k in range(n):
                        q[n * j + k, r] = np.exp(q[n * j + k, r] - top)
                        total += q[n * j + k, r]
                for k in range(n):
                    q[n * j + k, r] /= total


@_jit
def _own_weights(w, p, layer, r0, k0, k1, scratch):
    """w[i, r] = the own weight of site i of ``layer``: 1, or 1 + zeta u."""
    width, zeta = p[0], p[7]
    n_real = w.shape[1]
    if zeta > 0.0:
        _fill_words(scratch, width, layer, r0, STREAM_DENSITY, k0, k1)
        for i in range(width):
            for r in range(n_real):
                w[i, r] = 1.0 + zeta * (scratch[i, r] - 0.5)
    else:
        w[:width, :] = 1.0


@_jit
def _pass_on(w_new, wall, w_old, q, p, parent):
    """Add what each site j of the parent layer passes to the layer below into w_new (the
    part a wall carries into wall[0] (left) and wall[1] (right))."""
    width, n, periodic, transfer = p[0], p[2], p[5], p[6]
    n_real = w_new.shape[1]
    for j in range(width):
        for k in range(n):
            if n == 3:
                t = j - 1 + k
            else:
                # the stagger: j, j + 1 below an even layer; j - 1, j below an odd one
                t = j + k - (parent % 2)
            row = n * j + k
            if periodic:
                t = t % width
                for r in range(n_real):
                    w_new[t, r] += q[row, r] * w_old[j, r]
            elif 0 <= t < width:
                for r in range(n_real):
                    w_new[t, r] += q[row, r] * w_old[j, r]
            else:
                side = 0 if t < 0 else 1
                edge = 0 if t < 0 else width - 1
                keep = 1.0 - transfer
                for r in range(n_real):
                    part = q[row, r] * w_old[j, r]
                    wall[side, r] += transfer * part
                    w_new[edge, r] += keep * part


@_jit
def _pass_on_uniform2(w_new, wall, w_old, u, p, parent):
    """_pass_on for uniform q on the staggered lattice, q = (u, 1 - u) read from the
    uniforms u directly (no fractions array: one pass less over the layer)."""
    width, periodic, transfer = p[0], p[5], p[6]
    n_real = w_new.shape[1]
    shift = parent % 2
    keep = 1.0 - transfer
    for j in range(width):
        t0 = j - shift
        t1 = t0 + 1
        if periodic or (0 <= t0 and t1 < width):
            t0, t1 = t0 % width, t1 % width
            for r in range(n_real):
                a = u[j, r] * w_old[j, r]
                w_new[t0, r] += a
                w_new[t1, r] += w_old[j, r] - a
        elif t0 < 0:  # the left wall takes a part of the first share
            for r in range(n_real):
                a = u[j, r] * w_old[j, r]
                wall[0, r] += transfer * a
                w_new[0, r] += keep * a
                w_new[t1, r] += w_old[j, r] - a
        else:  # t1 == width: the right wall takes a part of the second share
            for r in range(n_real):
                a = u[j, r] * w_old[j, r]
                b = w_old[j, r] - a
                w_new[t0, r] += a
                wall[1, r] += transfer * b
                w_new[width - 1, r] += keep * b


# realizations a sub-block marches together: its working rows stay in the L2 cache
BLOCK_BYTES = 2**19


@numba.njit(cache=True)
def block_size(width, neighbours):
    """Realizations of a sub-block: a power of two from 8 to 512 whose rows fit BLOCK_BYTES."""
    b = 512
    while b > 8 and b * (2 + 2 * neighbours) * width * 8 > BLOCK_BYTES:
        b //= 2
    return b


@_jit
def march(p, keep, x_idx, r0, k0, k1, out_w, out_wall):
    """:func:`_march` for every sub-block of :func:`block_size` realizations (the same
    numbers: a realization's draws do not depend on its block)."""
    n_real = out_w.shape[2]
    b = block_size(p[0], p[2])
    for a in range(0, n_real, b):
        e = min(a + b, n_real)
        res = _march(p, keep, x_idx, r0 + a, k0, k1, out_w[:, :, a:e], out_wall[:, :, a:e])
        if res[0] >= 0:
            return res
    return -1, -1, -1


@_jit
def _march(p, keep, x_idx, r0, k0, k1, out_w, out_wall):
    """March realizations r0 .. r0 + R - 1 down the layers 1 .. D of the problem
    p = (width, depth, neighbours, distribution, alpha, periodic, transfer, zeta).

    keep : (n_keep,) int, ascending layers (1 ... D) to store; x_idx : (n_x,) the sites.
    out_w : (n_keep, n_x, R) the weights; out_wall : (n_keep, 2, R), or (0, 2, R), the load
    the left and right wall carry from the layer above into the kept layer.
    Returns (realization, layer, site) of the first non-finite weight, or (-1, -1, -1).
    """
    width, depth, n = p[0], p[1], p[2]
    n_real = out_w.shape[2]
    w_old = np.zeros((width, n_real))
    w_new = np.empty((width, n_real))
    q = np.empty((width * n, n_real))
    scratch = np.empty((width * n, n_real))
    wall = np.zeros((2, n_real))
    uniform2 = p[3] == UNIFORM and n == 2
    j_keep = 0
    for layer in range(1, depth + 1):
        _own_weights(w_new, p, layer, r0, k0, k1, scratch)
        wall[:, :] = 0.0
        if layer > 1 and uniform2:  # w(0, .) = 0: the first layer holds its own weight
            _fill_words(scratch, width, layer - 1, r0, STREAM_Q, k0, k1)
            _pass_on_uniform2(w_new, wall, w_old, scratch, p, layer - 1)
        elif layer > 1:
            _fractions(q, p, layer - 1, r0, k0, k1, scratch)
            _pass_on(w_new, wall, w_old, q, p, layer - 1)
        if j_keep < keep.shape[0] and keep[j_keep] == layer:
            for iq in range(x_idx.shape[0]):
                for r in range(n_real):
                    out_w[j_keep, iq, r] = w_new[x_idx[iq], r]
            if out_wall.shape[0] > 0:
                for r in range(n_real):
                    out_wall[j_keep, 0, r] = wall[0, r]
                    out_wall[j_keep, 1, r] = wall[1, r]
            j_keep += 1
        if p[3] == DIRICHLET:  # the only draws that can fail (a rejected gamma is NaN)
            for i in range(width):
                for r in range(n_real):
                    if not np.isfinite(w_new[i, r]):
                        return r0 + r, layer, i
        w_old, w_new = w_new, w_old
    return -1, -1, -1
