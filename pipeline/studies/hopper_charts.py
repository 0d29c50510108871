"""Jenike's mass-flow chart of the cone and the odds of funnel flow (docs/hopper.md).

    binstress study hopper-charts [-o data/products/hopper_charts.nc]

1. theta_c(delta, phi_w) over delta 30-70 and phi_w 5-40 deg in 1 deg steps (41 x 36), by
   the existence limit of the radial stress field, beside the closed form.
2. P(funnel flow) of a cone designed at theta_c(mean phi_w) minus a margin of 0-12 deg when
   phi_w is normal about its mean with a spread of 1, 2 or 3 deg, at delta 40 and 50 deg and
   a mean phi_w of 20 deg: 1 - Phi((phi_crit - mean) / std), phi_crit from the chart, and
   the customary 3 deg margin's P(funnel) and the margin P(funnel) = 1e-3 needs.
"""

from __future__ import annotations

from datetime import UTC, datetime
from pathlib import Path

import numpy as np
import xarray as xr

from ..hopper import boundary, reliability
from ..provenance import code_version, machine_line
from ..store import write_atomic
from . import options

NAME = "hopper-charts"
SPREADS = (1.0, 2.0, 3.0)
DELTAS = (40.0, 50.0)
MEAN = 20.0
MARGINS = np.linspace(0.0, 12.0, 49)


def compute() -> xr.Dataset:
    ch = boundary.chart(workers=2)
    cf = boundary.closed_form(ch.delta_deg[:, None], ch.phi_w_deg[None, :])
    fine = boundary.chart(np.array(DELTAS), np.arange(0.0, 45.0, 0.5))
    pf = np.full((len(DELTAS), len(SPREADS), MARGINS.size), np.nan)
    need = np.full((len(DELTAS), len(SPREADS)), np.nan)
    for i, d in enumerate(DELTAS):
        tc = float(fine.at(d, MEAN))
        for j, s in enumerate(SPREADS):
            pf[i, j] = [reliability.p_funnel_normal(fine, tc - m, d, MEAN, s) for m in MARGINS]
            need[i, j] = reliability.margin_for(fine, d, MEAN, s, 1e-3)
    deg = {"units": "degree"}
    return xr.Dataset(
        {
            "theta_c": (("delta", "phi_w"), ch.theta_c,
                        {**deg, "long_name": "mass-flow limit theta_c of the cone (Jenike)"}),
            "theta_c_closed_form": (("delta", "phi_w"), cf,
                                    {**deg, "long_name": "theta_c by the closed form"}),
            "p_funnel": (("delta_odds", "spread", "margin"), pf,
                         {"units": "1", "long_name": "P(funnel flow) at theta_c(mean) - margin"}),
            "margin_for_1e-3": (("delta_odds", "spread"), need,
                                {**deg, "long_name": "margin for P(funnel flow) = 1e-3"}),
        },
        coords={
            "delta": ("delta", ch.delta_deg, {**deg, "long_name": "effective angle delta"}),
            "phi_w": ("phi_w", ch.phi_w_deg, {**deg, "long_name": "wall friction angle"}),
            "delta_odds": ("delta_odds", np.array(DELTAS), deg),
            "spread": ("spread", np.array(SPREADS), {**deg, "long_name": "std of phi_w"}),
            "margin": ("margin", MARGINS, deg),
        },
        attrs={
            "Conventions": "CF-1.11",
            "title": "binstress study hopper-charts",
            "source": f"binstress {code_version()['binstress_version']}",
            "mean_wall_friction_deg": MEAN,
            "machine": machine_line(),
            "date": datetime.now(UTC).strftime("%Y-%m-%d"),
            **code_version(),
        },
    )  # fmt: skip


def main(argv: list[str] | None = None) -> None:
    ap = options.parser(NAME, __doc__)
    ap.add_argument("-o", "--output", default="data/products/hopper_charts.nc")
    args = ap.parse_args(argv)
    out = Path(args.output)
    ds = compute()
    write_atomic(ds, out)
    print(out)
