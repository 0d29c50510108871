"""Work-precision of the equilibrium solver: error at y = 10 against wall-clock seconds.

    binstress study work-precision [-o data/benchmarks/work_precision.nc] [--quick]

Deterministic bin problems, Coulomb wall, cfl 0.45: phi 30 / delta 15, and phi 15 / delta 12
near the Coulomb bound (13.19 deg at phi 15). For each scheme (staggered LxF; NT minmod;
NT MC) and nx = 12, 24, ..., 768 cells (dx = 0.083 ... 0.0013, halving: the issue's
0.08 ... 0.00125 rounded so that the centerline is a node and the grids nest), the error at
y = 10 against NT-MC at nx = 1536, in three norms: centerline sigma_yy, wall sigma_yy, and the
L1 norm of the whole profile (mean over the coarse grid's nodes, the reference sampled there).
The reference's own error is the Richardson estimate |u_1536 - u_768| / (2^p - 1), p the
observed NT-MC order between the two finest grids, stored beside the errors so a plot can show
that it is smaller than the errors it measures. Seconds are one realization on one core
(a single deterministic run is what a user choosing dx for a profile would time).

Also stored: the fitted orders (error ~ dx^p and error ~ seconds^-q, least squares on the
three finest grids whose error is above 10x the reference error) and the cheapest setting
that reaches 1%, 0.1% and 0.01% relative error on the centerline.

Each run is repeated with grid.precision = float32 (its errors against the same float64
reference, its seconds, and its difference from the float64 run: the rounding floor).
"""

from __future__ import annotations

import time
from datetime import UTC, datetime
from pathlib import Path

import numpy as np
import xarray as xr

from ..equilibrium.problem import build_problem
from ..equilibrium.solver import march
from ..provenance import code_version, machine_line
from ..store import write_atomic
from . import options

NAME = "work-precision"

DATA = Path("data")
SCHEMES = {"lxf": ("lxf", "minmod"), "nt-minmod": ("nt", "minmod"), "nt-mc": ("nt", "mc")}
CASES = {"phi30_delta15": (30.0, 15.0), "phi15_delta12": (15.0, 12.0)}
NORMS = ("center", "wall", "l1")
TARGETS = (1e-2, 1e-3, 1e-4)
DEPTH = 10.0
CFL = 0.45


def profile(phi, delta, nx, scheme, limiter, precision="float64") -> tuple[np.ndarray, float]:
    p = build_problem(
        phi,
        delta,
        wall="coulomb",
        dx=1.0 / nx,
        depth=DEPTH,
        scheme=scheme,
        limiter=limiter,
        cfl=CFL,
        precision=precision,
    )
    nodes = np.arange(nx + 1)
    march(p, range(1), 0, np.array([2]), nodes, ("sigma_yy",))  # compile / warm
    t = time.perf_counter()
    d = march(p, range(1), 0, np.array([p.n_half]), nodes, ("sigma_yy",))
    return d["sigma_yy"][0, :, 0].astype(np.float64), time.perf_counter() - t


def errors(u: np.ndarray, ref: np.ndarray) -> tuple[float, float, float]:
    nx, n_ref = u.size - 1, ref.size - 1
    r = ref[:: n_ref // nx]
    return (abs(u[nx // 2] - r[nx // 2]), abs(u[-1] - r[-1]), float(np.mean(np.abs(u - r))))


def fitted_order(x: np.ndarray, err: np.ndarray, floor: float) -> float:
    """Slope of log err against log x over the three finest points resolved above floor."""
    ok = np.flatnonzero(err > floor)[-3:]
    if ok.size < 2:
        return float("nan")
    return float(np.polyfit(np.log(x[ok]), np.log(err[ok]), 1)[0])


def with_cheapest(ds: xr.Dataset) -> xr.Dataset:
    """Add the cheapest (scheme, dx) reaching each relative centerline target. A setting
    counts only if its error plus the reference's own error is within the target there and on
    every finer grid of the same scheme, so a grid whose error happens to cross zero does not
    count, and a target below what the reference resolves is reported as not reached."""
    seconds = np.full((ds.case.size, len(TARGETS)), np.nan)
    scheme = np.full((ds.case.size, len(TARGETS)), "", dtype=object)
    dx = np.full((ds.case.size, len(TARGETS)), np.nan)
    for ic in range(ds.case.size):
        d = ds.isel(case=ic)
        bound = (d.error_center + d.reference_error_center) / abs(d.reference_center)
        for it, target in enumerate(TARGETS):
            # and at every finer grid of the scheme: no lucky crossing of the oscillation
            ok = np.flip(np.logical_and.accumulate(np.flip(bound.values <= target, -1), -1), -1)
            t = np.where(ok, d.seconds.values, np.nan)
            if np.isfinite(t).any():
                js, kn = np.unravel_index(np.nanargmin(t), t.shape)
                seconds[ic, it] = t[js, kn]
                scheme[ic, it] = str(ds.scheme.values[js])
                dx[ic, it] = float(ds.dx[kn])
    return ds.assign(
        cheapest_seconds=(
            ("case", "target"),
            seconds,
            {"units": "s", "long_name": "least time reaching the relative centerline error"},
        ),
        cheapest_scheme=(("case", "target"), scheme.astype(str)),
        cheapest_dx=(("case", "target"), dx, {"units": "D"}),
    ).assign_coords(
        target=("target", np.array(TARGETS), {"long_name": "relative centerline error"})
    )


def main(argv: list[str] | None = None) -> None:
    ap = options.parser(NAME)
    ap.add_argument("-o", "--output", default=str(DATA / "benchmarks/work_precision.nc"))
    ap.add_argument("--quick", action="store_true", help="coarse grids only (a smoke run)")
    args = ap.parse_args(argv)
    options.output_file(args.output)  # before any work
    nxs = [12, 24, 48] if args.quick else [12, 24, 48, 96, 192, 384, 768]
    n_ref = 2 * nxs[-1]
    shape = (len(CASES), len(SCHEMES), len(nxs))
    err = {k: np.full(shape, np.nan) for k in NORMS}
    secs = np.full(shape, np.nan)
    err32 = {k: np.full(shape, np.nan) for k in NORMS}
    secs32 = np.full(shape, np.nan)
    rounding = np.full(shape, np.nan)
    ref_err = {k: np.full(len(CASES), np.nan) for k in NORMS}
    ref_center = np.full(len(CASES), np.nan)
    for ic, (case, (phi, delta)) in enumerate(CASES.items()):
        ref, ref_sec = profile(phi, delta, n_ref, "nt", "mc")
        ref_center[ic] = ref[n_ref // 2]
        print(f"{case}: reference NT-MC nx = {n_ref} in {ref_sec:.1f} s")
        for js, (scheme, limiter) in enumerate(SCHEMES.values()):
            for kn, nx in enumerate(nxs):
                u, sec = profile(phi, delta, nx, scheme, limiter)
                e = errors(u, ref)
                for k, v in zip(NORMS, e, strict=True):
                    err[k][ic, js, kn] = v
                secs[ic, js, kn] = sec
                u32, sec32 = profile(phi, delta, nx, scheme, limiter, "float32")
                for k, v in zip(NORMS, errors(u32, ref), strict=True):
                    err32[k][ic, js, kn] = v
                secs32[ic, js, kn] = sec32
                rounding[ic, js, kn] = np.abs(u32 - u).max()
                print(
                    f"{case} {scheme:3s}/{limiter:6s} nx {nx:4d}: center {e[0]:.2e} "
                    f"wall {e[1]:.2e} L1 {e[2]:.2e}  {sec:.3f} s"
                )
        # Richardson from the two finest NT-MC grids (the finest is the reference)
        l1 = err["l1"][ic, list(SCHEMES).index("nt-mc")]
        p_obs = float(np.clip(np.log2(l1[-2] / l1[-1]), 0.5, 3.0))
        for k in NORMS:
            ref_err[k][ic] = err[k][ic, list(SCHEMES).index("nt-mc"), -1] / (2**p_obs - 1)
        print(
            f"{case}: reference error (order {p_obs:.2f}): "
            + ", ".join(f"{k} {ref_err[k][ic]:.1e}" for k in NORMS)
        )

    dx = 1.0 / np.array(nxs)
    order_dx = {k: np.full(shape[:2], np.nan) for k in NORMS}
    order_t = {k: np.full(shape[:2], np.nan) for k in NORMS}
    for ic in range(len(CASES)):
        for js in range(len(SCHEMES)):
            for k in NORMS:
                e = err[k][ic, js]
                order_dx[k][ic, js] = fitted_order(dx, e, 10 * ref_err[k][ic])
                order_t[k][ic, js] = -fitted_order(secs[ic, js], e, 10 * ref_err[k][ic])
    dims = ("case", "scheme", "dx")
    data = {}
    for k in NORMS:
        data[f"error_{k}"] = (
            dims,
            err[k],
            {"units": "rho g D", "long_name": f"|error| of sigma_yy at y = {DEPTH:g} ({k})"},
        )
        data[f"reference_error_{k}"] = (
            "case",
            ref_err[k],
            {"units": "rho g D", "long_name": f"Richardson estimate of the reference error ({k})"},
        )
        data[f"order_dx_{k}"] = (
            ("case", "scheme"),
            order_dx[k],
            {"long_name": f"fitted p in error ~ dx^p ({k})"},
        )
        data[f"order_seconds_{k}"] = (
            ("case", "scheme"),
            order_t[k],
            {"long_name": f"fitted q in error ~ seconds^-q ({k})"},
        )
    data["seconds"] = (
        dims,
        secs,
        {"units": "s", "long_name": "wall-clock time of the run (1 realization, 1 core)"},
    )
    for k in NORMS:
        data[f"error_{k}_float32"] = (
            dims,
            err32[k],
            {"units": "rho g D", "long_name": f"as error_{k}, grid.precision = float32"},
        )
    data["seconds_float32"] = (
        dims,
        secs32,
        {"units": "s", "long_name": "wall-clock time of the float32 run (1 realization, 1 core)"},
    )
    data["float32_rounding"] = (
        dims,
        rounding,
        {"units": "rho g D", "long_name": "max over nodes of |sigma_yy float32 - float64|"},
    )
    data["reference_center"] = (
        "case",
        ref_center,
        {"units": "rho g D", "long_name": "reference centerline sigma_yy at y = 10"},
    )
    ds = xr.Dataset(
        data,
        coords={
            "case": list(CASES),
            "scheme": list(SCHEMES),
            "dx": ("dx", dx, {"units": "D"}),
            "nx": ("dx", np.array(nxs), {"long_name": "cells across the bin, 1/dx"}),
        },
        attrs={
            "title": "binstress work-precision study, equilibrium solver",
            "date": datetime.now(UTC).strftime("%Y-%m-%d"),
            "machine": machine_line(),
            "reference": f"NT-MC at dx = 1/{n_ref}",
            "depth": DEPTH,
            "wall": "coulomb",
            "cfl": CFL,
        },
    )
    ds = with_cheapest(ds)
    for case in ds.case.values:
        for t in ds.target.values:
            d = ds.sel(case=case, target=t)
            what = (
                f"{d.cheapest_scheme.item()} dx = {float(d.cheapest_dx):.4g} in "
                f"{float(d.cheapest_seconds):.3f} s"
                if d.cheapest_scheme.item()
                else "not reached (or not resolved by the reference)"
            )
            print(f"{case}: {t:.0e} on the centerline: {what}")
    out = Path(args.output)
    write_atomic(ds.assign_attrs(code_version()), out)
    print(f"wrote {out}")
