"""The calculation report (one self-contained HTML file) and the CSV tables of a load result.

The report holds what a checking engineer reads: the inputs, the classification with the
reason for each call, every formula used with its clause and its values (the ledger), the
result tables and plots of p_h, p_w, p_v against z and of p_n, p_t against x. Figures are
PNG images inside the file (base64), so the file is the whole report.
"""

from __future__ import annotations

import html
from pathlib import Path

import numpy as np
import xarray as xr

from ..htmlreport import STYLE, figure, png_base64, table, write_bytes_atomic
from ..outputs import GENERATOR_META, write_tables
from .tables import console, factors, tables


def write_csv(ds: xr.Dataset, folder: Path) -> list[Path]:
    """Each table of :func:`~.tables.tables` at every depth as ``folder/NAME.csv``."""
    return write_tables(tables(ds, every=True), folder)


def figures(ds: xr.Dataset) -> list[tuple[str, str]]:
    """[(caption, base64 PNG)]: p_h, p_w, p_v against z for every load case; p_n, p_t
    against x for the hopper cases."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    out = []
    z = ds.z.values
    for parts, title in (
        (("p_hf", "p_he", "p_pf", "p_pe"), "horizontal pressure p_h"),
        (("p_wf", "p_we"), "wall frictional traction p_w"),
        (("p_vf",), "vertical stress p_v"),
    ):
        fig, axes = plt.subplots(1, ds.sizes["load_case"], figsize=(11, 4), sharey=True)
        for ax, case in zip(np.atleast_1d(axes), ds.load_case.values, strict=True):
            for q in parts:
                ax.plot(ds[q].sel(load_case=case), z, label=q)
            ax.set_title(str(case).replace("_", " "), fontsize=9)
            ax.set_xlabel("kPa")
            ax.grid(alpha=0.3)
        axes[0].invert_yaxis()
        axes[0].set_ylabel("z [m] (depth below the equivalent surface)")
        axes[0].legend(fontsize=8)
        out.append((f"{title} against depth, every load case", png_base64(fig)))
        plt.close(fig)
    if "hopper_case" in ds.dims:
        x = ds.x.values
        fig, axes = plt.subplots(1, 2, figsize=(10, 4), sharey=True)
        for ax, (case, (pn, pt)) in zip(
            axes,
            (("max_hopper_filling", ("p_nf", "p_tf")), ("max_hopper_discharge", ("p_ne", "p_te"))),
            strict=True,
        ):
            sel = ds.sel(hopper_case=case)
            for q in ("p_v", pn, pt):
                ax.plot(sel[q], x, label=q)
            ax.set_title(case.replace("_", " "), fontsize=9)
            ax.set_xlabel("kPa")
            ax.grid(alpha=0.3)
        axes[0].set_ylabel("x [m] (height above the hopper apex)")
        axes[0].legend(fontsize=8)
        out.append(
            ("hopper pressures p_n, p_t (and p_v) against height above the apex", png_base64(fig))
        )
        plt.close(fig)
    return out


def render(calc, ds: xr.Dataset) -> str:
    """The report of a :class:`~.design.Design` (``ds``: its dataset with anything merged)."""
    a = ds.attrs
    e = html.escape
    parts = [
        "<!DOCTYPE html><html lang='en'><head><meta charset='utf-8'>" + GENERATOR_META,
        f"<title>{e(a['title'])}</title><style>{STYLE}</style></head><body>",
        f"<h1>{e(a['title'])}</h1>",
        "<p>Characteristic loads of EN 1991-4:2006, computed by binstress "
        f"{e(str(a.get('binstress_version', '')))} (source "
        f"{e(str(a.get('source_sha256', ''))[:12])}, commit "
        f"{e(str(a.get('git_commit', '')))}). Clause and equation numbers are those of "
        "the code as recalled by binstress; check them against your copy.</p>",
        "<h2>Inputs</h2>",
        f"<pre>{e(a['scene_yaml'])}</pre>",
        "<h2>Classification</h2>",
        table(
            [[c.name, c.value, c.reason, c.clause] for c in calc.calls],
            ["what", "is", "because", "clause"],
            left=3,
        ),
        f"<p>{e(factors(ds))}</p>",
        "<h2>Formulas and intermediate values</h2>",
        table(
            [[s.part, s.case, s.symbol, s.formula, s.value, s.unit, s.clause] for s in calc.ledger],
            ["part", "load case", "symbol", "formula", "value", "unit", "clause"],
            left=4,
        ),
        "<h2>Tables</h2>",
    ]
    for name, frame in tables(ds).items():
        parts.append(f"<h3>{e(name.replace('_', ' '))}</h3>")
        parts.append(table(frame.values.tolist(), list(frame.columns), left=1))
    parts.append("<h2>Figures</h2>")
    for caption, png in figures(ds):
        parts.append(figure(caption, png))
    parts.append("<h2>Limitations</h2><ul>")
    parts += [f"<li class='warn'>{e(v)}</li>" for v in a["limitations"].splitlines()]
    parts.append("</ul><h2>Console output</h2>")
    parts.append(f"<pre>{e(console(ds))}</pre></body></html>")
    return "\n".join(parts)


def write_report(calc, ds: xr.Dataset, path: Path) -> Path:
    path = Path(path)
    write_bytes_atomic(path, render(calc, ds).encode("utf-8"))
    return path
