"""Compile the kernels the IR guard does not into numba's on-disk cache, before the suite's
workers start (tests/conftest.py runs it beside tests/support/kernel_ir.py, which compiles the
equilibrium kernels): two xdist workers that both meet a cold kernel would each compile it,
minutes each.

    python tests/support/warm_kernels.py

Nothing here is asserted; it runs small problems of the Janssen ensembles and the q-model in
both precisions (and the equilibrium kernels too with ``--all``). Not the round bin's
march: the IR guard reads every march's IR, inner functions included, and a march loaded
from the cache has none; the one worker that runs tests/test_round.py compiles it while the
other runs the rest.
"""

from __future__ import annotations

import sys

import numpy as np


def equilibrium(precision: str) -> None:
    from pipeline.equilibrium.problem import build_problem
    from pipeline.equilibrium.solver import march

    kw = dict(dx=0.1, depth=0.3, zeta_phi=0.1, zeta_delta=0.1, zeta_rho=0.1, precision=precision)
    for fields in ({}, {"ell_phi": (0.1, 0.1), "ell_delta": 0.1, "ell_rho": (0.1, 0.1)}):
        p = build_problem(30, 15, **kw, **fields)
        levels, nodes = np.array([0, p.n_half - p.n_half % 2]), np.array([0, p.nx // 2])
        for n in (1, 64):  # the nodes layout and the realizations layout
            march(p, range(n), 1, levels, nodes, ("sigma_yy",), diagnostics=n == 64)


def round_bin(precision: str) -> None:
    """The round bin's march (kernel.march_block with a kernel.Round): one compile a
    precision."""
    from pipeline.equilibrium.problem import build_problem
    from pipeline.equilibrium.solver import march

    p = build_problem(30, 15, dx=0.1, depth=0.3, zeta_phi=0.1, precision=precision,
                      geometry="axisymmetric")  # fmt: skip
    march(p, range(2), 1, np.array([0, p.n_half - p.n_half % 2]), np.array([0, p.nx // 2]),
          ("sigma_yy",), diagnostics=True)  # fmt: skip


def janssen(precision: str) -> None:
    from pipeline.janssen.ou import OuProblem, simulate_ou
    from pipeline.janssen.sde import SdeProblem, simulate

    for scheme in ("euler", "milstein"):
        simulate(SdeProblem(1.0, 0.3, 0.1), 0.01, 10, range(8), 1, scheme, precision=precision)
    simulate_ou(OuProblem(1.0, 0.3, 0.1), 0.01, 10, range(8), 1, precision=precision)


def qmodel() -> None:
    from pipeline.point import resolve
    from pipeline.runs import run
    from pipeline.scene import validate

    run(resolve(validate({"name": "warm", "model": "qmodel", "lattice": {"width": 8, "depth": 8},
                  "ensemble": {"realizations": 4}})))  # fmt: skip


if __name__ == "__main__":
    for precision in ("float64", "float32"):
        if "--all" in sys.argv:
            equilibrium(precision)
            round_bin(precision)
        janssen(precision)
    try:
        qmodel()
    except Exception as exc:  # a warm-up only: the tests say what is wrong
        print(f"qmodel warm-up skipped: {exc}", file=sys.stderr)
