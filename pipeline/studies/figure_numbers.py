"""The numbers docs/figures.md sets beside the paper's claims, read from the products.

    snakemake --cores 2 && binstress study figure-numbers

Writes data/benchmarks/figure_numbers.json.
"""

from __future__ import annotations

import json
from datetime import UTC, datetime
from pathlib import Path

import numpy as np
import xarray as xr

from ..errors import SceneError
from . import options

NAME = "figure-numbers"

DATA = Path("data")
P = DATA / "products"
OUT = DATA / "benchmarks" / "figure_numbers.json"


def load(rel):
    with xr.open_dataset(P / rel) as ds:
        return ds.load()


def main(argv: list[str] | None = None) -> None:
    options.parser(NAME, description=__doc__.splitlines()[0]).parse_args(argv)
    missing = [
        str(P / rel) for rel in ("profile", "fluct", "fig7.histogram.nc") if not (P / rel).exists()
    ]
    if missing:
        raise SceneError(
            f"study {NAME}: reads the main job's products, and {', '.join(missing)} is not "
            "there; run snakemake --cores 2 first"
        )
    rec: dict = {"date": datetime.now(UTC).strftime("%Y-%m-%d")}
    for wall in ("paper", "coulomb"):
        for eff in ("none", "both"):
            p = load(f"profile/{wall}_{eff}_phi30_delta15_zeta0.1.profiles.nc")
            c = p.center.squeeze().sel(y=slice(5, 10)).mean().item()
            w = p.wall.squeeze().sel(y=slice(5, 10)).mean().item()
            j = p.janssen.sel(y=slice(5, 10)).mean().item()
            rec[f"fig2_{wall}_{eff}"] = {
                "wall_over_center_5_10": w / c,
                "center_over_janssen_5_10": c / j,
            }
    for wall in ("paper", "coulomb"):
        for d in (15, 5):
            s = load(f"fluct/{wall}_both_phi30_delta{d}_zeta0.1.saturation.nc")
            rec[f"fig5_{wall}_delta{d}"] = {
                "half_range_mean": float(s.half_range.mean()),
                "std_mean": float(s["std"].mean()),
                "std_se": float(s["std"].std(ddof=1) / np.sqrt(s.sizes["realization"])),
            }
        sp = {
            e: load(f"fluct/{wall}_{e}_phi30_delta15_zeta0.1.spectrum.nc")
            for e in ("none", "both", "internal", "wall")
        }
        k = sp["both"].wavenumber.values[1:]
        lb = np.log10(sp["both"].power.values[1:])

        def dist(e, lb=lb, sp=sp, k=k):
            # on the both-random wavenumbers (runs with another dy sample others)
            pe = np.interp(k, sp[e].wavenumber.values, sp[e].power.values)
            return float(np.sqrt(np.mean((np.log10(pe) - lb) ** 2)))

        rec[f"fig6_{wall}"] = {
            "rms_log10_distance_to_both": {e: dist(e) for e in ("wall", "internal", "none")}
        }
    h = load("fig7.histogram.nc")
    rec["fig7"] = {
        k: h.attrs[k]
        for k in ("realizations", "std", "skewness", "excess_kurtosis", "normaltest_pvalue")
        if k in h.attrs
    }
    OUT.parent.mkdir(parents=True, exist_ok=True)
    text = json.dumps(rec, indent=2, default=lambda o: o.item())
    OUT.write_text(text)
    print(text)
