"""What the correlated-friction model says beyond the paper (docs/figures.md).

    binstress study field-beyond [-o data/benchmarks/field_beyond.nc] [--realizations N]

Friction as random fields (pipeline.equilibrium.fields), phi 30 / delta 15, coefficient
coupling, cfl 0.45, nx 96 (the grid of the convergence study within ~10% of its finest,
docs/accuracy.md), the Figure 5 amplitude (std over 20 < y < 50 of the normalized
centreline sigma_yy, per realization; mean and SE):

- ``amp_ell``: against ell = 0.01 ... 1 D and 1e6 (one value per realization), zeta 0.1 on
  both frictions, both walls;
- ``amp_zeta``: against zeta at ell 0.1, both walls;
- ``calibration``: the paper wall over (zeta, ell), for the contour of the 15-20% the paper
  quotes from experiments;
- ``spectrum``: Figure 6 again at ell 0.1, wall-only, internal-only and both: Welch power of
  the centreline deviation over 20 < y < 50, mean and SE over realizations;
- ``deviation``: Figure 7 again at ell 0.1: the normalized deviation of the centreline
  sigma_yy at y = 50 from its ensemble mean, dx 0.02, paper wall, with its normality test.
"""

from __future__ import annotations

from datetime import UTC, datetime
from pathlib import Path

import numpy as np
import xarray as xr
from scipy import signal, stats

from ..provenance import code_version, machine_line
from ..store import write_atomic
from . import options
from .field_grid import field_problem as problem
from .noise_grid import CFL, WALLS, Y0, Y1
from .timing import march_threads

NAME = "field-beyond"
DATA = Path("data")
NX = 96
ELLS = (0.01, 0.02, 0.05, 0.1, 0.2, 0.5, 1.0, 1e6)
ZETAS = (0.05, 0.1, 0.2, 0.4)
CAL_ZETAS = (0.1, 0.2, 0.3, 0.4, 0.6)
CAL_ELLS = (0.02, 0.05, 0.1, 0.25, 0.5, 1.0)
CASES = {"both": (True, True), "internal": (True, False), "wall": (False, True)}
SEED = 5


def centreline(p, n_real: int, y_min: float) -> tuple[np.ndarray, np.ndarray]:
    """The centreline sigma_yy (y, realization) at the node levels with y >= y_min."""
    lv = np.arange(0, p.n_half + 1, 2)
    keep = lv[lv * p.dy >= y_min - 1e-12]
    parts, _ = march_threads(p, n_real, SEED, keep, np.array([p.nx // 2]), ("sigma_yy",))
    return np.concatenate([d["sigma_yy"][:, 0, :] for d in parts], axis=1), keep * p.dy


def amplitude(s: np.ndarray) -> tuple[float, float]:
    dev = (s - s.mean(axis=1, keepdims=True)) / s.mean(axis=1, keepdims=True)
    a = dev.std(axis=0)
    return float(a.mean()), float(a.std(ddof=1) / np.sqrt(a.size))


def main(argv: list[str] | None = None) -> None:
    ap = options.parser(NAME)
    ap.add_argument("-o", "--output", default=str(DATA / "benchmarks/field_beyond.nc"))
    ap.add_argument("--realizations", type=options.REALIZATIONS, default=64)
    ap.add_argument("--histogram-realizations", type=options.REALIZATIONS, default=2000)
    ap.add_argument("--quick", action="store_true", help="coarse and short (a smoke run)")
    args = ap.parse_args(argv)
    options.output_file(args.output)  # before any work
    n, nx, depth = args.realizations, NX, Y1
    n_hist, nx_hist = args.histogram_realizations, 50
    if args.quick:
        n, nx, depth, n_hist, nx_hist = min(n, 8), 12, 24.0, 64, 12
    y0 = Y0 if not args.quick else 12.0

    def amp(wall, zeta, ell, **kw):
        s, _ = centreline(problem(wall, zeta, ell, nx=nx, depth=depth, **kw), n, y0)
        return amplitude(s)

    a_ell = np.array([[amp(w, 0.1, e) for e in ELLS] for w in WALLS])  # (wall, ell, 2)
    print("amplitude vs ell:", np.round(a_ell[..., 0], 4).tolist(), flush=True)
    a_zeta = np.array([[amp(w, z, 0.1) for z in ZETAS] for w in WALLS])
    print("amplitude vs zeta:", np.round(a_zeta[..., 0], 4).tolist(), flush=True)
    cal = np.array([[amp("paper", z, e) for e in CAL_ELLS] for z in CAL_ZETAS])
    print("calibration:", np.round(cal[..., 0], 4).tolist(), flush=True)

    # Figure 6 again: spectra of the centreline deviation, per realization, at ell 0.1
    spec, spec_se, a_case = [], [], []
    k0 = None  # the wavenumbers of the first wall; the others' spectra are put onto them
    for case, (internal, walls) in CASES.items():
        row, row_se, row_a = [], [], []
        for w in WALLS:
            s, y = centreline(problem(w, 0.1, 0.1, internal, walls, nx=nx, depth=depth), n, y0)
            dev = (s - s.mean(axis=1, keepdims=True)) / s.mean(axis=1, keepdims=True)
            dy = float(y[1] - y[0])
            k, pw = signal.welch(dev, fs=1.0 / dy, axis=0, nperseg=min(256, dev.shape[0]))
            row.append(pw.mean(axis=1))
            row_se.append(pw.std(axis=1, ddof=1) / np.sqrt(pw.shape[1]))
            row_a.append(amplitude(s))
            # the grids of the two walls differ in dy: interpolate onto the paper wall's k
            if k0 is None:
                k0 = k
            else:
                row[-1] = np.interp(k0, k, row[-1])
                row_se[-1] = np.interp(k0, k, row_se[-1])
        spec.append(row)
        spec_se.append(row_se)
        a_case.append(row_a)
        print(f"spectrum {case}: amplitude {np.round(np.array(row_a)[:, 0], 4)}", flush=True)
    a_case = np.array(a_case)

    # Figure 7 again: the deviation at y = depth, paper wall, dx 0.02
    p7 = problem("paper", 0.1, 0.1, nx=nx_hist, depth=depth)
    s7, _ = centreline(p7, n_hist, depth)
    s7 = s7[-1]
    d7 = (s7 - s7.mean()) / s7.mean()
    normal = stats.normaltest(d7)
    print(
        f"deviation at y = {depth:g}: std {d7.std():.4f}, skew {stats.skew(d7):.3f}, excess "
        f"kurtosis {stats.kurtosis(d7):.3f}, normaltest p = {normal.pvalue:.3g}",
        flush=True,
    )

    amp_attrs = {"long_name": "std of the normalized centerline sigma_yy, 20 < y < 50"}
    ds = xr.Dataset(
        {
            "amp_ell": (("wall", "ell"), a_ell[..., 0], amp_attrs),
            "amp_ell_se": (
                ("wall", "ell"),
                a_ell[..., 1],
                {"long_name": "Monte Carlo standard error of amp_ell"},
            ),
            "amp_zeta": (("wall", "zeta"), a_zeta[..., 0], amp_attrs),
            "amp_zeta_se": (
                ("wall", "zeta"),
                a_zeta[..., 1],
                {"long_name": "Monte Carlo standard error of amp_zeta"},
            ),
            "calibration": (("cal_zeta", "cal_ell"), cal[..., 0], amp_attrs),
            "calibration_se": (
                ("cal_zeta", "cal_ell"),
                cal[..., 1],
                {"long_name": "Monte Carlo standard error of calibration"},
            ),
            "spectrum": (
                ("case", "wall", "wavenumber"),
                np.array(spec),
                {"long_name": "Welch power of the normalized centerline deviation, mean"},
            ),
            "spectrum_se": (
                ("case", "wall", "wavenumber"),
                np.array(spec_se),
                {"long_name": "Monte Carlo standard error of spectrum"},
            ),
            "amp_case": (("case", "wall"), a_case[..., 0], amp_attrs),
            "amp_case_se": (
                ("case", "wall"),
                a_case[..., 1],
                {"long_name": "Monte Carlo standard error of amp_case"},
            ),
            "deviation": (
                ("sample",),
                d7,
                {"long_name": "normalized deviation of centerline sigma_yy at the bottom"},
            ),
        },
        coords={
            "wall": list(WALLS),
            "ell": ("ell", np.array(ELLS), {"units": "D", "long_name": "correlation length"}),
            "zeta": ("zeta", np.array(ZETAS), {"long_name": "relative spread (ell 0.1)"}),
            "cal_zeta": ("cal_zeta", np.array(CAL_ZETAS), {"long_name": "relative spread zeta"}),
            "cal_ell": (
                "cal_ell",
                np.array(CAL_ELLS),
                {"units": "D", "long_name": "correlation length"},
            ),
            "case": list(CASES),
            "wavenumber": ("wavenumber", k0, {"units": "1/D", "long_name": "cycles per D"}),
        },
        attrs={
            "title": "binstress: the correlated-friction model beyond the paper",
            "date": datetime.now(UTC).strftime("%Y-%m-%d"),
            "machine": machine_line(),
            "scene": f"phi 30, delta 15, coefficient coupling, cfl {CFL}, nx {nx}; "
            f"histogram: paper wall, nx {nx_hist}, {n_hist} realizations",
            "realizations": n,
            "seed": SEED,
            "deviation_depth": depth,
            "deviation_std": float(d7.std()),
            "deviation_skewness": float(stats.skew(d7)),
            "deviation_excess_kurtosis": float(stats.kurtosis(d7)),
            "normaltest_pvalue": float(normal.pvalue),
        },
    )
    out = Path(args.output)
    write_atomic(ds.assign_attrs(code_version()), out)
    print(f"wrote {out}")
