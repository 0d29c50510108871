"""Print the tables of docs/accuracy.md from the study files under data/benchmarks/.

    python benchmarks/accuracy_tables.py

Reads work_precision.nc, noise_grid.nc, sde_accuracy.nc and ensemble_cost.json (whichever
exist) and prints Markdown, so the numbers in the docs are the files' numbers.
"""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import xarray as xr

DATA = Path(__file__).resolve().parents[1] / "data" / "benchmarks"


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
        print("| scheme | nx | seconds | centerline | wall | L1 |")
        print("|---|---|---|---|---|---|")
        for s in ds.scheme.values:
            for nx in ds.nx.values:
                e = d.sel(scheme=s).swap_dims(dx="nx").sel(nx=nx)
                print(
                    f"| {s} | {nx} | {float(e.seconds):.3f} | {float(e.error_center):.1e} | "
                    f"{float(e.error_wall):.1e} | {float(e.error_l1):.1e} |"
                )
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


def noise_grid(ds: xr.Dataset) -> None:
    print(f"### Fluctuation amplitude against dx ({ds.attrs['realizations']} realizations)\n")
    print("| wall | sweep | nx | dy | std | SE | capped | seconds |")
    print("|---|---|---|---|---|---|---|---|")
    for w in ds.wall.values:
        for s in ds.sweep.values:
            for nx in ds.nx.values:
                e = ds.sel(wall=w, sweep=s).swap_dims(dx="nx").sel(nx=nx)
                print(
                    f"| {w} | {s} | {nx} | {float(e.dy):.2e} | {float(e.fluctuation_std):.5f} | "
                    f"{float(e.fluctuation_se):.5f} | {float(e.capped_fraction):.2%} | "
                    f"{float(e.seconds):.1f} |"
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


def main() -> None:
    for name, fn in (
        ("work_precision.nc", work_precision),
        ("noise_grid.nc", noise_grid),
        ("sde_accuracy.nc", sde),
    ):
        if (DATA / name).exists():
            with xr.open_dataset(DATA / name) as ds:
                fn(ds.load())
    if (DATA / "ensemble_cost.json").exists():
        ensemble_cost(json.loads((DATA / "ensemble_cost.json").read_text()))


if __name__ == "__main__":
    main()
