"""The solver of the equilibrium problem: one block of realizations marched by the kernel.

PyClaw's split: :mod:`.problem` is the discrete problem (what is solved), :mod:`.kernel`
advances the state (how), and this module runs the kernel over one contiguous block of
realizations to the requested levels and nodes, turning its failure code into an error that
says where. Labelling and chunking are the controller's (:mod:`pipeline.models.equilibrium`,
:mod:`pipeline.runs`); nothing here imports them.
"""

from __future__ import annotations

import numpy as np

from ..errors import NonFiniteStressError
from ..streams import split_seed
from . import geometry as geo
from . import kernel, kernel_nodes
from .effects import CELLS, EFFECTS, OUTPUTS, WALLS
from .fields import ar1, bridge_coefficients
from .march import march_nodes, march_realizations
from .pointwise import WALL_KINDS
from .problem import BinProblem


def node_positions(p: BinProblem) -> np.ndarray:
    return -0.5 + np.arange(p.nx + 1) / p.nx


def kept_levels(p: BinProblem, y_every: int = 1, y: tuple[float, ...] | None = None):
    """Half-step indices (even: node levels) the output keeps."""
    if y is not None:
        lv = 2 * np.rint(np.asarray(y) / (2 * p.dy)).astype(np.int64)
        return np.unique(np.clip(lv, 0, p.n_half))
    return np.arange(0, p.n_half + 1, 2 * y_every, dtype=np.int64)


def kept_nodes(p: BinProblem, x="all") -> np.ndarray:
    if isinstance(x, str):
        return np.arange(p.nx + 1, dtype=np.int64)
    return np.unique(np.rint((np.asarray(x) + 0.5) * p.nx).astype(np.int64))


FIELD_OUTPUTS = OUTPUTS


def correlation(p: BinProblem) -> kernel.Correlation:
    """The kernel's view of the correlated fields (one entry per effect of
    :data:`.effects.EFFECTS`): whether each is a field, and its AR(1) coefficients between
    half-node points (dx/2) across and between half levels (dy) down."""

    def pair(h, ell):
        return ar1(h, ell) if ell > 0 else (0.0, 1.0)

    kw = {}
    for e in EFFECTS:
        ell = getattr(p, f"ell_{e.symbol}")
        ell_x, ell_y = ell if e.axes == "xy" else (0.0, ell)
        kw[e.symbol] = (ell_x if e.axes == "xy" else ell_y) > 0
        if "x" in e.axes:
            # a cell field: node levels every 2 dy and the bridge between (fields.py)
            kw[f"{e.symbol}_x"] = pair(0.5 * p.dx, ell_x)
            kw[f"{e.symbol}_c"] = pair(p.dx, ell_x)
            node, br = bridge_coefficients(p.dy, ell_y) if ell_y > 0 else ((0.0, 1.0),) * 2
            kw[f"{e.symbol}_y"], kw[f"{e.symbol}_b"] = node, br
        else:
            kw[f"{e.symbol}_y"] = pair(p.dy, ell_y)
    return kernel.Correlation(**kw)


def march(
    p: BinProblem,
    realizations: range,
    seed: int,
    levels: np.ndarray,
    nodes: np.ndarray,
    fields=("sigma_xx", "sigma_xy", "sigma_yy"),
    diagnostics: bool = False,
    initial: tuple[np.ndarray, np.ndarray] | None = None,
    layout: str | None = None,
) -> dict[str, np.ndarray]:
    """Run the kernel for one contiguous block of realizations.

    Returns arrays with the realization axis last: fields (n_levels, n_nodes, R) (of
    ``delta_field``: (n_levels, 2, R), the left and right wall; angles in degrees), counters
    (R,), and with ``diagnostics`` the load per half step (n_half + 1, R) and the wall shear of
    the wall fluxes (n_half, 2, R). ``initial`` = (sigma_xy, sigma_yy) at the nodes of y = 0
    replaces the uniform surcharge (for constructed test problems). ``layout``: 'nodes'
    (one realization at a time, nodes innermost: :mod:`.kernel_nodes`) or 'realizations'
    (:mod:`.kernel`); by default 'nodes' up to ``kernel_nodes.NODES_UP_TO`` realizations.
    Both give the same numbers.
    """
    m_nodes = p.nx if p.periodic else p.nx + 1
    ft = np.dtype(p.precision)  # the kernel computes in the state's type
    real = ft.type
    asked = tuple(fields)
    if "sigma_tt" in asked:
        # s_tt = (a + b)(1 + br sin phi)/2 at the kept nodes, from what the kernel stores
        extra = ("sigma_xx", "sigma_yy") + (("phi_field",) if p.zeta_phi > 0 else ())
        fields = tuple(f for f in asked if f != "sigma_tt") + tuple(
            f for f in extra if f not in asked
        )
    if initial is None:
        initial = (np.zeros(m_nodes), np.full(m_nodes, float(p.surcharge)))
    n_real = len(realizations)
    shape = (len(levels), len(nodes), n_real)
    empty = np.empty((0, len(nodes), n_real), ft)
    # written whole by the kernel
    out = {
        f: (np.empty(shape, ft) if f in fields else empty)
        for f in ("sigma_xx", "sigma_xy", "sigma_yy")
    }
    # the cell effects' values in one array, a row each in table order; the wall's apart
    want_f = any(e.output in fields for e in CELLS)
    out_f = np.empty((len(CELLS), *shape) if want_f else (0, *shape), ft)
    # NaN where no wall is (periodic): never uninitialized memory
    (wall_effect,) = WALLS
    want_w = wall_effect.output in fields
    out_fw = np.full((len(levels) if want_w else 0, 2, n_real), np.nan, ft)
    # counters and the load integral in float64 whatever the precision
    caps, caps_w, cfl = np.zeros(n_real), np.zeros(n_real), np.zeros(n_real, ft)
    load = np.empty((p.n_half + 1, n_real)) if diagnostics else np.empty((0, n_real))
    shear = np.zeros((p.n_half, 2, n_real)) if diagnostics else np.empty((0, 2, n_real))
    prm = kernel.Physics(
        phi=real(p.phi),
        zeta_phi=real(p.zeta_phi),
        zeta_rho=real(p.zeta_rho),
        g2=real(p.branch * 2 * p.gamma),
        branch=real(p.branch),
        delta=real(p.delta),
        zeta_delta=real(p.zeta_delta),
    )
    grid = kernel.Grid(
        nx=p.nx,
        n_half=p.n_half,
        dy=real(p.dy),
        theta=real(p.theta),
        conservative=p.conservative,
        wall=WALL_KINDS[p.wall],
    )
    k0, k1 = split_seed(seed)
    if layout is None:
        layout = "nodes" if n_real <= kernel_nodes.NODES_UP_TO else "realizations"
    if layout not in ("nodes", "realizations"):
        raise ValueError(f"layout = {layout!r}: must be 'nodes' or 'realizations'")
    setup = kernel.Setup(
        np.ascontiguousarray(initial[0], dtype=ft),
        np.ascontiguousarray(initial[1], dtype=ft),
        np.ascontiguousarray(levels, dtype=np.int64),
        np.ascontiguousarray(nodes, dtype=np.int64),
    )
    round_rows = None  # the plane slot
    if p.round:
        corr, pred, wts = geo.kernel_coefficients(p.nx)
        round_rows = kernel.Round(
            np.ascontiguousarray(corr, ft), np.ascontiguousarray(pred, ft), wts
        )
    outputs = kernel.Outputs(
        out["sigma_xy"], out["sigma_yy"], out["sigma_xx"], out_f, out_fw, caps, caps_w, cfl,
        load, shear,
    )  # fmt: skip
    run = march_nodes if layout == "nodes" else march_realizations
    cor = correlation(p)
    r_bad, n_bad, j_bad = run(
        prm,
        cor if cor.phi or cor.rho or cor.delta else None,  # None: no field code compiled
        round_rows,  # None: no round-bin code compiled
        grid,
        kernel.Streams(realizations.start, k0, k1),
        setup,
        outputs,
    )
    if r_bad >= 0:
        grid = "node" if n_bad % 2 == 0 else "cell"
        raise NonFiniteStressError(
            f"non-finite stress in realization {r_bad} at depth y = {n_bad * p.dy:.6g} "
            f"(half step {n_bad}), {grid} {j_bad}"
        )
    if want_f:
        for row, e in enumerate(CELLS):
            out[e.output] = np.degrees(out_f[row]) if e.angle else out_f[row]
    if want_w:
        out[wall_effect.output] = np.degrees(out_fw) if wall_effect.angle else out_fw
    if "sigma_tt" in asked:
        s = np.sin(np.radians(out["phi_field"])) if p.zeta_phi > 0 else np.sin(real(p.phi))
        out["sigma_tt"] = (
            real(0.5) * (out["sigma_xx"] + out["sigma_yy"]) * (real(1.0) + real(p.branch) * s)
        ).astype(ft)
    res = {f: out[f] for f in asked}
    res.update(caps=caps, wall_caps=caps_w, cfl_max=cfl)
    if diagnostics:
        res.update(load=load, wall_shear=shear)
    return res
