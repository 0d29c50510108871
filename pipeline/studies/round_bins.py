"""Round bins beside the paper's plane slot (issue #27; docs/figures.md, "Round bins").

    binstress study round-bins [-o data/benchmarks/round_bins.nc] [--realizations N] [--quick]

1. Deterministic, phi 30 / delta 15, both walls, plane and round (dx 0.01, depth 12 D):
   the centreline sigma_zz, the wall sigma_rr and sigma_rz against depth; the saturated
   values; the depth at which the cross-section mean sigma_zz reaches 1 - 1/e of its
   saturation (z63); the oscillation period of the centreline (zero crossings of its
   deviation from a quadratic trend over 2 < y < 8); the cross-section mean against Janssen
   with the K the solution implies (K = (A/U) / (mu mean_sat), A/U = 1/2 for the slot per
   unit length, 1/4 for the cylinder, mu = tan delta).
2. Fluctuations: Figure 5's amplitude (std over 20 < y < 50 of the normalized centreline
   sigma_zz, per realization; mean and SE), plane and round, both walls: against zeta
   (node-wise friction, internal and wall, dx 0.02) and against ell (friction fields, zeta
   0.1, dx 1/96).
3. The Eurocode beside the full solution: the wheat silo of params/scenes/wheat.yaml (d 6 m,
   h_c 24 m: depth 4 D) through the round solver (phi = phi_im, delta = atan mu_m, Coulomb
   wall, active state), its wall normal stress in kPa beside EN 1991-4's p_hf of the three
   filling load cases.
"""

from __future__ import annotations

from datetime import UTC, datetime
from pathlib import Path

import numpy as np
import xarray as xr

from ..equilibrium import geometry as geo
from ..equilibrium.problem import build_problem
from ..equilibrium.solver import march
from ..provenance import code_version, machine_line
from ..store import write_atomic
from . import options
from .timing import march_threads

NAME = "round-bins"
DATA = Path("data")
GEOMETRIES = ("plane", "axisymmetric")
WALLS = ("paper", "coulomb")
ZETAS = (0.05, 0.1, 0.2)
ELLS = (0.02, 0.05, 0.1, 0.2, 0.5)
Y0, Y1 = 20.0, 50.0
SEED = 11
WHEAT = "params/scenes/wheat.yaml"


def hydraulic_radius(geometry: str) -> float:
    """A/U in D: the slot per unit length (two walls) 1/2, the cylinder 1/4."""
    return 0.25 if geometry == "axisymmetric" else 0.5


def cross_section_mean(b: np.ndarray, nx: int, geometry: str) -> np.ndarray:
    """The cross-section mean of sigma_zz at the nodes (levels, nodes): the trapezoid rule
    across the slot; 4 sum W_k b_k over the round bin's node cells (int |x| dx = 1/4)."""
    if geometry == "axisymmetric":
        return 4.0 * b @ geo.node_cells(nx).w
    w = np.full(nx + 1, 1.0 / nx)
    w[[0, -1]] *= 0.5
    return b @ w


def period(v: np.ndarray, y: np.ndarray) -> float:
    """Twice the mean spacing of the zero crossings of v's deviation from a quadratic trend
    (nan with fewer than four crossings)."""
    d = v - np.polyval(np.polyfit(y, v, 2), y)
    i = np.where(np.diff(np.sign(d)) != 0)[0]
    if len(i) < 4:
        return float("nan")
    yc = y[i] - d[i] * (y[i + 1] - y[i]) / (d[i + 1] - d[i])
    return float(2 * (yc[-1] - yc[0]) / (len(yc) - 1))


def predicted_period(p) -> float:
    """One crossing of the diameter along the + characteristic of the saturated state,
    int dx / lambda_+(x) (the corner wave of Fig. 2a; docs/figures.md), with the saturated
    state of either geometry (:mod:`pipeline.equilibrium.saturated`)."""
    from ..equilibrium import pointwise as pw
    from ..equilibrium.saturated import saturated_plane, saturated_round

    x = np.linspace(-0.5, 0.5, 4001)
    sat = saturated_round if p.round else saturated_plane
    _, c, b, _ = sat(p, np.abs(x))[:4]
    c = np.sign(x) * c
    s = np.sin(p.phi)
    a_c, a_b = pw.jacobian_d(c, b, s, 1.0 / (1.0 - s * s), p.branch)
    lam_plus = 0.5 * (a_c + np.sqrt(a_c * a_c + 4.0 * a_b))
    return float(np.trapezoid(1.0 / lam_plus, x))


def deterministic(wall: str, geometry: str, nx: int, depth: float) -> dict:
    p = build_problem(30, 15, wall=wall, dx=1 / nx, depth=depth, geometry=geometry)
    lv = np.arange(0, p.n_half + 1, 2)
    d = march(p, range(1), 0, lv, np.arange(nx + 1), ("sigma_xx", "sigma_xy", "sigma_yy"))
    y = lv * p.dy
    b = d["sigma_yy"][:, :, 0]
    mean = cross_section_mean(b, nx, geometry)
    sat = mean[-1]
    z63 = float(np.interp((1 - np.exp(-1)) * sat, mean, y))
    k = hydraulic_radius(geometry) / (np.tan(p.delta) * sat)
    janssen = sat * -np.expm1(-y / sat)  # z_0 = (A/U)/(K mu) = mean_sat with this K
    w = (y >= 2) & (y <= 8)
    return {
        "y": y,
        "centre": b[:, nx // 2],
        "wall_rr": d["sigma_xx"][:, -1, 0],
        "wall_rz": d["sigma_xy"][:, -1, 0],
        "mean": mean,
        "janssen": janssen,
        "saturated": (b[-1, nx // 2], d["sigma_xx"][-1, -1, 0], d["sigma_xy"][-1, -1, 0], sat),
        "z63": z63,
        "K": k,
        "janssen_max_rel": float(np.max(np.abs(mean - janssen)) / sat),
        "period": period(b[w, nx // 2], y[w]),
        "predicted_period": predicted_period(p),
    }


def fluctuation_problem(wall, geometry, zeta, ell, nx, depth):
    kw = {"ell_phi": (ell, ell), "ell_delta": ell} if ell else {}
    return build_problem(
        30, 15, wall=wall, dx=1 / nx, cfl=0.45, depth=depth, zeta_phi=zeta, zeta_delta=zeta,
        geometry=geometry, **kw,
    )  # fmt: skip


def amplitude(p, n_real: int, y0: float) -> np.ndarray:
    """Figure 5's amplitude: per realization the std over y >= y0 of the centreline
    sigma_zz normalized by its ensemble mean at each depth; (mean, SE) over realizations;
    then the same at mid-radius (x = 1/4) and the centreline's std not normalized (rho g D):
    shape (3, 2)."""
    lv = np.arange(0, p.n_half + 1, 2)
    keep = lv[lv * p.dy >= y0 - 1e-12]
    nodes = np.array([p.nx // 2, (3 * p.nx) // 4])
    parts, _ = march_threads(p, n_real, SEED, keep, nodes, ("sigma_yy",))
    s = np.concatenate([d["sigma_yy"] for d in parts], axis=2)  # (y, node, R)
    mean = s.mean(axis=2, keepdims=True)
    rel = ((s - mean) / mean).std(axis=0)  # (node, R)
    ab = (s[:, 0] - mean[:, 0]).std(axis=0)
    out = [(a.mean(), a.std(ddof=1) / np.sqrt(a.size)) for a in (rel[0], rel[1], ab)]
    return np.array(out)


def eurocode(nx: int) -> dict:
    """The wheat silo through the round solver beside the code's p_hf, in kPa."""
    from ..loads import design_loads
    from ..scene import read_yaml
    from ..silo import validate_loads

    scene = validate_loads(read_yaml(WHEAT))
    s, b = scene.silo, scene.bulk
    d_c = s.diameter_m
    delta = np.degrees(np.arctan(b.mu_m))
    p = build_problem(
        b.phi_im, delta, wall="coulomb", state="active", dx=1 / nx, depth=s.height_m / d_c,
        geometry="axisymmetric",
    )  # fmt: skip
    lv = np.arange(0, p.n_half + 1, 2)
    d = march(p, range(1), 0, lv, np.arange(nx + 1), ("sigma_xx", "sigma_yy"))
    scale = b.unit_weight_kN_m3 * d_c  # rho g D in kPa
    y_m = lv * p.dy * d_c
    design = design_loads(scene)
    z = design.z.values
    wall = np.interp(z, y_m, d["sigma_xx"][:, -1, 0]) * scale
    mean = np.interp(z, y_m, cross_section_mean(d["sigma_yy"][:, :, 0], nx, "axisymmetric"))
    mean *= scale
    with np.errstate(invalid="ignore", divide="ignore"):
        k_solution = np.where(mean > 0, wall / mean, np.nan)
    p_hf = design.p_hf.values  # (load_case, z)
    diff = wall[None, :] - p_hf
    return {
        "z": z,
        "wall": wall,
        "mean": mean,
        "K_solution": k_solution,
        "p_hf": p_hf,
        "load_case": design.load_case.values,
        "K_code": design.K.values,
        "delta_deg": delta,
        "worst_depth": z[np.argmax(np.abs(diff), axis=1)],
        "worst_diff": diff[np.arange(diff.shape[0]), np.argmax(np.abs(diff), axis=1)],
    }


def main(argv: list[str] | None = None) -> None:
    ap = options.parser(NAME)
    ap.add_argument("-o", "--output", default=str(DATA / "benchmarks/round_bins.nc"))
    ap.add_argument("--realizations", type=options.REALIZATIONS, default=32)
    ap.add_argument("--quick", action="store_true", help="coarse and short (a smoke run)")
    args = ap.parse_args(argv)
    options.output_file(args.output)  # before any work
    n = args.realizations
    nx_det, depth_det, nx_z, nx_l, y0, y1 = 100, 12.0, 50, 96, Y0, Y1
    if args.quick:
        n, nx_det, depth_det, nx_z, nx_l, y0, y1 = min(n, 8), 26, 6.0, 12, 12, 6.0, 12.0

    det = {(w, g): deterministic(w, g, nx_det, depth_det) for w in WALLS for g in GEOMETRIES}
    for (w, g), r in det.items():
        c, rr, rz, m = r["saturated"]
        print(
            f"{w} {g}: saturated centre {c:.4f}, wall s_rr {rr:.4f}, s_rz {rz:.4f}, mean "
            f"{m:.4f}; z63 {r['z63']:.3f} D; period {r['period']:.3f} D (characteristics: "
            f"{r['predicted_period']:.3f}); K {r['K']:.3f} "
            f"(Janssen within {r['janssen_max_rel']:.3%} of saturation)",
            flush=True,
        )
    a_zeta = np.array([[[amplitude(fluctuation_problem(w, g, z, None, nx_z, y1), n, y0)
                         for z in ZETAS] for g in GEOMETRIES] for w in WALLS])  # fmt: skip
    print("amplitude vs zeta (wall, geometry, zeta):", np.round(a_zeta[..., 0, 0], 5).tolist())
    print("  at mid-radius:", np.round(a_zeta[..., 1, 0], 5).tolist())
    print("  centreline, not normalized:", np.round(a_zeta[..., 2, 0], 5).tolist())
    a_ell = np.array([[[amplitude(fluctuation_problem(w, g, 0.1, e, nx_l, y1), n, y0)
                        for e in ELLS] for g in GEOMETRIES] for w in WALLS])  # fmt: skip
    print("amplitude vs ell (wall, geometry, ell):", np.round(a_ell[..., 0, 0], 5).tolist())
    print("  at mid-radius:", np.round(a_ell[..., 1, 0], 5).tolist())
    ec = eurocode(50)
    for i, case in enumerate(ec["load_case"]):
        print(
            f"wheat, {case}: code K {ec['K_code'][i]:.4f}; at z = 24 m p_hf "
            f"{ec['p_hf'][i, -1]:.2f} kPa, solution {ec['wall'][-1]:.2f} kPa; largest "
            f"difference {ec['worst_diff'][i]:+.2f} kPa at z = {ec['worst_depth'][i]:.1f} m",
            flush=True,
        )

    n_y = max(len(r["y"]) for r in det.values())

    def padded(key):
        out = np.full((len(WALLS), len(GEOMETRIES), n_y), np.nan)
        for i, w in enumerate(WALLS):
            for j, g in enumerate(GEOMETRIES):
                v = det[w, g][key]
                out[i, j, : len(v)] = v
        return out

    def scalar(fn, long, units="rho g D"):
        v = np.array([[fn(det[w, g]) for g in GEOMETRIES] for w in WALLS])
        return (("wall", "geometry"), v, {"long_name": long, "units": units})

    amp = {"long_name": "std of the normalized centerline sigma_zz, 20 < y < 50"}
    ds = xr.Dataset(
        {
            "depth_y": (("wall", "geometry", "level"), padded("y"),
                        {"units": "D", "long_name": "depth of the kept level"}),
            "centre_zz": (("wall", "geometry", "level"), padded("centre"),
                          {"long_name": "centreline sigma_zz", "units": "rho g D"}),
            "wall_rr": (("wall", "geometry", "level"), padded("wall_rr"),
                        {"long_name": "wall normal stress sigma_rr", "units": "rho g D"}),
            "wall_rz": (("wall", "geometry", "level"), padded("wall_rz"),
                        {"long_name": "wall shear stress sigma_rz", "units": "rho g D"}),
            "mean_zz": (("wall", "geometry", "level"), padded("mean"),
                        {"long_name": "cross-section mean sigma_zz", "units": "rho g D"}),
            "janssen_zz": (("wall", "geometry", "level"), padded("janssen"),
                           {"long_name": "Janssen mean with the solution's K", "units": "rho g D"}),
            "sat_centre_zz": scalar(lambda r: r["saturated"][0], "centreline sigma_zz, deepest"),
            "sat_wall_rr": scalar(lambda r: r["saturated"][1], "wall sigma_rr, deepest level"),
            "sat_wall_rz": scalar(lambda r: r["saturated"][2], "wall sigma_rz, deepest level"),
            "sat_mean_zz": scalar(lambda r: r["saturated"][3], "mean sigma_zz, deepest level"),
            "z63": scalar(lambda r: r["z63"], "depth of 1 - 1/e of the saturated mean", "D"),
            "period": scalar(lambda r: r["period"], "centreline oscillation period", "D"),
            "predicted_period": scalar(
                lambda r: r["predicted_period"], "int dx / lambda_+ over the saturated state", "D"
            ),
            "K_implied": scalar(lambda r: r["K"], "Janssen K the solution implies", "1"),
            "janssen_max_rel": scalar(
                lambda r: r["janssen_max_rel"], "largest |mean - Janssen| over saturation", "1"
            ),
            "amp_zeta": (("wall", "geometry", "zeta"), a_zeta[..., 0, 0], amp),
            "amp_zeta_se": (("wall", "geometry", "zeta"), a_zeta[..., 0, 1],
                            {"long_name": "Monte Carlo standard error of amp_zeta"}),
            "amp_zeta_mid": (("wall", "geometry", "zeta"), a_zeta[..., 1, 0],
                             {"long_name": "amp_zeta at mid-radius, x = 1/4"}),
            "amp_zeta_mid_se": (("wall", "geometry", "zeta"), a_zeta[..., 1, 1],
                                {"long_name": "Monte Carlo standard error of amp_zeta_mid"}),
            "amp_zeta_abs": (("wall", "geometry", "zeta"), a_zeta[..., 2, 0],
                             {"long_name": "std of the centreline sigma_zz, not normalized",
                              "units": "rho g D"}),
            "amp_zeta_abs_se": (("wall", "geometry", "zeta"), a_zeta[..., 2, 1],
                                {"long_name": "Monte Carlo standard error of amp_zeta_abs"}),
            "amp_ell": (("wall", "geometry", "ell"), a_ell[..., 0, 0], amp),
            "amp_ell_se": (("wall", "geometry", "ell"), a_ell[..., 0, 1],
                           {"long_name": "Monte Carlo standard error of amp_ell"}),
            "amp_ell_mid": (("wall", "geometry", "ell"), a_ell[..., 1, 0],
                            {"long_name": "amp_ell at mid-radius, x = 1/4"}),
            "amp_ell_mid_se": (("wall", "geometry", "ell"), a_ell[..., 1, 1],
                               {"long_name": "Monte Carlo standard error of amp_ell_mid"}),
            "wheat_wall": (("z",), ec["wall"], {"units": "kPa",
                           "long_name": "wall normal stress of the round solution"}),
            "wheat_mean": (("z",), ec["mean"], {"units": "kPa",
                           "long_name": "cross-section mean vertical stress, round solution"}),
            "wheat_K": (("z",), ec["K_solution"], {"units": "1",
                        "long_name": "wall normal stress over the mean vertical stress"}),
            "wheat_p_hf": (("load_case", "z"), ec["p_hf"], {"units": "kPa",
                           "long_name": "EN 1991-4 filling pressure p_hf"}),
            "wheat_worst_depth": (("load_case",), ec["worst_depth"],
                                  {"units": "m", "long_name": "depth where they differ most"}),
            "wheat_worst_diff": (("load_case",), ec["worst_diff"], {"units": "kPa",
                                 "long_name": "solution - p_hf where they differ most"}),
        },
        coords={
            "wall": ("wall", list(WALLS), {"long_name": "wall reading"}),
            "geometry": ("geometry", list(GEOMETRIES), {"long_name": "bin geometry"}),
            "zeta": ("zeta", list(ZETAS), {"units": "1", "long_name": "relative spread"}),
            "ell": ("ell", list(ELLS), {"units": "D", "long_name": "correlation length"}),
            "z": ("z", ec["z"], {"units": "m", "positive": "down", "axis": "Z",
                                 "long_name": "depth below the equivalent surface"}),
            "load_case": ("load_case", ec["load_case"], {"long_name": "EN 1991-4 load case"}),
            "K_code": ("load_case", ec["K_code"], {"units": "1", "long_name": "the code's K"}),
        },
        attrs={
            "title": "binstress study round-bins: round bins beside the plane slot",
            "Conventions": "CF-1.11",
            "source": f"binstress {code_version()['binstress_version']}",
            "phi_deg": 30.0,
            "delta_deg": 15.0,
            "nx_deterministic": nx_det,
            "nx_zeta": nx_z,
            "nx_ell": nx_l,
            "realizations": n,
            "seed": SEED,
            "window": f"{y0:g} < y < {y1:g}",
            "wheat_delta_deg": ec["delta_deg"],
            "wheat_state": "active",
            "date": datetime.now(UTC).strftime("%Y-%m-%d"),
            "machine": machine_line(),
            **code_version(),
        },
    )  # fmt: skip
    print(write_atomic(ds, args.output))
