"""A hopper design's global attributes, console table, CSV tables and HTML report."""

from __future__ import annotations

import datetime as _dt
import html
import shlex
import sys
from pathlib import Path

import numpy as np
import pandas as pd
import xarray as xr

from ..htmlreport import STYLE, figure, png_base64, table, write_bytes_atomic
from ..outputs import GENERATOR_META, write_tables
from ..provenance import code_version, machine
from .design import Calc

SUMMARY = (
    "theta_c", "theta_c_closed_form", "half_angle", "margin_deg", "flow_pattern", "ff", "H",
    "sigma_crit_kPa", "B_min_m", "rathole_m", "wall_normal", "wall_shear", "en_steep", "en_K",
    "en_n_filling", "en_n_discharge", "field_pn_near_outlet", "en_pn_filling_near_outlet",
    "en_pn_discharge_near_outlet",
    "p_funnel", "p_funnel_se", "p_funnel_lo95", "p_funnel_hi95", "p_funnel_direct",
    "margin_for_target_deg", "p_funnel_at_3deg_margin", "p_arch", "p_arch_se", "p_arch_lo95",
    "p_arch_hi95",
)  # fmt: skip


def attributes(calc: Calc) -> dict:
    """CF and provenance attributes: the scene as run, its seed, the code and the machine."""
    s = calc.scene
    now = _dt.datetime.now(_dt.UTC).strftime("%Y-%m-%dT%H:%M:%SZ")
    command = shlex.join([Path(sys.argv[0]).name, *sys.argv[1:]]) if sys.argv else ""
    v = code_version()
    return {
        "Conventions": "CF-1.11",
        "title": f"binstress hopper design of scene {s.name!r} ({s.hopper.shape})",
        "institution": "binstress",
        "source": f"binstress {v['binstress_version']}",
        "history": f"{now}: {command}",
        "references": "Jenike (1964), Bulletin 123, Utah Engineering Experiment Station; "
        "Nedderman (1992), Statics and Kinematics of Granular Materials; EN 1991-4:2006",
        "comment": s.description or "",
        "scene_name": s.name,
        "scene_model": "hopper",
        "scene_yaml": s.yaml(),
        "seed": str(s.random.seed) if s.random is not None else "",
        "mass_flow_criterion": "Jenike's existence limit of the radial stress field (cone)",
        "limitations": "\n".join(calc.limitations),
        "calls": "\n".join(f"{a}: {b} ({c})" for a, b, c in calc.calls),
        **v,
        **machine(),
    }


def _value(ds: xr.Dataset, name: str):
    v = ds[name].values[()]
    return v.item() if hasattr(v, "item") else v


def summary(ds: xr.Dataset) -> pd.DataFrame:
    rows = [
        [n, _value(ds, n), ds[n].attrs.get("units", ""), ds[n].attrs.get("long_name", "")]
        for n in SUMMARY
        if n in ds
    ]
    return pd.DataFrame(rows, columns=["quantity", "value", "units", "meaning"])


def tables(ds: xr.Dataset) -> dict[str, pd.DataFrame]:
    """The summary; the radial field on theta; the exceedance curves (with ``random``)."""
    out = {"hopper_summary": summary(ds)}
    if "theta" in ds.dims:
        cols = [n for n in ds.data_vars if ds[n].dims == ("theta",)]
        out["radial_field"] = ds[cols].to_dataframe().reset_index()
    if "half_angle_grid" in ds.dims:
        out["p_funnel_at_angle"] = ds[["p_funnel_at_angle"]].to_dataframe().reset_index()
    if "outlet_grid" in ds.dims:
        out["p_arch_at_outlet"] = ds[["p_arch_at_outlet"]].to_dataframe().reset_index()
    return out


def console(calc: Calc) -> str:
    ds = calc.ds
    lines = [f"hopper {calc.scene.name} ({calc.scene.hopper.shape})"]
    for n in SUMMARY:
        if n in ds:
            v = _value(ds, n)
            val = f"{v:.4g}" if isinstance(v, float) else str(v)
            lines.append(f"  {n:28s} {val:>12s} {ds[n].attrs.get('units', '')}")
    lines += [f"  {a}: {b} ({c})" for a, b, c in calc.calls]
    lines += [f"  limitation: {x}" for x in calc.limitations]
    return "\n".join(lines)


def write_csv(ds: xr.Dataset, folder: Path) -> list[Path]:
    """Each table of :func:`tables` as ``folder/NAME.csv``."""
    return write_tables(tables(ds), folder)


def figures(ds: xr.Dataset) -> list[tuple[str, str]]:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    out = []
    if "theta" in ds.dims:
        fig, ax = plt.subplots(figsize=(6, 4))
        for n in ("field_S_rr", "field_S_tt", "field_S_rt", "field_S_pp", "field_s"):
            if n in ds and np.any(ds[n].values != 0):
                ax.plot(ds.theta, ds[n], label=n.removeprefix("field_"))
        ax.set_xlabel("theta [deg] from the axis")
        ax.set_ylabel("stress per rho_b g r")
        ax.legend(fontsize=8)
        ax.grid(alpha=0.3)
        out.append(("the radial stress field from the axis to the wall", png_base64(fig)))
        plt.close(fig)
    if "half_angle_grid" in ds.dims:
        fig, ax = plt.subplots(figsize=(6, 4))
        ax.plot(ds.half_angle_grid, ds.p_funnel_at_angle)
        ax.axvline(float(ds.half_angle), color="k", lw=0.8, ls="--", label="design angle")
        ax.set_yscale("log")
        ax.set_xlabel("wall angle theta [deg]")
        ax.set_ylabel("P(funnel flow)")
        ax.legend(fontsize=8)
        ax.grid(alpha=0.3)
        out.append(("P(funnel flow) against the wall angle", png_base64(fig)))
        plt.close(fig)
    if "outlet_grid" in ds.dims:
        fig, ax = plt.subplots(figsize=(6, 4))
        ax.loglog(ds.outlet_grid, ds.p_arch_at_outlet)
        ax.set_xlabel("outlet [m]")
        ax.set_ylabel("P(mass flow with an arch)")
        ax.grid(alpha=0.3)
        out.append(("P(an arch) against the outlet", png_base64(fig)))
        plt.close(fig)
    return out


def render(calc: Calc) -> str:
    ds, a, e = calc.ds, calc.ds.attrs, html.escape
    parts = [
        "<!DOCTYPE html><html lang='en'><head><meta charset='utf-8'>" + GENERATOR_META,
        f"<title>{e(a['title'])}</title><style>{STYLE}</style></head><body>",
        f"<h1>{e(a['title'])}</h1>",
        f"<p>Computed by binstress {e(str(a.get('binstress_version', '')))} (source "
        f"{e(str(a.get('source_sha256', ''))[:12])}, commit {e(str(a.get('git_commit', '')))}"
        "). Jenike's radial stress field; the method and its checks are in docs/hopper.md.</p>",
        "<h2>Inputs</h2>",
        f"<pre>{e(a['scene_yaml'])}</pre>",
        "<h2>Calls</h2>",
        table([list(c) for c in calc.calls], ["what", "is", "because"], left=3),
        "<h2>Tables</h2>",
    ]
    for name, frame in tables(ds).items():
        parts.append(f"<h3>{e(name.replace('_', ' '))}</h3>")
        parts.append(table(frame.values.tolist(), list(frame.columns), left=1))
    parts.append("<h2>Figures</h2>")
    parts += [figure(c, p) for c, p in figures(ds)]
    parts.append("<h2>Limitations</h2><ul>")
    parts += [f"<li class='warn'>{e(v)}</li>" for v in calc.limitations]
    parts.append("</ul><h2>Console output</h2>")
    parts.append(f"<pre>{e(console(calc))}</pre></body></html>")
    return "\n".join(parts)


def write_report(calc: Calc, path: Path) -> Path:
    path = Path(path)
    write_bytes_atomic(path, render(calc).encode("utf-8"))
    return path
