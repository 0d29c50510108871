"""Which spread of wall friction the code's patch load covers: a (cov, ell) sweep.

    binstress study loads-sweep [-o data/benchmarks/loads_sweep.nc] [--realizations N]

The wheat silo of params/scenes/wheat.yaml (d_c 6 m, h_c 24 m; ``--scene`` another) with
random wall friction mu(z) = mu_m (1 + cov g(z)) (pipeline.loads): for each (cov, ell), the
largest ratio over z of the 95% quantile of p_h to the patch-inclusive design pressure
(1 + C_pf) p_hf (max normal pressure case), the same against p_hf, and q95/mean at the
bottom beside 1 + C_pf. Where the first ratio reaches 1, the code's filling patch load no
longer covers the 95% quantile.
"""

from __future__ import annotations

from datetime import UTC, datetime
from pathlib import Path

import numpy as np
import xarray as xr

from ..loads import design_loads, stochastic_loads
from ..provenance import code_version, machine_line
from ..scene import read_yaml
from ..silo import validate_loads
from ..store import write_atomic
from . import options

NAME = "loads-sweep"
COVS = (0.05, 0.1, 0.15, 0.2, 0.3, 0.4)
ELLS_M = (0.25, 0.5, 1.0, 2.0, 4.0, 8.0, 16.0)
SCENE = "params/scenes/wheat.yaml"  # the silo and bulk solid, from the repository root


def main(argv: list[str] | None = None) -> None:
    ap = options.parser(NAME)
    ap.add_argument("-o", "--output", default="data/benchmarks/loads_sweep.nc")
    ap.add_argument("--realizations", type=options.REALIZATIONS, default=4000)
    ap.add_argument("--scene", default=SCENE, help="a design-load scene (silo, bulk)")
    args = ap.parse_args(argv)
    options.output_file(args.output)  # before any work
    wheat = {**read_yaml(args.scene), "name": "wheat_sweep", "model": "janssen-sde"}
    shape = (len(COVS), len(ELLS_M))
    r_patch, r_fill, q_mean, p_patch, clipped = (np.full(shape, np.nan) for _ in range(5))
    design = None
    for i, cov in enumerate(COVS):
        for j, ell in enumerate(ELLS_M):
            raw = {
                **wheat,
                "effects": {"wall_friction_noise": {"cov": cov, "correlation_length_m": ell}},
                "ensemble": {"realizations": args.realizations, "chunk": 1000, "seed": 11},
            }
            scene = validate_loads(raw)
            design = design_loads(scene) if design is None else design
            ds = stochastic_loads(scene, design)
            p_d = design.p_hf.sel(load_case="max_normal_pressure").values[1:]
            q95 = ds.p_h_q95.values[1:]
            r_patch[i, j] = np.max(q95 / ((1 + design.attrs["C_pf"]) * p_d))
            r_fill[i, j] = np.max(q95 / p_d)
            q_mean[i, j] = float(ds.q95_over_mean[-1])
            p_patch[i, j] = float(ds.exceed_patch.max())
            clipped[i, j] = ds.attrs["clipped_rate_fraction"]
            print(
                f"cov {cov:4.2f} ell {ell:5.2f} m: q95/((1+C_pf) p_hf) {r_patch[i, j]:.4f}, "
                f"q95/p_hf {r_fill[i, j]:.4f}, q95/mean {q_mean[i, j]:.4f}, "
                f"P(> patch) {p_patch[i, j]:.4f}, clipped {clipped[i, j]:.2e}",
                flush=True,
            )
    dims = ("cov", "ell")
    out = xr.Dataset(
        {
            "q95_over_patch_design": (
                dims,
                r_patch,
                {"units": "1", "long_name": "max over z of q95(p_h) / ((1 + C_pf) p_hf)"},
            ),
            "q95_over_filling_design": (
                dims,
                r_fill,
                {"units": "1", "long_name": "max over z of q95(p_h) / p_hf"},
            ),
            "q95_over_mean_bottom": (
                dims,
                q_mean,
                {"units": "1", "long_name": "q95(p_h) / mean(p_h) at z = h_c"},
            ),
            "exceed_patch_max": (
                dims,
                p_patch,
                {"units": "1", "long_name": "max over z of P(p_h > (1 + C_pf) p_hf)"},
            ),
            "clipped_fraction": (
                dims,
                clipped,
                {"units": "1", "long_name": "fraction of step ends with mu clipped at 0"},
            ),
        },
        coords={
            "cov": ("cov", np.array(COVS), {"units": "1", "long_name": "cov of mu"}),
            "ell": ("ell", np.array(ELLS_M), {"units": "m", "long_name": "correlation length"}),
        },
        attrs={
            "title": "binstress: the (cov, ell) at which q95 of p_h reaches the patch load",
            "Conventions": "CF-1.11",
            "history": f"{datetime.now(UTC).isoformat(timespec='seconds')}: binstress study {NAME}",
            "date": datetime.now(UTC).strftime("%Y-%m-%d"),
            "machine": machine_line(),
            "scene": "wheat, d_c 6 m, h_c 24 m, dz 0.1 m, K_m, mu_m with random mu",
            "realizations": args.realizations,
            "seed": 11,
            "C_pf": design.attrs["C_pf"],
        },
    )
    path = Path(args.output)
    write_atomic(out.assign_attrs(code_version()), path)
    print(f"wrote {path}")
