"""The result tables of a design-load dataset: one for the console, the CSV files and the
report alike (pandas frames, units in the column names)."""

from __future__ import annotations

import numpy as np
import pandas as pd
import xarray as xr

WALL_PARTS = ("p_hf", "p_wf", "p_vf", "p_he", "p_we", "p_pf", "p_pe", "n_zSk_f", "n_zSk_e")
UNIFORM = ("p_hf_u", "p_he_u")
CASE_SCALARS = ("K", "mu", "z_o", "p_ho", "n", "z_p", "F_pf", "F_pe")
HOPPER_PARTS = {
    "max_hopper_filling": ("p_v", "p_nf", "p_tf"),
    "max_hopper_discharge": ("p_v", "p_ne", "p_te"),
}
BOTTOM = ("p_vft", "p_vsq", "p_vb")


def _label(ds: xr.Dataset, name: str) -> str:
    return f"{name} [{ds[name].attrs.get('units', '')}]"


def _rows(n: int, every: bool, k: int = 9) -> np.ndarray:
    return np.arange(n) if every else np.unique(np.linspace(0, n - 1, k).round().astype(int))


def tables(ds: xr.Dataset, every: bool = False) -> dict[str, pd.DataFrame]:
    """{name: table}: the vertical wall of each load case on z (9 depths, or ``every``
    depth), the load cases' scalars, the hopper of each hopper case on x, the flat bottom.
    The discharge patch and uniform-increase columns appear where the dataset has them."""
    out = {}
    parts = [p for p in WALL_PARTS + UNIFORM if p in ds]
    iz = _rows(ds.sizes["z"], every)
    for case in ds.load_case.values:
        sel = ds.sel(load_case=case).isel(z=iz)
        frame = pd.DataFrame({_label(ds, p): sel[p].values for p in parts})
        frame.insert(0, "z [m]", sel.z.values)
        out[f"wall_{case}"] = frame
    scal = [q for q in CASE_SCALARS if q in ds.variables]
    out["load_cases"] = pd.DataFrame(
        {_label(ds, q): ds[q].values for q in scal},
        index=pd.Index(ds.load_case.values, name="load case"),
    ).reset_index()
    if "hopper_case" in ds.dims:
        ix = _rows(ds.sizes["x"], every, 7)
        for case, cols in HOPPER_PARTS.items():
            sel = ds.sel(hopper_case=case).isel(x=ix)
            frame = pd.DataFrame({_label(ds, p): sel[p].values for p in cols})
            frame.insert(0, "x [m]", sel.x.values)
            out[f"hopper_{case}"] = frame
    bottom = [q for q in BOTTOM if q in ds]
    if bottom:
        out["flat_bottom"] = pd.DataFrame(
            {
                "quantity": bottom,
                "value [kPa]": [float(ds[q]) for q in bottom],
                "meaning": [ds[q].attrs["long_name"] for q in bottom],
            }
        )
    return out


def factors(ds: xr.Dataset) -> str:
    a = ds.attrs
    items = [
        f"C_h = {a['C_h']:.4g}",
        f"C_w = {a['C_w']:.4g}",
        f"C_pf = {a['C_pf']:.4g}",
        f"C_pe = {a['C_pe']:.4g}",
        f"C_b = {a['C_b']:.4g}",
    ]
    if "patch_height_s_m" in a:
        items.append(f"s = {a['patch_height_s_m']:.4g} m")
    if "zeta" in a:
        items.append(f"zeta = {a['zeta']:.4g}")
    if "h_o_m" in a:
        items.append(f"h_o = {a['h_o_m']:.4g} m")
    return ", ".join(items)


def console(ds: xr.Dataset) -> str:
    """Every table, the classification and every limitation, as text."""
    a = ds.attrs
    lines = [a["title"]]
    lines += ["  " + c for c in a["classification"].splitlines()]
    lines.append(f"  A/U = {a['hydraulic_radius_m']:.4g} m; {factors(ds)}")
    if "hopper_kind" in a:
        lines.append(
            f"  hopper: {a['hopper_kind']}, {'steep' if a['hopper_steep'] else 'shallow'}, "
            f"beta = {a['hopper_beta_deg']:.4g} deg, apex {a['hopper_h_h_m']:.4g} m below the "
            f"transition, p_vft = {a['hopper_p_vft_kPa']:.4g} kPa (filling), "
            f"{a.get('hopper_p_vft_discharge_kPa', a['hopper_p_vft_kPa']):.4g} kPa (discharge, "
            f"reading {a.get('hopper_p_vft_reading', 'max_vertical_load')})"
        )
    with pd.option_context("display.width", 200, "display.max_columns", 30):
        for name, frame in tables(ds).items():
            lines.append(f"\n{name.replace('_', ' ')}:")
            lines.append(frame.to_string(index=False, float_format=lambda v: f"{v:.4g}"))
    lines.append("\nlimitations:")
    lines += ["  " + v for v in a["limitations"].splitlines()]
    return "\n".join(lines)
