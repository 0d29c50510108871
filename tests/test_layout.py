"""The nodes-innermost kernel for few realizations (pipeline.equilibrium.kernel_nodes) is
the realization-innermost kernel in another memory order: the same numbers, bit for bit,
for every wall, coupling, limiter and random effect, and it is the one the solver picks for
small ensembles."""

import itertools

import numpy as np
import pytest

from pipeline.equilibrium import kernel_nodes
from pipeline.equilibrium.problem import build_problem
from pipeline.equilibrium.solver import march

FIELDS = ("sigma_xx", "sigma_xy", "sigma_yy", "phi_field", "rho_field", "delta_field")
EFFECTS = {
    "deterministic": {},
    "node-wise": {"zeta_phi": 0.1, "zeta_delta": 0.1, "zeta_rho": 0.1},
    "correlated": {
        "zeta_phi": 0.1,
        "zeta_delta": 0.1,
        "zeta_rho": 0.1,
        "ell_phi": (0.2, 0.3),
        "ell_delta": 0.25,
        "ell_rho": (0.1, 0.1),
    },
}


def both(p, realizations, **kw):
    nodes = np.arange(p.nx if p.periodic else p.nx + 1)
    levels = np.arange(0, p.n_half + 1, 2)
    run = {
        layout: march(p, realizations, 7, levels, nodes, FIELDS, diagnostics=True, layout=layout)
        for layout in ("nodes", "realizations")
    }
    return run["nodes"], run["realizations"]


@pytest.mark.parametrize(
    "wall,coupling,effects",
    list(itertools.product(["coulomb", "paper", "periodic"], ["coefficient", "conservative"],
                           EFFECTS)),
)  # fmt: skip
def test_both_layouts_give_the_same_numbers_bit_for_bit(wall, coupling, effects):
    p = build_problem(30, 15, wall=wall, coupling=coupling, dx=0.1, depth=1.5, **EFFECTS[effects])
    # five realizations from 3: not a block boundary, and unequal random streams
    nodes, real = both(p, range(3, 8))
    assert nodes.keys() == real.keys()
    for key in real:
        np.testing.assert_array_equal(nodes[key], real[key], err_msg=key)
    if effects != "deterministic":  # the check compares realizations that differ
        assert np.ptp(real["sigma_yy"][-1, p.nx // 2]) > 0


@pytest.mark.parametrize("limiter,scheme", [("mc", "nt"), ("gminmod", "nt"), ("minmod", "lxf")])
def test_both_layouts_agree_for_every_limiter(limiter, scheme):
    p = build_problem(
        30, 15, wall="coulomb", dx=0.1, depth=1.5, limiter=limiter, scheme=scheme, zeta_phi=0.1
    )
    nodes, real = both(p, range(2))
    for key in real:
        np.testing.assert_array_equal(nodes[key], real[key], err_msg=key)


def test_more_realizations_than_a_node_block_are_the_same_numbers():
    # the node layout marches NODE_BLOCK realizations at a time; a run that spans blocks
    p = build_problem(30, 15, wall="paper", dx=0.1, depth=1.0, zeta_phi=0.1, zeta_delta=0.1)
    n = kernel_nodes.NODE_BLOCK + 3
    nodes, real = both(p, range(n))
    for key in real:
        np.testing.assert_array_equal(nodes[key], real[key], err_msg=key)


def test_the_solver_picks_the_node_layout_below_the_crossover(monkeypatch):
    p = build_problem(30, 15, dx=0.1, depth=0.5)
    from pipeline.equilibrium import solver

    calls = []
    real = solver.march_nodes

    def spy(*a):
        calls.append(a[-1].caps.shape[0])  # caps: one per realization
        return real(*a)

    monkeypatch.setattr(solver, "march_nodes", spy)
    for n in (1, kernel_nodes.NODES_UP_TO, kernel_nodes.NODES_UP_TO + 1):
        march(p, range(n), 0, np.array([p.n_half]), np.array([5]), ("sigma_yy",))
    assert calls == [1, kernel_nodes.NODES_UP_TO]


def test_an_unknown_layout_is_refused():
    p = build_problem(30, 15, dx=0.1, depth=0.5)
    with pytest.raises(ValueError, match="layout = 'columns': must be 'nodes' or 'realizations'"):
        march(p, range(1), 0, np.array([2]), np.array([5]), ("sigma_yy",), layout="columns")


@pytest.mark.parametrize(
    "shape,dtype",
    [
        ((1159, 1, 1024), np.float64),  # the centreline at every level
        ((70, 51, 256), np.float32),  # a full field, float32 kernel
        ((7, 3, 1), np.float64),  # one realization
        ((5, 200), np.float64),  # the SDE's (level, realization)
        ((1, 1, 3), np.float64),
    ],
)
def test_the_realization_first_copy_is_the_transposed_array(shape, dtype):
    # labelling copies the kernels' realization-innermost arrays in cache-sized strips
    from pipeline.models.base import realization_first

    a = np.random.default_rng(0).random(shape).astype(dtype)
    out = realization_first(a)
    assert out.flags.c_contiguous and out.dtype == dtype
    np.testing.assert_array_equal(out, np.moveaxis(a, -1, 0))
