"""What each elementary function of the fields costs and how accurate it is, on each target.

    python benchmarks/bench_elementary.py [--targets native,haswell]

The correlated fields draw their normals by Box-Muller (log, sqrt, sin/cos of Philox words)
and read u = Phi(g) - 1/2 (a polynomial for log erfcx, times exp); all are polynomials that
vectorize (pipeline/vecmath.py, pipeline/equilibrium/fields.py). For each, in float64 and
float32: the largest error against numpy/scipy on a dense grid of its domain, and the cost
per call in a loop over 4,096 values (in cache, one thread; the functions take turns in 15
rounds of 200 calls, each the best of its rounds).
Beside them, Phi at the accuracy it had before (1e-11: a degree-13 log erfcx on [0, 5] and
a degree-11 exp, defined here), so the price of accuracy is measured in the same run. Then
the effect of Phi's error where a user reads it: the shift of the mean and the standard
deviation of sigma_yy over 300 realizations of a fully random scene with fields, kernel
against the oracle with scipy's Phi, in units of their Monte Carlo standard errors.

Writes data/benchmarks/elementary.json (docs/accuracy.md, "Elementary functions"). With
``--targets`` each target runs in its own process (``haswell``: NUMBA_CPU_NAME=haswell,
AVX2 with FMA), into one file keyed by target.
"""

from __future__ import annotations

import argparse
import math
import time
from pathlib import Path

import numba
import numpy as np
import scipy.special as sp

from pipeline import vecmath as vm
from pipeline.equilibrium import fields as fld
from pipeline.inner import entry
from pipeline.studies.targets import by_target, record_head, write_record

OUT = Path(__file__).resolve().parents[1] / "data" / "benchmarks" / "elementary.json"
N = 4096


def fit_log_erfcx(z_clamp: float, degree: int, iters: int = 40) -> tuple[np.ndarray, float]:
    """Monomial coefficients of P(s), s = 2 z / z_clamp - 1, fitting log erfcx(z) on
    [0, z_clamp] with P(-1) = 0 (P = (s + 1) q): Lawson's iteration toward the minimax of the
    error it makes in Phi, erfc(z)/2 |P - log erfcx|. Returns (coefficients, the largest
    error of Phi - 1/2 on 400,001 points, the clamp's erfc(z_clamp)/2 included)."""
    z = np.linspace(0.0, z_clamp, 40_001)
    s = 2.0 * z / z_clamp - 1.0
    y, w = np.log(sp.erfcx(z)), 0.5 * sp.erfc(z)
    v = np.polynomial.chebyshev.chebvander(s, degree - 1) * (s + 1.0)[:, None]
    ww = np.ones_like(z)
    for _ in range(iters):
        c, *_ = np.linalg.lstsq(v * (w * np.sqrt(ww))[:, None], y * w * np.sqrt(ww), rcond=None)
        e = np.abs(w * (v @ c - y))
        ww = ww * e / e.max() + 1e-30
    coef = np.polynomial.polynomial.polymul([1.0, 1.0], np.polynomial.chebyshev.cheb2poly(c))
    zz = np.linspace(0.0, z_clamp, 400_001)
    p = np.polynomial.polynomial.polyval(2.0 * zz / z_clamp - 1.0, coef)
    err = np.abs(0.5 * np.exp(p - zz * zz) - 0.5 * sp.erfc(zz)).max()
    return coef, float(max(err, 0.5 * sp.erfc(z_clamp)))


# Phi at 1e-11, for the price of accuracy: a degree-13 log erfcx on [0, 5], a degree-11 exp
_P13 = tuple(float(c) for c in fit_log_erfcx(5.0, 13)[0])
_EXP11 = tuple(1.0 / math.factorial(j) for j in range(12))


@numba.njit(inline="always", error_model="numpy")
def _exp11(x):
    n = np.floor(vm.fma(x, 1.4426950408889634, 0.5))
    r = vm.fma(n, -1.9082149292705877e-10, vm.fma(n, -0.6931471803691238, x))
    c = _EXP11
    r2 = r * r
    r4 = r2 * r2
    b0 = vm.fma(vm.fma(c[3], r, c[2]), r2, vm.fma(c[1], r, c[0]))
    b1 = vm.fma(vm.fma(c[7], r, c[6]), r2, vm.fma(c[5], r, c[4]))
    b2 = vm.fma(vm.fma(c[11], r, c[10]), r2, vm.fma(c[9], r, c[8]))
    return vm.fma(vm.fma(b2, r4, b1), r4, b0) * vm.pow2_f64(np.int32(n))


@numba.njit(inline="always", error_model="numpy")
def _phi_1e11(g):
    z = min(abs(g) * vm.SQRT_HALF, 5.0)
    s = vm.fma(z, 0.4, -1.0)
    c = _P13
    s2 = s * s
    s4 = s2 * s2
    s8 = s4 * s4
    b0 = vm.fma(vm.fma(c[3], s, c[2]), s2, vm.fma(c[1], s, c[0]))
    b1 = vm.fma(vm.fma(c[7], s, c[6]), s2, vm.fma(c[5], s, c[4]))
    b2 = vm.fma(vm.fma(c[11], s, c[10]), s2, vm.fma(c[9], s, c[8]))
    b3 = vm.fma(c[13], s, c[12])
    p = vm.fma(vm.fma(b3, s4, b2), s8, vm.fma(b1, s4, b0))
    return (np.float64(g >= 0.0) * 2.0 - 1.0) * (0.5 - 0.5 * _exp11(p - z * z))


# as the kernels are compiled: error_model="numpy" (a division has no zero check, which
# would keep the loop scalar)
_njit = numba.njit(nogil=True, error_model="numpy")


def _loop(f):
    @_njit
    def run(x, out):
        for i in range(x.size):
            out[i] = f(x[i])

    return run


def _loop2(f):
    @_njit
    def run(x, out):
        for i in range(x.size):
            a, b = f(x[i])
            out[i] = a + b

    return run


FUNCTIONS = {  # name: (kernel function, one output or a pair, float32, domain)
    "phi": (fld.centered_cdf, 1, False, (-9.0, 9.0)),
    "phi_at_1e-11": (_phi_1e11, 1, False, (-9.0, 9.0)),
    "exp": (vm.exp_neg, 1, False, (-16.5, 0.0)),
    "log": (vm.log_unit, 1, False, (2.0**-33, 1.0)),
    "sincos_2pi": (vm.sincos_2pi, 2, False, (-0.5, 0.5)),
    "phi_float32": (fld.centered_cdf32, 1, True, (-9.0, 9.0)),
    "exp_float32": (vm.exp32, 1, True, (-16.5, 0.0)),
    "log_float32": (vm.log_unit32, 1, True, (2.0**-33, 1.0)),
    "sincos_2pi_float32": (vm.sincos_2pi32, 2, True, (-0.5, 0.5)),
}


def _reference(name: str, x: np.ndarray):
    base = name.removesuffix("_float32")
    if base.startswith("phi"):
        return sp.ndtr(x) - 0.5
    if base == "exp":
        return np.exp(x)
    if base == "log":
        return np.log(x)
    return np.sin(2 * np.pi * x), np.cos(2 * np.pi * x)


def _errors(name: str, f, pair: bool, f32: bool, lo: float, hi: float) -> float:
    """The largest error on 200,001 points: relative for exp and log (log: to max(|log|, 1)),
    absolute for Phi - 1/2 and sin/cos."""
    dt = np.float32 if f32 else np.float64
    x = np.geomspace(lo, hi, 200_001) if name.startswith("log") else np.linspace(lo, hi, 200_001)
    x = x.astype(dt)
    xd = x.astype(float)
    ref = _reference(name, xd)
    if pair:

        @_njit
        def both(x, a, b):
            for i in range(x.size):
                a[i], b[i] = f(x[i])

        a, b = np.empty_like(x), np.empty_like(x)
        both(x, a, b)
        return float(max(np.abs(a - ref[0]).max(), np.abs(b - ref[1]).max()))
    out = np.empty_like(x)
    _loop(f)(x, out)
    if name.startswith("exp"):
        return float(np.abs(out / ref - 1.0).max())
    if name.startswith("log"):
        return float((np.abs(out - ref) / np.maximum(np.abs(ref), 1.0)).max())
    return float(np.abs(out - ref).max())


def _costs(rounds: int = 15, calls: int = 200) -> dict[str, float]:
    """ns per call of every function, in a loop over N values (one thread, in cache): the
    functions take turns within each round (a host's drift between rounds cancels in the
    comparison), and each cost is the best of its rounds."""
    runs = {}
    for name, (f, k, f32, (lo, hi)) in FUNCTIONS.items():
        dt = np.float32 if f32 else np.float64
        x = np.random.default_rng(1).uniform(lo, hi, N).astype(dt)
        run = (_loop2 if k == 2 else _loop)(f)
        run(x, np.empty_like(x))
        runs[name] = (run, x, np.empty_like(x))
    best = dict.fromkeys(runs, math.inf)
    for _ in range(rounds):
        for name, (run, x, out) in runs.items():
            t = time.perf_counter()
            for _ in range(calls):
                run(x, out)
            best[name] = min(best[name], (time.perf_counter() - t) / (calls * N) * 1e9)
    return best


def _normal_cost(f32: bool) -> float:
    """ns per standard normal: Philox words, Box-Muller (log, sqrt, sin/cos), for a block of
    realizations as the fields draw them."""
    n_real = 1024
    buf = np.zeros((8 if f32 else 5, n_real), np.float32 if f32 else np.float64)
    fn = entry(fld.normals32 if f32 else fld.normals64)  # inner functions: compiled here
    fn(buf, 0, 1, 0, 3, 1, 2)
    best = math.inf
    for _ in range(7):
        t = time.perf_counter()
        for b in range(400):
            fn(buf, b, 1, 0, 3, 1, 2)
        best = min(best, (time.perf_counter() - t) / (400 * 4 * n_real) * 1e9)
    return best


def statistics_shift() -> dict[str, float]:
    """Phi's error in the unit a user reads: sigma_yy's mean and standard deviation at the
    bottom nodes, kernel against the oracle (scipy's Phi), over 300 realizations, in
    standard errors (the largest over the nodes)."""
    from pipeline.equilibrium import reference
    from pipeline.equilibrium.problem import build_problem
    from pipeline.equilibrium.solver import march

    ell = {"ell_phi": (0.1, 0.1), "ell_delta": 0.1, "ell_rho": (0.1, 0.1)}
    zeta = {"zeta_phi": 0.2, "zeta_delta": 0.2, "zeta_rho": 0.1}
    p = build_problem(30, 15, wall="paper", dx=0.05, depth=1.0, **zeta, **ell)
    n, last = 300, np.array([p.n_half - p.n_half % 2])
    k = march(p, range(n), 2, last, np.arange(p.nx + 1), ("sigma_yy",))["sigma_yy"][0]
    r = reference.march(p, n, seed=2, keep=last).sigma_yy[0]
    k = k[: r.shape[0]]
    std = r.std(axis=1, ddof=1)
    return {
        "max_abs_stress_difference": float(np.abs(k - r).max()),
        "mean_shift_in_se": float((np.abs(k.mean(1) - r.mean(1)) / (std / math.sqrt(n))).max()),
        "std_shift_in_se": float(
            (np.abs(k.std(1, ddof=1) - std) / (std / math.sqrt(2 * (n - 1)))).max()
        ),
    }


def measure() -> dict:
    rec = {
        **record_head("elementary functions of the correlated fields: error and cost per call"),
        "method": f"loop over {N} values, one thread, best of 15 rounds of 200 calls, the "
        "functions in turn within a round; errors on "
        "200,001 points of each domain (exp, log: relative; Phi - 1/2, sin/cos: absolute)",
        "functions": {},
    }
    costs = _costs()
    for name, (f, k, f32, (lo, hi)) in FUNCTIONS.items():
        rec["functions"][name] = {
            "domain": [lo, hi],
            "max_error": _errors(name, f, k == 2, f32, lo, hi),
            "ns_per_call": costs[name],
        }
        print(f"  {name:20s} error {rec['functions'][name]['max_error']:.2e}  "
              f"{rec['functions'][name]['ns_per_call']:.2f} ns", flush=True)  # fmt: skip
    rec["normal_ns"] = {"float64": _normal_cost(False), "float32": _normal_cost(True)}
    print(f"  normal (Box-Muller)  {rec['normal_ns']['float64']:.2f} ns float64, "
          f"{rec['normal_ns']['float32']:.2f} ns float32", flush=True)  # fmt: skip
    rec["statistics_shift"] = statistics_shift()
    print(f"  statistics shift: {rec['statistics_shift']}", flush=True)
    return rec


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--targets", help="comma-separated: native, haswell (each in its process)")
    ap.add_argument("--out", type=Path, default=None, help=argparse.SUPPRESS)
    args = ap.parse_args()
    if args.targets:
        by_target(__file__, args.targets.split(","), [], OUT)
    else:
        write_record(measure(), args.out, OUT)


if __name__ == "__main__":
    main()
