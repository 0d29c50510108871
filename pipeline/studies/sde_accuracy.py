"""What accuracy costs for the stochastic Janssen equation (Pitman 1997, Section 2).

    binstress study sde-accuracy [-o data/benchmarks/sde_accuracy.nc] [--quick]

phi 30 / delta 15, s(0) = 0, depth Y = 2 D. Two noises: random wall friction (multiplicative,
eps_f = 0.5) and random packing density (additive, eps_d = 0.5).

Step size. Euler-Maruyama and Milstein at dy = Y/16 ... Y/1024 (halving) on the same Brownian
paths as a Milstein reference at dy = Y/4096 (``substeps`` sums the fine increments):

- strong error E|s_dy(Y) - s_ref(Y)|;
- weak errors of the mean and of the variance, E[s_dy] - E[s_ref] and Var s_dy - Var s_ref,
  estimated with common random numbers (their standard errors are stored; the reference's own
  bias against the exact moments of pipeline.janssen.closed_forms is stored too, with its
  standard error).

Seconds are those of a production run (substeps = 1: no fine increments to sum) of the same
dy and realizations, on one core, the best of three.

Realizations. For the friction noise at dy = Y/256, Milstein: the Monte Carlo standard error of
the mean and of the std at Y against the number of realizations N = 10^2 ... 10^5 and the
seconds it took, beside the actual error against the exact moments.
"""

from __future__ import annotations

import time
from datetime import UTC, datetime
from pathlib import Path

import numpy as np
import xarray as xr

from ..janssen import closed_forms as janssen
from ..janssen.sde import SdeProblem, simulate
from ..provenance import code_version, machine_line
from ..store import write_atomic
from . import options

NAME = "sde-accuracy"

DATA = Path("data")
PHI, DELTA, Y, EPS = 30.0, 15.0, 2.0, 0.5
N_FINE = 4096
SCHEMES = ("euler", "milstein")
SEED = 11


def problems() -> dict[str, SdeProblem]:
    a = janssen.alpha(PHI, DELTA)
    return {
        "friction": SdeProblem(alpha=a, eps_friction=EPS),
        "density": SdeProblem(alpha=a, eps_density=EPS),
    }


def timed(problem, dy, nsteps, n_real, scheme, repeats=3):
    """A production run (substeps = 1) and its best time of ``repeats``."""
    best = np.inf
    for _ in range(repeats):
        t = time.perf_counter()
        x = simulate(
            problem, dy, nsteps, range(n_real), SEED, scheme, [nsteps], check_domain=False
        )[0]
        best = min(best, time.perf_counter() - t)
    return x, best


def main(argv: list[str] | None = None) -> None:
    ap = options.parser(NAME)
    ap.add_argument("-o", "--output", default=str(DATA / "benchmarks/sde_accuracy.nc"))
    ap.add_argument("--quick", action="store_true", help="fewer paths and steps (a smoke run)")
    args = ap.parse_args(argv)
    options.output_file(args.output)  # before any work
    n_paths = 2000 if args.quick else 20000
    steps = np.array([16, 32, 64] if args.quick else [16, 32, 64, 128, 256, 512, 1024])
    ns = np.array([100, 1000, 10000] if args.quick else [100, 1000, 10000, 100000])
    probs = problems()
    shape = (len(probs), len(SCHEMES), steps.size)
    out = {
        k: np.full(shape, np.nan)
        for k in ("strong", "strong_se", "weak_mean", "weak_mean_se", "weak_var", "weak_var_se")
    }
    secs = np.full(shape, np.nan)
    ref_bias = {k: np.full(len(probs), np.nan) for k in ("mean", "mean_se", "var", "var_se")}
    for ip, (name, prob) in enumerate(probs.items()):
        simulate(prob, Y / 4, 4, range(4), SEED, "milstein", [4], check_domain=False)  # compile
        simulate(prob, Y / 4, 4, range(4), SEED, "euler", [4], check_domain=False)
        ref = simulate(prob, Y / N_FINE, N_FINE, range(n_paths), SEED, "milstein", [N_FINE])[0]
        m_ex, s_ex = janssen.moments(Y, prob.alpha, prob.eps_friction, prob.eps_density)
        dm = ref - m_ex
        ref_bias["mean"][ip] = ref.mean() - m_ex
        ref_bias["mean_se"][ip] = ref.std(ddof=1) / np.sqrt(n_paths)
        ref_bias["var"][ip] = ref.var(ddof=1) - s_ex**2
        ref_bias["var_se"][ip] = np.sqrt(np.mean(dm**4) - np.mean(dm**2) ** 2) / np.sqrt(n_paths)
        print(
            f"{name}: reference mean {ref.mean():.5f} (exact {float(m_ex):.5f}, "
            f"SE {ref_bias['mean_se'][ip]:.1e}), var {ref.var(ddof=1):.5f} "
            f"(exact {float(s_ex) ** 2:.5f}, SE {ref_bias['var_se'][ip]:.1e})"
        )
        for js, scheme in enumerate(SCHEMES):
            for kn, nsteps in enumerate(steps):
                x = simulate(
                    prob,
                    Y / nsteps,
                    nsteps,
                    range(n_paths),
                    SEED,
                    scheme,
                    [nsteps],
                    N_FINE // nsteps,
                    check_domain=False,  # the scheme's errors as they are
                )[0]
                d = x - ref
                d2 = (x - x.mean()) ** 2 - (ref - ref.mean()) ** 2
                out["strong"][ip, js, kn] = np.abs(d).mean()
                out["strong_se"][ip, js, kn] = np.abs(d).std(ddof=1) / np.sqrt(n_paths)
                out["weak_mean"][ip, js, kn] = d.mean()
                out["weak_mean_se"][ip, js, kn] = d.std(ddof=1) / np.sqrt(n_paths)
                out["weak_var"][ip, js, kn] = d2.mean()
                out["weak_var_se"][ip, js, kn] = d2.std(ddof=1) / np.sqrt(n_paths)
                _, secs[ip, js, kn] = timed(prob, Y / nsteps, nsteps, n_paths, scheme)
                print(
                    f"{name:8s} {scheme:8s} dy = Y/{nsteps:4d}: strong "
                    f"{out['strong'][ip, js, kn]:.2e}  weak mean "
                    f"{out['weak_mean'][ip, js, kn]:+.2e} ± {out['weak_mean_se'][ip, js, kn]:.0e}"
                    f"  weak var {out['weak_var'][ip, js, kn]:+.2e} ± "
                    f"{out['weak_var_se'][ip, js, kn]:.0e}  {secs[ip, js, kn]:.3f} s"
                )

    # Monte Carlo error against realizations, friction noise, Milstein, dy = Y/256
    prob = probs["friction"]
    m_ex, s_ex = janssen.moments(Y, prob.alpha, prob.eps_friction)
    mc = {k: np.full(ns.size, np.nan) for k in ("se_mean", "se_std", "err_mean", "err_std", "s")}
    for i, n in enumerate(ns):
        x, mc["s"][i] = timed(prob, Y / 256, 256, int(n), "milstein")
        sd = x.std(ddof=1)
        mc["se_mean"][i] = sd / np.sqrt(n)
        mc["se_std"][i] = np.sqrt(np.mean((x - x.mean()) ** 4) - sd**4) / (2 * sd * np.sqrt(n))
        mc["err_mean"][i] = abs(x.mean() - m_ex)
        mc["err_std"][i] = abs(sd - s_ex)
        print(
            f"N = {n:6d}: SE(mean) {mc['se_mean'][i]:.1e} (error {mc['err_mean'][i]:.1e}), "
            f"SE(std) {mc['se_std'][i]:.1e} (error {mc['err_std'][i]:.1e}), {mc['s'][i]:.3f} s"
        )
    # one more digit = 100x the realizations (SE ~ N^-1/2); its cost from the time growth
    # between the two largest N (small N are dominated by fixed costs and timer noise)
    slope = np.polyfit(np.log10(ns), np.log10(mc["se_mean"]), 1)[0]
    growth = np.log10(mc["s"][-1] / mc["s"][-2]) / np.log10(ns[-1] / ns[-2])
    per_digit = 100.0**growth
    print(
        f"SE ~ N^{slope:.2f}; time ~ N^{growth:.2f} at the largest N: each extra digit costs "
        f"{per_digit:.0f}x the time"
    )

    dims = ("noise", "scheme", "dy")
    attrs_of = {
        "strong": ("E|s_dy - s_ref| at y = Y", "rho g D"),
        "weak_mean": ("E[s_dy] - E[s_ref] (common random numbers)", "rho g D"),
        "weak_var": ("Var s_dy - Var s_ref (common random numbers)", "(rho g D)^2"),
    }
    data = {}
    for k, (long_name, units) in attrs_of.items():
        data[k] = (dims, out[k], {"long_name": long_name, "units": units})
        data[f"{k}_se"] = (dims, out[f"{k}_se"], {"long_name": f"standard error of {k}"})
    data["seconds"] = (dims, secs, {"units": "s", "long_name": "production run, 1 core"})
    for k, v in ref_bias.items():
        data[f"reference_bias_{k}"] = ("noise", v, {"long_name": f"reference vs exact: {k}"})
    mc_dims = ("realizations",)
    data["mc_se_mean"] = (mc_dims, mc["se_mean"], {"long_name": "SE of the mean at Y"})
    data["mc_se_std"] = (mc_dims, mc["se_std"], {"long_name": "SE of the std at Y"})
    data["mc_error_mean"] = (mc_dims, mc["err_mean"], {"long_name": "|mean - exact mean|"})
    data["mc_error_std"] = (mc_dims, mc["err_std"], {"long_name": "|std - exact std|"})
    data["mc_seconds"] = (mc_dims, mc["s"], {"units": "s", "long_name": "1 core"})
    ds = xr.Dataset(
        data,
        coords={
            "noise": list(probs),
            "scheme": list(SCHEMES),
            "dy": ("dy", Y / steps, {"units": "D"}),
            "realizations": ("realizations", ns, {"long_name": "Monte Carlo sample size N"}),
        },
        attrs={
            "title": "binstress: SDE work-precision (stochastic Janssen equation)",
            "date": datetime.now(UTC).strftime("%Y-%m-%d"),
            "machine": machine_line() + "; timings on 1 core",
            "phi": PHI,
            "delta": DELTA,
            "depth": Y,
            "eps": EPS,
            "paths": n_paths,
            "reference": f"Milstein at dy = Y/{N_FINE}, same Brownian paths",
            "seed": SEED,
            "mc_seconds_per_digit": per_digit,
        },
    )
    dst = Path(args.output)
    write_atomic(ds.assign_attrs(code_version()), dst)
    print(f"wrote {dst}")
