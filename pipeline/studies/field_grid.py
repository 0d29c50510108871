"""Grid convergence of the fluctuation amplitude with correlated random friction.

    binstress study field-grid [-o data/benchmarks/field_grid.nc] [--realizations N]

The counterpart of :mod:`.noise_grid` for friction that is a random field with correlation
length ell (pipeline.equilibrium.fields) instead of a new value per node per level: the
same amplitude (std over 20 < y < 50 of the centreline sigma_yy normalized by its ensemble
mean, per realization; mean and standard error over realizations), phi 30 / delta 15,
zeta 0.1 on internal and wall friction, both wall readings, cfl 0.45, nx = 12 ... 192, for
ell = 0.05, 0.1, 0.25. The field is a property of the continuum, so the amplitude must
converge as dx -> 0 where the node-wise noise's does not. Writes NetCDF.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from ..equilibrium.problem import build_problem
from ..provenance import code_version
from ..store import write_atomic
from . import options
from .noise_grid import CFL, WALLS, Y1, AmplitudeTable

NAME = "field-grid"
DATA = Path("data")
ELLS = (0.05, 0.1, 0.25)


def field_problem(wall, zeta, ell, internal=True, walls=True, nx=96, depth=Y1):
    """phi 30 / delta 15 at cfl 0.45, zeta on internal and/or wall friction as fields of
    isotropic correlation length ell (the scene of this study and of field-beyond)."""
    return build_problem(
        30,
        15,
        wall=wall,
        dx=1 / nx,
        cfl=CFL,
        depth=depth,
        zeta_phi=zeta if internal else 0.0,
        zeta_delta=zeta if walls else 0.0,
        ell_phi=(ell, ell) if internal else None,
        ell_delta=ell if walls else None,
    )


GRIDS = (12, 24, 48, 96, 192, 384, 768, 1536)  # 12 * 2^k


def main(argv: list[str] | None = None) -> None:
    ap = options.parser(NAME)
    ap.add_argument("-o", "--output", default=str(DATA / "benchmarks/field_grid.nc"))
    ap.add_argument("--realizations", type=options.REALIZATIONS, default=64)
    ap.add_argument("--max-nx", type=int, default=192, help=f"finest grid, one of {GRIDS}")
    ap.add_argument("--min-nx", type=int, default=12, help=f"coarsest grid, one of {GRIDS}")
    ap.add_argument("--ell", type=options.length, nargs="+", default=list(ELLS))
    ap.add_argument("--walls", nargs="+", default=list(WALLS), choices=WALLS)
    ap.add_argument("--quick", action="store_true", help="coarse grids only (a smoke run)")
    args = ap.parse_args(argv)
    options.output_file(args.output)  # before any work
    nxs = [12, 24] if args.quick else options.grid_sizes(GRIDS, args.min_nx, args.max_nx)
    depth = 24.0 if args.quick else Y1
    if args.quick:
        args.realizations = min(args.realizations, 8)
    ells, walls = tuple(args.ell), tuple(args.walls)
    table = AmplitudeTable((len(ells), len(walls), len(nxs)))
    for ie, ell in enumerate(ells):
        for iw, wall in enumerate(walls):
            for kn, nx in enumerate(nxs):
                p = field_problem(wall, 0.1, ell, nx=nx, depth=depth)
                line = table.add((ie, iw, kn), p, args.realizations)
                print(f"ell {ell:5.3f} {wall:7s} nx {nx:3d}: {line}", flush=True)
    ds = table.dataset(
        ("ell", "wall", "dx"),
        {
            "ell": ("ell", np.array(ells), {"units": "D", "long_name": "correlation length"}),
            "wall": list(walls),
        },
        nxs,
        {
            "title": "binstress: grid convergence of the fluctuation amplitude, "
            "correlated friction",
            "scene": "phi 30, delta 15, zeta 0.1 internal + wall friction as random fields "
            "(ell on both, isotropic), coefficient coupling",
            "realizations": args.realizations,
        },
    )
    out = Path(args.output)
    write_atomic(ds.assign_attrs(code_version()), out)
    print(f"wrote {out}")
