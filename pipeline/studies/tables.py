"""Print the tables of docs/accuracy.md from the study files under data/benchmarks/.

    binstress study tables

Reads work_precision.nc, noise_grid.nc (and noise_grid_fine.nc), sde_accuracy.nc and
ensemble_cost.json (whichever exist) and prints Markdown, so the numbers in the docs are
the files' numbers.
"""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import xarray as xr

from . import options

NAME = "tables"

DATA = Path("data") / "benchmarks"


def work_precision(ds: xr.Dataset) -> None:
    print(f"### Equilibrium solver, deterministic ({ds.attrs['reference']}, {ds.attrs['date']})\n")
    for case in ds.case.values:
        d = ds.sel(case=case)
        print(f"**{case}** (reference centerline {float(d.reference_center):.5f}; reference")
        print(
            "error, Richardson: "
            + ", ".join(
                f"{k} {float(d[f'reference_error_{k}']):.1e}" for k in ("center", "wall", "l1")
            )
            + ")\n"
        )
        schemes = list(ds.scheme.values)
        print("| nx | " + " | ".join(f"{k} s | center / wall / L1" for k in schemes) + " |")
        print("|---" * (1 + 2 * len(schemes)) + "|")
        for nx in ds.nx.values:
            cells = []
            for k in schemes:
                e = d.sel(scheme=k).swap_dims(dx="nx").sel(nx=nx)
                cells.append(
                    f"{float(e.seconds):.3g} | {float(e.error_center):.1e} / "
                    f"{float(e.error_wall):.1e} / {float(e.error_l1):.1e}"
                )
            print(f"| {nx} | " + " | ".join(cells) + " |")
        print("\n| scheme | order in dx: centerline / wall / L1 | order in seconds (L1) |")
        print("|---|---|---|")
        for s in ds.scheme.values:
            e = d.sel(scheme=s)
            o = " / ".join(f"{float(e[f'order_dx_{k}']):.2f}" for k in ("center", "wall", "l1"))
            print(f"| {s} | {o} | {float(e.order_seconds_l1):.2f} |")
        print("\n| relative centerline error | cheapest setting | seconds |")
        print("|---|---|---|")
        for t in ds.target.values:
            e = d.sel(target=t)
            if e.cheapest_scheme.item():
                nx = round(1 / float(e.cheapest_dx))
                print(
                    f"| {t:.0e} | {e.cheapest_scheme.item()}, dx = 1/{nx}"
                    f" | {float(e.cheapest_seconds):.3f} |"
                )
            else:
                print(f"| {t:.0e} | not reached | - |")
        print()


def noise_grid(ds: xr.Dataset, fine: xr.Dataset | None = None) -> None:
    print(f"### Fluctuation amplitude against dx ({ds.attrs['realizations']} realizations)\n")
    cols = [(w, s) for w in ds.wall.values for s in ds.sweep.values]
    head = [f"{w}, {s.replace('_', ' ')}" for w, s in cols]
    print("| nx (dx) | " + " | ".join(head) + " |")
    print("|---" * (1 + len(cols)) + "|")
    nxs = list(ds.nx.values) + ([n for n in fine.nx.values if n not in ds.nx] if fine else [])
    for nx in nxs:
        cells = []
        for w, s in cols:
            src = ds if nx in ds.nx else fine
            if s not in src.sweep or w not in src.wall:
                cells.append("")
                continue
            e = src.sel(wall=w, sweep=s).swap_dims(dx="nx").sel(nx=nx)
            cells.append(f"{float(e.fluctuation_std):.5f} ± {float(e.fluctuation_se):.5f}")
        print(f"| {nx} ({1 / nx:.2g}) | " + " | ".join(cells) + " |")
    print("\n| wall | sweep | nx | dy | capped | seconds |")
    print("|---|---|---|---|---|---|")
    for src in (ds, fine) if fine else (ds,):
        for w in src.wall.values:
            for s in src.sweep.values:
                e = src.sel(wall=w, sweep=s).isel(dx=-1)
                print(
                    f"| {w} | {s} | {int(e.nx)} | {float(e.dy):.2e} | "
                    f"{float(e.capped_fraction):.2%} | {float(e.seconds):.1f} |"
                )
    print()


def sde(ds: xr.Dataset) -> None:
    print(f"### SDE ({ds.attrs['paths']} paths, {ds.attrs['reference']})\n")
    print("| noise | scheme | strong order | weak order (mean / var) | dy for 1e-3 strong | s |")
    print("|---|---|---|---|---|---|")
    for n in ds.noise.values:
        for s in ds.scheme.values:
            d = ds.sel(noise=n, scheme=s)
            lg = np.log(d.dy)
            orders = [
                np.polyfit(lg, np.log(np.abs(d[k])), 1)[0]
                for k in ("strong", "weak_mean", "weak_var")
            ]
            ok = d.strong <= 1e-3
            hit = "- | -"
            if ok.any():
                first = d.where(ok, drop=True).isel(dy=0)
                hit = f"Y/{round(2 / float(first.dy))} | {float(first.seconds):.3f}"
            print(f"| {n} | {s} | {orders[0]:.2f} | {orders[1]:.2f} / {orders[2]:.2f} | {hit} |")
    print("\n| realizations | seconds | SE(mean) | mean error | SE(std) | std error |")
    print("|---|---|---|---|---|---|")
    for i, n in enumerate(ds.realizations.values):
        print(
            f"| {n} | {float(ds.mc_seconds[i]):.3f} | {float(ds.mc_se_mean[i]):.1e} | "
            f"{float(ds.mc_error_mean[i]):.1e} | {float(ds.mc_se_std[i]):.1e} | "
            f"{float(ds.mc_error_std[i]):.1e} |"
        )
    per_digit = ds.attrs["mc_seconds_per_digit"]
    print(f"\nEach extra digit of a Monte Carlo statistic: {per_digit:.0f}x the time.\n")


def ensemble_cost(rec: dict) -> None:
    print(f"### Ensemble cost ({rec['date']}, {rec['machine']})\n")
    print("| axis | values | seconds | exponent (fit) | local exponents |")
    print("|---|---|---|---|---|")
    for axis, sw in rec["sweeps"].items():
        vals = ", ".join(str(r[axis]) for r in sw["rows"])
        secs = ", ".join(f"{r['seconds']:.2f}" for r in sw["rows"])
        loc = ", ".join(f"{v:.2f}" for v in sw["local_exponents"])
        print(f"| {axis} | {vals} | {secs} | {sw['exponent']:.2f} | {loc} |")
    print()


def main(argv: list[str] | None = None) -> None:
    options.parser(NAME, description="print the docs' tables from data/benchmarks").parse_args(argv)

    def load(name):
        if not (DATA / name).exists():
            return None
        with xr.open_dataset(DATA / name) as ds:
            return ds.load()

    if (ds := load("work_precision.nc")) is not None:
        work_precision(ds)
    if (ds := load("noise_grid.nc")) is not None:
        noise_grid(ds, load("noise_grid_fine.nc"))
    if (ds := load("sde_accuracy.nc")) is not None:
        sde(ds)
    if (DATA / "ensemble_cost.json").exists():
        ensemble_cost(json.loads((DATA / "ensemble_cost.json").read_text()))
