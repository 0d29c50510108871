"""Distributions of normalized loads: the q-model's weights and the continuum's stresses on
the same footing (Pitman 1997, Figure 7 and the q-model it is set against).

A load normalized to its mean, v = s / mean(s) at a depth (mean over realizations and kept
positions), has for the q-model with uniform q the mean-field law (Coppersmith et al. 1996)

    P(v) = N^N v^(N-1) exp(-N v) / (N - 1)!,   variance 1/N, exponential tail of rate N,

and for the continuum a Gaussian. Every statistic here that pools positions of one
realization (they are correlated) takes its standard error over realizations (a ratio
estimator, linearized); the tests of shape use one position a realization (the centre), so
that their samples are independent.
"""

from __future__ import annotations

import math

import numpy as np
import xarray as xr

# the tail is fitted above this many means (the mean-field law is exponential there to
# within its power-law prefactor v^(N-1), which the fit's rate absorbs only in part)
TAIL_FROM = 2.0
MIN_TAIL = 20  # tail samples a fit needs


def load_variable(ds: xr.Dataset) -> str:
    """The load a result holds: the q-model's weight ``w`` or the continuum's ``sigma_yy``."""
    for name in ("w", "sigma_yy"):
        if name in ds:
            return name
    raise ValueError("no load to take the distribution of (w or sigma_yy)")


def mean_field_density(v: np.ndarray, n: int) -> np.ndarray:
    """The q-model's mean-field P(v) for uniform q and N neighbours."""
    v = np.asarray(v, dtype=float)
    return n**n * v ** (n - 1) * np.exp(-n * v) / math.factorial(n - 1)


def mean_field_tail_rate(n: int, above: float = TAIL_FROM) -> float:
    """The rate :func:`tail_rate` fits to the mean-field law itself (the law is Gamma(N, N):
    its excess over ``above`` has mean (N/N) Q(N + 1, N above) / Q(N, N above) - above,
    Q the regularized upper incomplete gamma). Below N: the prefactor v^(N-1) fattens the
    tail the fit sees."""
    from scipy.special import gammaincc

    x = n * above
    excess = gammaincc(n + 1, x) / gammaincc(n, x) - above
    return float(1.0 / excess)


def _ratio_se(num: np.ndarray, den: np.ndarray) -> tuple[float, float]:
    """sum(num) / sum(den) over realizations and its standard error (linearized)."""
    num, den = np.asarray(num, float), np.asarray(den, float)
    r = num.sum() / den.sum()
    k = len(num)
    if k < 2 or den.sum() == 0:
        return float(r), float("nan")
    resid = num - r * den
    se = np.sqrt(k / (k - 1) * np.sum(resid**2)) / den.sum()
    return float(r), float(se)


def variance(v: np.ndarray) -> tuple[float, float]:
    """Var v over a (realization, position) sample of mean 1, and its standard error over
    realizations."""
    sq = ((v - 1.0) ** 2).sum(axis=1)
    return _ratio_se(sq, np.full(v.shape[0], float(v.shape[1])))


def tail_rate(v: np.ndarray, above: float = TAIL_FROM) -> tuple[float, float, int]:
    """The rate b of P(v) ~ exp(-b v) above ``above`` (the exponential's MLE, the count of
    the tail over its excess), its standard error over realizations, and the tail's size."""
    over = v > above
    count = over.sum(axis=1)
    excess = np.where(over, v - above, 0.0).sum(axis=1)
    n = int(count.sum())
    if n < MIN_TAIL:
        return float("nan"), float("nan"), n
    rate, se = _ratio_se(count, excess)
    return rate, se, n


def gaussian_against_gamma(sample: np.ndarray) -> dict[str, float]:
    """Likelihood ratio of a Gamma fit (shape, location, scale) against a Gaussian fit of
    independent values; the Gaussian is the Gamma's limit of infinite shape, so 2 log LR
    is referred to chi-squared with one degree of freedom (conservative at that boundary).
    A small p rejects the Gaussian in favour of a skewed, exponential-tailed law."""
    from scipy import stats

    x = np.asarray(sample, float)
    x = x[np.isfinite(x)]
    if len(x) < 20 or np.std(x) == 0:
        return {
            "lr_statistic": float("nan"),
            "lr_pvalue": float("nan"),
            "gamma_shape": float("nan"),
        }
    ll_norm = np.sum(stats.norm.logpdf(x, np.mean(x), np.std(x)))
    skew = stats.skew(x)
    if abs(skew) < 1e-3:  # no skew: the Gamma fit runs off to infinite shape (the Gaussian)
        return {"lr_statistic": 0.0, "lr_pvalue": 1.0, "gamma_shape": float("inf")}
    # a Gamma of the sample's sign of skew: fit -x when it leans left
    y = x if skew > 0 else -x
    shape0 = max(4.0 / skew**2, 0.5)
    a, loc, scale = stats.gamma.fit(y, shape0, loc=np.mean(y) - np.sqrt(shape0) * np.std(y))
    ll_gamma = np.sum(stats.gamma.logpdf(y, a, loc, scale))
    lr = max(0.0, 2.0 * (ll_gamma - ll_norm))
    return {
        "lr_statistic": float(lr),
        "lr_pvalue": float(stats.chi2.sf(lr, 1)),
        "gamma_shape": float(a),
    }


def distribution(ds: xr.Dataset, bins: int = 60) -> xr.Dataset:
    """P(v) of the load normalized to its mean at every kept depth of a result, with the
    variance, the exponential tail's rate (both with standard errors over realizations), the
    Gaussian-against-Gamma test of the centre position and, for a q-model with uniform q,
    the mean-field law beside it."""
    name = load_variable(ds)
    s = ds[name].transpose("realization", "y", ...)
    s = s.stack(position=[d for d in s.dims if d not in ("realization", "y")])
    n_real = s.sizes["realization"]
    if n_real < 2:
        raise ValueError(f"{n_real} realization: a distribution needs at least 2")
    values = s.values  # (realization, y, position)
    edges = np.linspace(0.0, 6.0, bins + 1)
    centers = 0.5 * (edges[1:] + edges[:-1])
    width = edges[1] - edges[0]
    # the shape on a common scale: z = (v - 1) / std(v), whatever the spread
    z_edges = np.linspace(-5.0, 8.0, 53)
    z_centers = 0.5 * (z_edges[1:] + z_edges[:-1])
    centre = int(np.argmin(np.abs(ds.x.values))) if "x" in ds.dims else 0
    names = ("density", "density_z", "variance", "variance_se", "tail_rate", "tail_rate_se")
    names += ("tail_count",)
    rows = {k: [] for k in (*names, "lr_statistic", "lr_pvalue", "gamma_shape")}
    for i in range(values.shape[1]):
        mean = np.mean(values[:, i, :])
        if not mean > 0:  # the free surface carries no load: no distribution of v there
            rows["density"].append(np.full(bins, np.nan))
            rows["density_z"].append(np.full(z_centers.size, np.nan))
            for k in (*names[2:], "lr_statistic", "lr_pvalue", "gamma_shape"):
                rows[k].append(np.nan)
            continue
        v = values[:, i, :] / mean
        counts, _ = np.histogram(v.ravel(), bins=edges)
        rows["density"].append(counts / (v.size * width))
        var, var_se = variance(v)
        if var > 0:
            z_counts, _ = np.histogram((v.ravel() - 1.0) / np.sqrt(var), bins=z_edges)
            rows["density_z"].append(z_counts / (v.size * (z_edges[1] - z_edges[0])))
        else:  # every value the same: no shape to put on the common scale
            rows["density_z"].append(np.full(z_centers.size, np.nan))
        rate, rate_se, n_tail = tail_rate(v)
        rows["variance"].append(var)
        rows["variance_se"].append(var_se)
        rows["tail_rate"].append(rate)
        rows["tail_rate_se"].append(rate_se)
        rows["tail_count"].append(n_tail)
        for k, val in gaussian_against_gamma(v[:, centre if v.shape[1] > centre else 0]).items():
            rows[k].append(val)
    long = {
        "variance": "variance of v",
        "variance_se": "standard error of the variance over realizations",
        "tail_rate": f"rate b of P(v) ~ exp(-b v) for v > {TAIL_FROM} (exponential MLE)",
        "tail_rate_se": "standard error of the tail rate over realizations",
        "tail_count": "values in the tail",
        "lr_statistic": "2 log likelihood ratio, Gamma against Gaussian (centre position)",
        "lr_pvalue": "p-value of the Gaussian against the Gamma (chi-squared, 1 dof)",
        "gamma_shape": "shape of the fitted Gamma (infinite: the Gaussian)",
    }
    data = {k: ("y", rows[k], {"units": "1", "long_name": text}) for k, text in long.items()}
    data["density"] = (
        ("y", "v"),
        np.array(rows["density"]),
        {"units": "1", "long_name": "probability density of v = load / mean load"},
    )
    data["density_z"] = (
        ("y", "z"),
        np.array(rows["density_z"]),
        {"units": "1", "long_name": "probability density of z = (v - 1) / std(v)"},
    )
    out = xr.Dataset(
        data,
        coords={
            "y": ("y", ds.y.values, dict(ds.y.attrs)),
            "v": ("v", centers, {"units": "1", "long_name": "load over its mean, v"}),
            "z": ("z", z_centers, {"units": "1", "long_name": "standardized load (v - 1) / std"}),
        },
    )
    if "layer" in ds.coords:
        out = out.assign_coords(layer=("y", ds.layer.values, dict(ds.layer.attrs)))
    attrs = {
        **ds.attrs,
        "product": "distribution",
        "load": name,
        "realizations": n_real,
        "tail_from": TAIL_FROM,
    }
    if ds.attrs.get("q_distribution") == "uniform":
        n = int(ds.attrs["neighbours"])
        out["mean_field"] = (
            "v",
            mean_field_density(centers, n),
            {"units": "1", "long_name": f"mean-field P(v) = N^N v^(N-1) exp(-N v)/(N-1)!, N = {n}"},
        )
        attrs["mean_field_variance"] = 1.0 / n
        attrs["mean_field_tail_rate"] = mean_field_tail_rate(n)
    out.attrs = attrs
    return out
