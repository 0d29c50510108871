"""Work-precision of the equilibrium solver: error at y = 10 against wall-clock seconds.

    python benchmarks/work_precision.py [-o data/benchmarks/work_precision.nc] [--quick]

Deterministic bin problems (phi 30 / delta 15, and phi 15 / delta 12 near the Coulomb bound),
Coulomb wall. For each scheme (staggered LxF; NT minmod; NT MC) and dx = 1/20 ... 1/640
(halving; nodes nest, so the centerline and the walls are nodes on every grid), the error at
y = 10 against the NT-MC solution at dx = 1/640, in three norms: centerline sigma_yy, wall
sigma_yy, and the L1 norm of the whole profile. The reference's own error is estimated by
Richardson extrapolation from its difference to dx = 1/320 at the observed order, and stored
beside the errors so a plot can show it is smaller than the errors it measures.
"""

from __future__ import annotations

import argparse
import time
from datetime import UTC, datetime
from pathlib import Path

import numpy as np
import xarray as xr

from pipeline.equilibrium.problem import build_problem
from pipeline.equilibrium.solver import march

ROOT = Path(__file__).resolve().parents[1]
SCHEMES = {"lxf": ("lxf", "minmod"), "nt-minmod": ("nt", "minmod"), "nt-mc": ("nt", "mc")}
CASES = {"phi30_delta15": (30.0, 15.0), "phi15_delta12": (15.0, 12.0)}
DEPTH = 10.0


def profile(phi, delta, nx, scheme, limiter) -> tuple[np.ndarray, float]:
    p = build_problem(
        phi, delta, wall="coulomb", dx=1.0 / nx, depth=DEPTH, scheme=scheme, limiter=limiter
    )
    levels, nodes = np.array([p.n_half]), np.arange(nx + 1)
    march(p, range(1), 0, np.array([2]), nodes, ("sigma_yy",))  # compile / warm
    t = time.perf_counter()
    d = march(p, range(1), 0, levels, nodes, ("sigma_yy",))
    return d["sigma_yy"][0, :, 0], time.perf_counter() - t


def errors(u, ref, nx, n_ref):
    r = ref[:: n_ref // nx]
    return (abs(u[nx // 2] - r[nx // 2]), abs(u[-1] - r[-1]), float(np.mean(np.abs(u - r))))


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("-o", "--output", default=str(ROOT / "data/benchmarks/work_precision.nc"))
    ap.add_argument("--quick", action="store_true", help="coarser grids only (a smoke run)")
    args = ap.parse_args()
    # one realization marches row by row, so the finest grids cost most of the time here
    nxs = [20, 40, 80] if args.quick else [20, 40, 80, 160, 320]
    n_ref = 2 * nxs[-1]
    shape = (len(CASES), len(SCHEMES), len(nxs))
    err = {k: np.full(shape, np.nan) for k in ("center", "wall", "l1")}
    secs = np.full(shape, np.nan)
    ref_err = {k: np.full(len(CASES), np.nan) for k in ("center", "wall", "l1")}
    for ic, (case, (phi, delta)) in enumerate(CASES.items()):
        ref, _ = profile(phi, delta, n_ref, "nt", "mc")
        half, _ = profile(phi, delta, nxs[-1], "nt", "mc")
        for js, (scheme, limiter) in enumerate(SCHEMES.values()):
            for kn, nx in enumerate(nxs):
                u, sec = profile(phi, delta, nx, scheme, limiter)
                e = errors(u, ref, nx, n_ref)
                for k, v in zip(("center", "wall", "l1"), e, strict=True):
                    err[k][ic, js, kn] = v
                secs[ic, js, kn] = sec
                print(
                    f"{case} {scheme:5s}/{limiter:6s} dx=1/{nx:4d}: center {e[0]:.2e} "
                    f"wall {e[1]:.2e} L1 {e[2]:.2e}  {sec:.3f} s"
                )
        # Richardson: err_ref ~ |u_ref - u_half| / (2^p - 1), p the observed NT-MC L1 order
        l1 = err["l1"][ic, 2]
        p_obs = max(np.log2(l1[-2] / l1[-1]), 0.5)
        for k, v in zip(("center", "wall", "l1"), errors(half, ref, nxs[-1], n_ref), strict=True):
            ref_err[k][ic] = v / (2**p_obs - 1)
        print(
            f"{case}: reference error estimate (order {p_obs:.2f}): "
            + ", ".join(f"{k} {ref_err[k][ic]:.1e}" for k in ref_err)
        )
    coords = {
        "case": list(CASES),
        "scheme": list(SCHEMES),
        "dx": ("dx", 1.0 / np.array(nxs), {"units": "D"}),
    }
    ds = xr.Dataset(
        {
            **{
                f"error_{k}": (
                    ("case", "scheme", "dx"),
                    v,
                    {"units": "rho g D", "long_name": f"|error| of sigma_yy at y = 10 ({k})"},
                )
                for k, v in err.items()
            },
            "seconds": (
                ("case", "scheme", "dx"),
                secs,
                {"units": "s", "long_name": "wall-clock time of the run (1 realization, 1 core)"},
            ),
            **{
                f"reference_error_{k}": (
                    "case",
                    v,
                    {
                        "units": "rho g D",
                        "long_name": f"Richardson estimate of the reference's own error ({k})",
                    },
                )
                for k, v in ref_err.items()
            },
        },
        coords=coords,
        attrs={
            "title": "binstress work-precision study, equilibrium solver",
            "date": datetime.now(UTC).strftime("%Y-%m-%d"),
            "machine": "2 cores",
            "reference": f"NT-MC at dx = 1/{n_ref}",
            "depth": DEPTH,
            "wall": "coulomb",
            "cfl": 0.45,
        },
    )
    out = Path(args.output)
    out.parent.mkdir(parents=True, exist_ok=True)
    tmp = out.with_name(f".{out.name}.tmp")
    ds.to_netcdf(tmp)
    tmp.replace(out)
    print(f"wrote {out}")


if __name__ == "__main__":
    main()
