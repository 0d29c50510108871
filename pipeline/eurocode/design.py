"""The characteristic loads of a silo scene: every load case and part on labelled axes.

The vertical wall on (load_case, z), the three filling cases of Table 3.1 each with its own
K and mu (upper x a or lower / a characteristic values), with filling, discharge and patch
pressures and the vertical wall force; a hopper on (hopper_case, x), x the height above its
apex; a flat bottom as scalars. Every formula used goes into a :class:`~.ledger.Ledger`, with
its clause, so that the report can show the calculation and not just its results.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np
import xarray as xr

from ..errors import SceneError
from . import bottoms, classify, patch, walls
from .ledger import Ledger

LOAD_CASES = ("max_normal_pressure", "max_wall_friction", "max_vertical_load")
# (K up?, mu up?) of Table 3.1
CASE_SIGNS = {
    "max_normal_pressure": (True, False),
    "max_wall_friction": (True, True),
    "max_vertical_load": (False, False),
}
HOPPER_CASES = ("max_hopper_filling", "max_hopper_discharge")
MAX_POINTS = 1_000_000  # points of a depth or height grid one command may hold
# EN 1991-4 1.1.2 (3), as recalled: the code's scope
SCOPE = {"h_b/d_c": 10.0, "h_b": 100.0, "d_c": 60.0}
WALL = "vertical wall"


def characteristic(k_m: float, a_k: float, mu_m: float, a_mu: float, case: str):
    """(K, mu) of a load case: the upper value m a or the lower m / a (Table 3.1)."""
    k_up, mu_up = CASE_SIGNS[case]
    return (k_m * a_k if k_up else k_m / a_k), (mu_m * a_mu if mu_up else mu_m / a_mu)


@dataclass
class Design:
    """A calculation: its dataset, its ledger, its classification and its limitations."""

    ds: xr.Dataset
    ledger: Ledger
    calls: list
    limitations: list[str] = field(default_factory=list)


def _at(z, v, z0):
    return float(np.interp(z0, z, v))


def calculate(scene, z: np.ndarray) -> Design:
    """The loads of a validated design-load scene (pipeline.silo.LoadsScene) at depths z."""
    s, b = scene.silo, scene.bulk
    led, limits = Ledger(), []
    gamma, d_c, h_c, r_h = b.unit_weight_kN_m3, s.d_c, s.height_m, s.hydraulic_radius_m
    aspect = h_c / d_c
    bottom = s.bottom_kind
    cls = classify.slenderness(aspect)
    e_f, e_o = s.eccentricity_m, s.outlet_eccentricity_m
    e = max(e_f, e_o)
    volume = s.area_m2 * h_c
    capacity_t = gamma * volume / classify.G
    least, why = classify.required_class(capacity_t, e_o / d_c, e_f / d_c, cls == "squat")
    aac = s.action_class or 2
    calls = [
        classify.action_class_call(s.action_class, capacity_t, least, why),
        classify.slenderness_call(h_c, d_c, bottom),
        classify.wall_call(s.shape, d_c, s.wall_thickness_m),
    ]
    h_b = h_c + (s.hopper.height_m if s.hopper is not None else 0.0)
    for what, value, bound in (
        ("h_b/d_c", h_b / d_c, SCOPE["h_b/d_c"]),
        ("h_b", h_b, SCOPE["h_b"]),
        ("d_c", d_c, SCOPE["d_c"]),
    ):
        if value > bound:
            limits.append(
                f"{what} = {value:.4g} is beyond EN 1991-4's scope ({what} <= {bound:g}, "
                "1.1.2 (3) as recalled): the code's loads are extrapolated here"
            )
    limits += scene.bulk.outside_table()
    if s.action_class is None:
        limits.append(f"action class 2 assumed (silo.action_class not given; Table 2.1: {least})")
    elif aac < least:
        limits.append(
            f"action class {aac} given, but Table 2.1 (as recalled) asks at least {least}: {why}"
        )
    wall_kind = calls[2].value

    geo = "geometry"
    led.add(geo, "A/U", "hydraulic radius", r_h, "m", "5.2.1.1")
    led.add(geo, "h_c/d_c", f"{h_c:g} / {d_c:g}", aspect, "1", "5.1")
    e_f_ratio = led.add(geo, "E_f", "2 e_f / d_c", 2 * e_f / d_c, "1", "5.2.1.2 (5.10)")
    e_ratio = led.add(geo, "E", "2 e / d_c, e = max(e_f, e_o)", 2 * e / d_c, "1", "5.2.2.2")
    led.add(geo, "capacity", "gamma A h_c / g (vertical wall only)", capacity_t, "t", "Table 2.1")
    if 0.1 * d_c < e <= classify.LARGE_ECCENTRICITY * d_c:
        limits.append(
            f"e = {e:g} m is above 0.1 d_c: the patch factors grow with E^2 (E = {e_ratio:.3g})"
        )
    elif e > classify.LARGE_ECCENTRICITY * d_c:
        limits.append(
            f"large eccentricity e = {e:g} m > 0.25 d_c: 5.2.4 applies to slender circular "
            "silos; this silo is not one (or is of action class 1), so it is not computed"
        )

    h_o = None
    if cls != "slender":
        h_o = led.add(
            "filling pile",
            "h_o",
            "(d_c/6) tan phi_r (circular), (d_c/4) tan phi_r (ridge)",
            walls.pile_depth(s.shape, d_c, b.phi_r),
            "m",
            "5.3.1.1",
        )

    # --- vertical wall: filling, discharge, patches, per load case ---------------------------
    c_h, c_w, f_cd, cl_cd = walls.discharge_factors(cls, aac, aspect, e / d_c, b.C_op)
    led.add(WALL + ", discharge", "C_h", f_cd, c_h, "1", cl_cd)
    led.add(WALL + ", discharge", "C_w", f_cd, c_w, "1", cl_cd)
    if aac == 1:
        c_pf = c_pe = 0.0
        led.add(
            WALL + ", patch",
            "C_pf, C_pe",
            "not required in action class 1",
            0.0,
            "1",
            "5.2.1.2, 5.2.2.2",
        )
    else:
        c_pf = led.add(
            WALL + ", patch",
            "C_pf",
            "0.21 C_op (1 + 2E_f^2)(1 - e^(-1.5 (h_c/d_c - 1))), >= 0",
            patch.filling_factor(b.C_op, aspect, e_f_ratio),
            "1",
            "5.2.1.2 (5.9)",
        )
        c_pe, f_pe, cl_pe = patch.discharge_factor(b.C_op, aspect, e_ratio)
        led.add(WALL + ", patch", "C_pe", f_pe, c_pe, "1", cl_pe)
    circular = s.shape == "circular"
    s_band = None
    if circular:
        s_band = led.add(
            WALL + ", patch", "s", "pi d_c / 16", patch.band_height(d_c), "m", "5.2.1.2 (5.11)"
        )
    else:
        limits.append(
            f"{s.shape} silo: p_pf and p_pe are C_p p_h; the code's treatment of a patch on a "
            "non-circular wall (an equivalent uniform increase) is not computed"
        )
    zeta = None
    if aac == 2 and circular and s.wall_thickness_m is not None:
        zeta = led.add(
            WALL + ", patch",
            "zeta",
            "1 + 0.01 r/t (recalled, check)",
            patch.uniform_increase_factor(d_c / 2, s.wall_thickness_m),
            "1",
            "5.2.1.4",
        )

    names = ("p_hf", "p_wf", "p_vf", "p_he", "p_we", "p_pf", "p_pe", "n_zSk_f", "n_zSk_e")
    cols = {k: [] for k in names + (("p_hf_u", "p_he_u") if zeta is not None else ())}
    case_vars = {k: [] for k in ("K", "mu", "z_o", "p_ho", "z_p", "F_pf", "F_pe")}
    if cls != "slender":
        case_vars["n"] = []
    p_vf_hc = None  # p_vf at the transition, max vertical load: what the bottom carries
    for case in LOAD_CASES:
        k, mu = characteristic(b.K_m, b.a_K, b.mu_m, b.a_mu, case)
        ku, muu = CASE_SIGNS[case]
        led.add(WALL, "K", f"K_m {'x' if ku else '/'} a_K", k, "1", "Table 3.1", case)
        led.add(WALL, "mu", f"mu_m {'x' if muu else '/'} a_mu", mu, "1", "Table 3.1", case)
        if cls == "slender":
            w = walls.slender_filling(z, gamma, k, mu, r_h)
            src = "5.2.1.1"
            led.add(
                WALL + ", filling", "z_o", "(1/(K mu)) A/U", w["z_o"], "m", src + " (5.5)", case
            )
            led.add(
                WALL + ", filling", "p_ho", "gamma K z_o", w["p_ho"], "kPa", src + " (5.4)", case
            )
            yf, vf = "Y_J(h_c)", "(p_ho / K) Y_J"
        else:
            w = walls.squat_filling(z, gamma, k, mu, r_h, h_o, b.phi_r)
            src = "5.3.1.1"
            led.add(WALL + ", filling", "z_o", "(1/(K mu)) A/U", w["z_o"], "m", src, case)
            led.add(WALL + ", filling", "p_ho", "gamma K z_o", w["p_ho"], "kPa", src, case)
            led.add(
                WALL + ", filling", "n", "-(1 + tan phi_r)(1 - h_o/z_o)", w["n"], "1", src, case
            )
            case_vars["n"].append(w["n"])
            yf, vf = "Y_R(h_c)", "gamma z_V"
        led.add(
            WALL + ", filling", yf, "at the bottom of the wall", float(w["Y"][-1]), "1", src, case
        )
        for q, f, u in (
            ("p_hf", "p_ho Y", "kPa"),
            ("p_wf", "mu p_hf", "kPa"),
            ("p_vf", vf, "kPa"),
            (
                "n_zSk_f",
                "mu p_ho (z - z_o Y_J)" if cls == "slender" else "mu p_ho (z - z_V)",
                "kN/m",
            ),
        ):
            led.add(WALL + ", filling", q + "(h_c)", f, float(w[q][-1]), u, src, case)
        p_he, p_we = c_h * w["p_hf"], c_w * w["p_wf"]
        p_pf, p_pe = c_pf * w["p_hf"], c_pe * p_he
        led.add(
            WALL + ", discharge",
            "p_he(h_c)",
            "C_h p_hf",
            float(p_he[-1]),
            "kPa",
            "5.2.2.1 (5.16)" if cls == "slender" else "5.3.2.2",
            case,
        )
        led.add(
            WALL + ", discharge",
            "p_we(h_c)",
            "C_w p_wf",
            float(p_we[-1]),
            "kPa",
            "5.2.2.1 (5.17)" if cls == "slender" else "5.3.2.2",
            case,
        )
        led.add(
            WALL + ", discharge",
            "n_zSk_e(h_c)",
            "C_w n_zSk_f",
            c_w * float(w["n_zSk_f"][-1]),
            "kN/m",
            "5.2.2.1" if cls == "slender" else "5.3.2.2",
            case,
        )
        if circular:
            if wall_kind == "thin":
                z_p = patch.patch_depth(w["z_o"], h_c)
                f_pf = patch.thin_wall_force(s_band, d_c, _at(z, p_pf, z_p))
                f_pe = patch.thin_wall_force(s_band, d_c, _at(z, p_pe, z_p))
                zf, ff, cl = "min(z_o, h_c/2)", "(pi/2) s d_c p_p(z_p)", "5.2.1.3 (5.13)"
            else:
                z_p = max(0.0, h_c - s_band / 2)
                f_pf = patch.thick_wall_force(s_band, _at(z, p_pf, z_p))
                f_pe = patch.thick_wall_force(s_band, _at(z, p_pe, z_p))
                zf, ff, cl = "h_c - s/2 (the deepest band)", "s^2 p_p(z_p), each square", "5.2.1.2"
            led.add(WALL + ", patch", "z_p", zf, z_p, "m", cl, case)
            led.add(WALL + ", patch", "F_pf", ff, f_pf, "kN", cl, case)
            led.add(WALL + ", patch", "F_pe", ff, f_pe, "kN", cl, case)
        else:
            z_p = f_pf = f_pe = math.nan
        row = {
            "p_hf": w["p_hf"],
            "p_wf": w["p_wf"],
            "p_vf": w["p_vf"],
            "p_he": p_he,
            "p_we": p_we,
            "p_pf": p_pf,
            "p_pe": p_pe,
            "n_zSk_f": w["n_zSk_f"],
            "n_zSk_e": c_w * w["n_zSk_f"],
        }
        if zeta is not None:
            row["p_hf_u"] = w["p_hf"] * (1 + zeta * c_pf)
            row["p_he_u"] = p_he * (1 + zeta * c_pe)
        for q, v in row.items():
            cols[q].append(v)
        for q, v in (
            ("K", k),
            ("mu", mu),
            ("z_o", w["z_o"]),
            ("p_ho", w["p_ho"]),
            ("z_p", z_p),
            ("F_pf", f_pf),
            ("F_pe", f_pe),
        ):
            case_vars[q].append(v)
        if case == "max_vertical_load":
            p_vf_hc = float(w["p_vf"][-1])
        if case == "max_normal_pressure":  # K upper, mu lower: the discharge hopper's row
            p_vf_hc_upper = float(w["p_vf"][-1])

    # --- the bottom ---------------------------------------------------------------------------
    hopper_ds = None
    bottom_vars = {}
    if bottom == "hopper":
        hopper_ds, c_b = _hopper(scene, led, calls, aac, (p_vf_hc, p_vf_hc_upper), gamma)
    else:
        c_b = led.add(
            "flat bottom",
            "C_b",
            "1.3 (class 1), 1.0 (classes 2, 3)",
            bottoms.default_bottom_magnifier(aac),
            "1",
            "6.1.2 (3)",
        )
        p_vft = c_b * p_vf_hc
        if cls == "slender":
            led.add(
                "flat bottom", "p_vft", "C_b p_vf(h_c), max vertical load", p_vft, "kPa", "6.2.2"
            )
            bottom_vars["p_vft"] = (p_vft, "vertical pressure on the flat bottom (uniform)")
        else:
            h_tp = led.add(
                "flat bottom",
                "h_tp",
                "(d_c/2) tan phi_r: the pile's height",
                walls.pile_height(d_c, b.phi_r),
                "m",
                "6.2.3",
            )
            q = bottoms.squat_flat_bottom(p_vft, gamma, aspect, h_tp, h_o, d_c)
            led.add(
                "flat bottom", "p_vb", "C_b p_vf(h_c), max vertical load", p_vft, "kPa", "6.2.3"
            )
            led.add("flat bottom", "p_vtp", "gamma h_tp", q["p_vtp"], "kPa", "6.2.3")
            led.add("flat bottom", "p_vho", "gamma h_o", q["p_vho"], "kPa", "6.2.3")
            led.add("flat bottom", "Delta p_sq", "p_vtp - p_vho", q["Delta_p_sq"], "kPa", "6.2.3")
            led.add(
                "flat bottom",
                "p_vsq",
                "p_vb + Delta p_sq (2 - h_c/d_c)/(2 - h_tp/d_c)",
                q["p_vsq"],
                "kPa",
                "6.2.3",
            )
            bottom_vars["p_vsq"] = (
                q["p_vsq"],
                "vertical pressure on the flat bottom at its centre",
            )
            bottom_vars["p_vb"] = (
                p_vft,
                "vertical pressure on the flat bottom from the walls' law",
            )
            if q["weight"] > 1:
                limits.append(
                    f"h_c/d_c = {aspect:.4g} is below h_tp/d_c = {h_tp / d_c:.4g}: the wall is "
                    "lower than the filling pile, and p_vsq extrapolates past p_vtp"
                )

    ds = _dataset(scene, z, cols, case_vars, hopper_ds, bottom_vars)
    ds.attrs.update(
        {
            "slenderness": cls,
            "action_class": aac,
            "action_class_given": int(s.action_class is not None),
            "wall_kind": wall_kind,
            "bottom": bottom,
            "aspect_ratio_h_c_d_c": aspect,
            "d_c_m": d_c,
            "h_c_m": h_c,
            "hydraulic_radius_m": r_h,
            "unit_weight_kN_m3": gamma,
            "capacity_t": capacity_t,
            "eccentricity_ratio_E": e_ratio,
            "filling_eccentricity_ratio_E_f": e_f_ratio,
            "C_h": c_h,
            "C_w": c_w,
            "C_pf": c_pf,
            "C_pe": c_pe,
            "C_b": c_b,
        }
    )
    if h_o is not None:
        ds.attrs["h_o_m"] = h_o
    if s_band is not None:
        ds.attrs["patch_height_s_m"] = s_band
    if zeta is not None:
        ds.attrs["zeta"] = zeta
    ds.attrs["limitations"] = "\n".join(limits) if limits else "none"
    ds.attrs["classification"] = "\n".join(
        f"{c.name}: {c.value} ({c.reason}; {c.clause})" for c in calls
    )
    return Design(ds, led, calls, limits)


def _hopper(scene, led, calls, aac, p_vf_hcs, gamma):
    """The hopper's two cases. ``p_vf_hcs``: the vertical wall's p_vf at the transition
    with K lower (the max-vertical-load case: filling) and with K upper, mu lower (the
    max-normal-pressure case: Table 3.1's row for the discharge case, the default reading;
    ``silo.hopper.p_vft: max_vertical_load`` takes the first for discharge too)."""
    p_vf_hc, p_vf_hc_upper = p_vf_hcs
    s, b = scene.silo, scene.bulk
    h = s.hopper
    part = "hopper"
    shape_s = 2 if s.shape == "circular" else 1
    kind = "conical" if shape_s == 2 else "wedge"
    beta, h_h, x_o = bottoms.hopper_geometry(s.d_c, h.outlet_diameter_m, h.height_m)
    led.add(part, "beta", "arctan((d_c - d_o) / (2 h))", math.degrees(beta), "deg", "6.1")
    led.add(part, "h_h", "(d_c/2) / tan beta: apex to transition", h_h, "m", "6.1, Fig. 6.2")
    led.add(part, "x_o", "(d_o/2) / tan beta: apex to outlet", x_o, "m", "6.1")
    led.add(part, "S", "2 conical, 1 wedge", shape_s, "1", "6.3")
    k = b.K_m / b.a_K
    mu_h_m = h.mu_m if h.mu_m is not None else b.mu_m
    a_mu_h = h.a_mu if h.a_mu is not None else b.a_mu
    mu_h = led.add(part, "mu_h", "mu_h,m / a_mu (lower)", mu_h_m / a_mu_h, "1", "Table 3.1")
    steep, call = classify.hopper_call(beta, k, mu_h)
    calls.append(call)
    led.add(
        part,
        "tan beta < (1-K)/(2 mu_h)",
        "steep test",
        "steep" if steep else "shallow",
        "",
        "6.1 (3)",
    )
    c_b = h.C_b if h.C_b is not None else bottoms.default_bottom_magnifier(aac)
    led.add(
        part,
        "C_b",
        "given" if h.C_b is not None else "1.3 (class 1), 1.0 (classes 2, 3)",
        c_b,
        "1",
        "6.1.2 (3)",
    )
    p_vft = led.add(
        part + ", filling", "p_vft", "C_b p_vf(h_c), max vertical load (K lower, mu lower)",
        c_b * p_vf_hc, "kPa", "6.1.2 (6.4), Table 3.1",
    )  # fmt: skip
    if h.p_vft == "table_row":
        p_vft_e = led.add(
            part + ", discharge", "p_vft",
            "C_b p_vf(h_c) with its row's K upper, mu lower (reading: table_row)",
            c_b * p_vf_hc_upper, "kPa", "6.1.2 (6.4), Table 3.1",
        )  # fmt: skip
    else:
        p_vft_e = led.add(
            part + ", discharge", "p_vft",
            "C_b p_vf(h_c), max vertical load, K lower (reading: max_vertical_load)",
            c_b * p_vf_hc, "kPa", "6.1.2 (6.4)",
        )  # fmt: skip
    # h_h - x_o is the hopper's height: its grid is bounded as the wall's depths are
    n_x = max(2, math.ceil((h_h - x_o) / scene.grid.dz_m) + 1)
    if n_x > MAX_POINTS:
        raise SceneError(
            f"silo.hopper.height_m = {h.height_m:g}: {n_x} points of grid.dz_m = "
            f"{scene.grid.dz_m:g} m; at most {MAX_POINTS} (a larger dz_m)"
        )
    x = np.linspace(x_o, h_h, n_x)
    mu_eff = led.add(
        part + ", filling",
        "mu_heff",
        "mu_h (steep); (1 - K)/(2 tan beta) (shallow)",
        bottoms.effective_friction(beta, k, mu_h, steep),
        "1",
        "6.3.2" if steep else "6.3.3",
    )
    f_f = led.add(
        part + ", filling",
        "F_f",
        "1 - b / (1 + tan beta / mu_heff), b = 0.2",
        bottoms.filling_ratio(beta, mu_eff),
        "1",
        "6.3.2",
    )
    n_f = led.add(
        part + ", filling",
        "n",
        "S (F_f mu_heff cot beta + F_f - 1)",
        bottoms.exponent(shape_s, f_f, mu_eff, beta),
        "1",
        "6.3, 6.3.2",
    )
    pv_f = bottoms.vertical_stress(x, gamma, h_h, n_f, p_vft)
    p_nf, p_tf = f_f * pv_f, mu_eff * f_f * pv_f
    if steep:
        phi_i = math.radians(b.phi_im * b.a_phi)
        led.add(
            part + ", discharge",
            "phi_i",
            "phi_im a_phi (upper)",
            math.degrees(phi_i),
            "deg",
            "Table 3.1",
        )
        f_e, eps, phi_wh = bottoms.discharge_ratio(beta, phi_i, mu_h)
        led.add(part + ", discharge", "phi_wh", "arctan mu_h", math.degrees(phi_wh), "deg", "6.3.3")
        led.add(
            part + ", discharge",
            "epsilon",
            "phi_wh + arcsin(sin phi_wh / sin phi_i)",
            math.degrees(eps),
            "deg",
            "6.3.3",
        )
        f_e = led.add(
            part + ", discharge",
            "F_e",
            "(1 + sin phi_i cos eps) / (1 - sin phi_i cos(2 beta + eps))",
            f_e,
            "1",
            "6.3.3",
        )
        n_e = led.add(
            part + ", discharge",
            "n",
            "S (F_e mu_h cot beta + F_e - 1)",
            bottoms.exponent(shape_s, f_e, mu_h, beta),
            "1",
            "6.3, 6.3.3",
        )
        pv_e = bottoms.vertical_stress(x, gamma, h_h, n_e, p_vft_e)
        p_ne, p_te = f_e * pv_e, mu_h * f_e * pv_e
        mu_e = mu_h
    else:
        led.add(
            part + ", discharge", "p_ne, p_te", "= p_nf, p_tf (shallow hopper)", "", "", "6.3.3"
        )
        f_e, n_e, pv_e, p_ne, p_te, mu_e = f_f, n_f, pv_f, p_nf, p_tf, mu_eff
    for situation, parts in (
        ("filling", (("p_v", pv_f), ("p_nf", p_nf), ("p_tf", p_tf))),
        ("discharge", (("p_v", pv_e), ("p_ne", p_ne), ("p_te", p_te))),
    ):
        for q, v in parts:
            for where, i in (("(h_h)", -1), ("(x_o)", 0)):
                what = "at the transition" if i else "at the outlet"
                led.add(f"{part}, {situation}", q + where, what, float(v[i]), "kPa", "6.3")
    nan = np.full_like(x, np.nan)

    def hv(fill, dis, long, units="kPa"):
        return (("hopper_case", "x"), np.array([fill, dis]), {"units": units, "long_name": long})

    ds = xr.Dataset(
        {
            "p_v": hv(pv_f, pv_e, "mean vertical stress in the hopper"),
            "p_nf": hv(p_nf, nan, "hopper wall normal pressure, filling (outwards)"),
            "p_tf": hv(p_tf, nan, "hopper wall frictional traction, filling (down the slope)"),
            "p_ne": hv(nan, p_ne, "hopper wall normal pressure, discharge (outwards)"),
            "p_te": hv(nan, p_te, "hopper wall frictional traction, discharge (down the slope)"),
        },
        coords={
            "hopper_case": ("hopper_case", list(HOPPER_CASES)),
            "x": (
                "x",
                x,
                {"units": "m", "long_name": "height above the hopper apex", "positive": "up"},
            ),
            "F_h": ("hopper_case", [f_f, f_e], {"units": "1", "long_name": "p_n / p_v (F_f, F_e)"}),
            "n_h": (
                "hopper_case",
                [n_f, n_e],
                {"units": "1", "long_name": "exponent n of the hopper's p_v (6.3)"},
            ),
            "mu_heff": (
                "hopper_case",
                [mu_eff, mu_e],
                {"units": "1", "long_name": "hopper wall friction used"},
            ),
        },
        attrs={
            "hopper_kind": kind,
            "hopper_steep": int(steep),
            "hopper_beta_deg": math.degrees(beta),
            "hopper_h_h_m": h_h,
            "hopper_x_o_m": x_o,
            "hopper_p_vft_kPa": p_vft,
            "hopper_p_vft_discharge_kPa": p_vft_e if steep else p_vft,
            "hopper_p_vft_reading": h.p_vft,
        },
    )
    return ds, c_b


def _dataset(scene, z, cols, case_vars, hopper_ds, bottom_vars) -> xr.Dataset:
    longs = {
        "p_hf": "horizontal filling pressure on the wall (outwards)",
        "p_wf": "wall frictional traction at filling (downwards on the wall)",
        "p_vf": "vertical stress in the solid at filling",
        "p_he": "horizontal discharge pressure on the wall (outwards)",
        "p_we": "wall frictional traction at discharge (downwards on the wall)",
        "p_pf": "filling patch pressure, if the patch is centred at this depth (outwards)",
        "p_pe": "discharge patch pressure, if the patch is centred at this depth (outwards)",
        "n_zSk_f": "vertical compressive force in the wall per unit circumference, filling",
        "n_zSk_e": "vertical compressive force in the wall per unit circumference, discharge",
        "p_hf_u": "filling pressure with the uniform increase for the patch (class 2)",
        "p_he_u": "discharge pressure with the uniform increase for the patch (class 2)",
    }
    data = {
        q: (
            ("load_case", "z"),
            np.array(v),
            {"units": "kN/m" if q.startswith("n_") else "kPa", "long_name": longs[q]},
        )
        for q, v in cols.items()
    }
    case_longs = {
        "z_o": ("m", "Janssen characteristic depth z_o"),
        "p_ho": ("kPa", "asymptotic horizontal pressure p_ho = gamma K z_o"),
        "z_p": ("m", "depth of the patch centre for F_pf, F_pe"),
        "F_pf": ("kN", "filling patch force (thin wall: total; thick wall: each square)"),
        "F_pe": ("kN", "discharge patch force (thin wall: total; thick wall: each square)"),
        "n": ("1", "exponent n of the squat-silo distribution Y_R"),
    }
    for q in ("z_o", "p_ho", "z_p", "F_pf", "F_pe", "n"):
        if q in case_vars:
            u, long = case_longs[q]
            data[q] = (
                ("load_case",),
                np.array(case_vars[q], float),
                {"units": u, "long_name": long},
            )
    for q, (v, long) in bottom_vars.items():
        data[q] = ((), v, {"units": "kPa", "long_name": long})
    ds = xr.Dataset(
        data,
        coords={
            "load_case": ("load_case", list(LOAD_CASES)),
            "z": (
                "z",
                z,
                {
                    "units": "m",
                    "long_name": "depth below the equivalent surface",
                    "positive": "down",
                    "axis": "Z",
                },
            ),
            "K": (
                "load_case",
                np.array(case_vars["K"]),
                {"units": "1", "long_name": "lateral pressure ratio"},
            ),
            "mu": (
                "load_case",
                np.array(case_vars["mu"]),
                {"units": "1", "long_name": "wall friction coefficient"},
            ),
        },
    )
    if hopper_ds is not None:
        # each variable is in one of the two: "override" keeps its own attributes
        ds = xr.merge([ds, hopper_ds], combine_attrs="override")
        ds.attrs = dict(hopper_ds.attrs)
    return ds
