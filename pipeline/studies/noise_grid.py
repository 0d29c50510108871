"""How the fluctuation amplitude depends on the grid, with its Monte Carlo error bar.

    binstress study noise-grid [-o data/benchmarks/noise_grid.nc] [--realizations N]

The friction noise is drawn per node per level, so the noise model itself changes with dx
and, through cfl, with dy = cfl dx / lambda_bound. phi 30 / delta 15, zeta 0.1 on internal
and wall friction (the Figure 5 scene), both wall readings. The amplitude is the std over
20 < y < 50 of the centerline sigma_yy normalized by its ensemble mean at each depth, one value
per realization; the table holds their mean and its standard error. Two sweeps over
nx = 12 ... 192 (dx = 0.083 ... 0.0052; the issue's 0.08 ... 0.005 rounded to even nx;
--max-nx 384 adds a finer grid):

- ``fixed_cfl``: cfl 0.45, so dy shrinks with dx (what a user changing dx gets);
- ``fixed_dy``: dy held at the finest grid's value (and the cap at the same speed as in
  the other sweep), so only the lateral resolution changes.

Seconds are wall-clock on both cores (two dask threads). Writes NetCDF.
"""

from __future__ import annotations

from datetime import UTC, datetime
from pathlib import Path

import numpy as np
import xarray as xr

from ..equilibrium.problem import build_problem
from ..provenance import code_version, machine_line
from ..store import write_atomic
from . import options
from .timing import march_threads

NAME = "noise-grid"

DATA = Path("data")
WALLS = ("paper", "coulomb")
SWEEPS = ("fixed_cfl", "fixed_dy")
Y0, Y1 = 20.0, 50.0
CFL = 0.45


def amplitude(p, n_real: int, seed: int) -> tuple[np.ndarray, float, float]:
    """Per-realization fluctuation std, the capped fraction, and the seconds it took."""
    lv = np.arange(0, p.n_half + 1, 2)
    keep = lv[lv * p.dy >= Y0]
    parts, sec = march_threads(p, n_real, seed, keep, np.array([p.nx // 2]), ("sigma_yy",))
    s = np.concatenate([d["sigma_yy"][:, 0, :] for d in parts], axis=1)  # (y, realization)
    caps = np.concatenate([d["caps"] for d in parts])
    mean = s.mean(axis=1, keepdims=True)
    std = ((s - mean) / mean).std(axis=0)
    cells = (p.nx + 1) * p.n_half
    return std, float(caps.sum() / (cells * n_real)), sec


class AmplitudeTable:
    """The amplitude study's arrays over (sweep axis, wall, dx): filled point by point,
    then labelled (shared by noise-grid and field-grid)."""

    def __init__(self, shape: tuple[int, ...]):
        self.std, self.se, self.dy, self.capped, self.seconds = (
            np.full(shape, np.nan) for _ in range(5)
        )

    def add(self, index: tuple[int, ...], p, n_real: int, seed: int = 5) -> str:
        """Run point ``index`` and return its line for the log."""
        a, frac, sec = amplitude(p, n_real, seed)
        self.std[index], self.se[index] = a.mean(), a.std(ddof=1) / np.sqrt(a.size)
        self.dy[index], self.capped[index], self.seconds[index] = p.dy, frac, sec
        return f"std {a.mean():.5f} ± {self.se[index]:.5f}  capped {frac:.2%}  {sec:.1f} s"

    def dataset(self, dims: tuple[str, ...], coords: dict, nxs, attrs: dict) -> xr.Dataset:
        long = "std of the normalized centerline sigma_yy, 20 < y < 50"
        return xr.Dataset(
            {
                "fluctuation_std": (dims, self.std, {"long_name": long}),
                "fluctuation_se": (
                    dims,
                    self.se,
                    {"long_name": "Monte Carlo standard error of that"},
                ),
                "dy": (dims, self.dy, {"units": "D"}),
                "capped_fraction": (
                    dims,
                    self.capped,
                    {"long_name": "cell updates moved by the cap"},
                ),
                "seconds": (
                    dims,
                    self.seconds,
                    {"units": "s", "long_name": "wall-clock, 2 threads"},
                ),
            },
            coords={
                **coords,
                "dx": ("dx", 1.0 / np.array(nxs), {"units": "D"}),
                "nx": ("dx", np.array(nxs), {"long_name": "cells across the bin, 1/dx"}),
            },
            attrs={
                "date": datetime.now(UTC).strftime("%Y-%m-%d"),
                "machine": machine_line(),
                **attrs,
                "seed": 5,
                "cfl": CFL,
            },
        )


GRIDS = (12, 24, 48, 96, 192, 384, 768)  # 12 * 2^k: each halves the last one's dx


def main(argv: list[str] | None = None) -> None:
    ap = options.parser(NAME)
    ap.add_argument("-o", "--output", default=str(DATA / "benchmarks/noise_grid.nc"))
    ap.add_argument("--realizations", type=options.REALIZATIONS, default=64)
    ap.add_argument("--max-nx", type=int, default=192, help=f"finest grid, one of {GRIDS}")
    ap.add_argument("--walls", nargs="+", default=list(WALLS), choices=WALLS)
    ap.add_argument("--sweeps", nargs="+", default=list(SWEEPS), choices=SWEEPS)
    ap.add_argument("--quick", action="store_true", help="coarse grids only (a smoke run)")
    args = ap.parse_args(argv)
    options.output_file(args.output)  # before any work
    walls, sweeps = tuple(args.walls), tuple(args.sweeps)
    nxs = [12, 24, 48] if args.quick else options.grid_sizes(GRIDS, None, args.max_nx)
    depth = 24.0 if args.quick else Y1
    if args.quick:
        args.realizations = min(args.realizations, 8)
    table = AmplitudeTable((len(sweeps), len(walls), len(nxs)))
    for iw, wall in enumerate(walls):
        kw = dict(wall=wall, depth=depth, zeta_phi=0.1, zeta_delta=0.1)
        dy_fine = build_problem(30, 15, dx=1 / nxs[-1], cfl=CFL, **kw).dy
        for isw, sweep in enumerate(sweeps):
            for kn, nx in enumerate(nxs):
                if sweep == "fixed_cfl":
                    p = build_problem(30, 15, dx=1 / nx, cfl=CFL, **kw)
                else:
                    # the same cap as the fixed-cfl runs: only the grid changes
                    p = build_problem(30, 15, dx=1 / nx, dy=dy_fine, cap_speed=1 / (2 * CFL), **kw)
                line = table.add((isw, iw, kn), p, args.realizations)
                print(f"{wall:7s} {sweep:9s} nx {nx:3d} dy {p.dy:.2e}: {line}")
    ds = table.dataset(
        ("sweep", "wall", "dx"),
        {"sweep": list(sweeps), "wall": list(walls)},
        nxs,
        {
            "title": "binstress: grid dependence of the fluctuation amplitude",
            "scene": "phi 30, delta 15, zeta 0.1 internal + wall friction, coefficient coupling",
            "realizations": args.realizations,
        },
    )
    out = Path(args.output)
    write_atomic(ds.assign_attrs(code_version()), out)
    print(f"wrote {out}")
