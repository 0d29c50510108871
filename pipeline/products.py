"""Reductions of result datasets to products: labelled, with their own metadata.

Each function takes and returns :class:`xarray.Dataset` objects and works on dask-backed
data as well as in-memory data.
"""

from __future__ import annotations

import numpy as np
import xarray as xr

from .distributions import distribution  # noqa: F401  (a product: binstress reduce)
from .janssen import closed_forms as janssen
from .models.registry import SPECS
from .units import model_unit


def ensemble_moments(ds: xr.Dataset, var: str = "sigma_bar") -> xr.Dataset:
    """Ensemble mean and standard deviation over ``realization`` with Monte Carlo errors.

    For a Janssen-SDE run, the exact moments (:func:`pipeline.janssen.closed_forms.moments`) and the
    paper's saturation approximation are added beside them for comparison, computed from the
    parameters the run recorded (``alpha``, ``eps_friction``, ``eps_density``).

    Returns
    -------
    xarray.Dataset
        ``mean``, ``std``, ``mean_se`` (std / sqrt N) and ``std_se`` (from the sample fourth
        moment: sqrt((m4 - s^4) / N) / (2 s)) along ``y``; ``exact_mean``, ``exact_std`` and,
        with friction noise only, ``saturation_std``.
    """
    x = ds[var]
    n = x.sizes["realization"]
    mean = x.mean("realization")
    std = x.std("realization", ddof=1)
    m4 = ((x - mean) ** 4).mean("realization")
    with np.errstate(invalid="ignore", divide="ignore"):
        std_se = np.sqrt(np.maximum(m4 - std**4, 0) / n) / (2 * std)
    units = model_unit(x.attrs)
    out = xr.Dataset(
        {
            "mean": mean.assign_attrs(units=units, long_name=f"ensemble mean of {var}"),
            "std": std.assign_attrs(units=units, long_name=f"ensemble standard deviation of {var}"),
            "mean_se": (std / np.sqrt(n)).assign_attrs(
                units=units, long_name="Monte Carlo standard error of the mean"
            ),
            "std_se": std_se.fillna(0.0).assign_attrs(
                units=units, long_name="Monte Carlo standard error of the standard deviation"
            ),
        }
    )
    if {"alpha", "eps_friction", "eps_density"} <= set(ds.coords):
        a, ef, ed = (float(ds[k]) for k in ("alpha", "eps_friction", "eps_density"))
        lf, ld = (float(ds[k]) if k in ds.coords else 0.0 for k in ("ell_friction", "ell_density"))
        if lf or ld:  # Ornstein-Uhlenbeck noise (pipeline.janssen.ou)
            em, es = janssen.correlated_moments(ds.y.values, a, ef, lf or 1.0, ed, ld or 1.0)
        else:
            em, es = janssen.moments(ds.y.values, a, ef, ed)
        out["exact_mean"] = ("y", em, {"units": units, "long_name": "exact mean (Janssen)"})
        out["exact_std"] = ("y", es, {"units": units, "long_name": "exact standard deviation"})
        if ef > 0 and ed == 0 and not (lf or ld):
            phi, delta = float(ds.phi), float(ds.delta)
            sat = janssen.saturation_approximation_std(ds.y.values, phi, delta, ef)
            out["saturation_std"] = (
                "y",
                sat,
                {"units": units, "long_name": "paper's saturation approximation of std"},
            )
    out.attrs = {
        **{k: v for k, v in ds.attrs.items() if k != "title"},
        "title": f"ensemble moments of {var} ({ds.attrs.get('scene_name', '')})",
        "realizations": n,
        "product": "ensemble_moments",
    }
    return out.assign_coords({k: ds[k] for k in ds.coords if ds[k].ndim == 0})


# --- moments reduced inside ensemble tasks ---------------------------------------------------

# every model's per-realization output fields (their moments are what `reduce: moments` keeps)
_FIELDS = tuple(dict.fromkeys(f for spec in SPECS.values() for f in spec.fields))


def chunk_moments(ds: xr.Dataset) -> xr.Dataset:
    """Count, mean and sum of squared deviations over ``realization`` of each stress field:
    all a chunk task keeps when the scene asks only for moments (memory independent of the
    number of realizations). Per-realization counters are kept as they are."""
    n = ds.sizes["realization"]
    out = xr.Dataset(attrs=ds.attrs)
    for v in _FIELDS:
        if v in ds:
            m = ds[v].mean("realization")
            out[f"{v}_mean"] = m.assign_attrs(ds[v].attrs)
            out[f"{v}_m2"] = (
                ((ds[v] - m) ** 2)
                .sum("realization")
                .assign_attrs(units=f"({model_unit(ds[v].attrs)})^2")
            )
    for v in ds.data_vars:
        if v not in _FIELDS:
            out[v] = ds[v]
    out.attrs["moment_count"] = n
    return out.assign_coords({k: ds[k] for k in ds.coords if "realization" not in ds[k].dims})


def combine_moments(parts: list[xr.Dataset]) -> xr.Dataset:
    """Chan et al.'s pairwise update: combine chunk moments without the cancellation of raw
    sums of squares. Per-realization variables (the diagnostics) are concatenated over all
    chunks, so their totals cover every realization whatever the output mode."""
    per_real = [v for v in parts[0].data_vars if "realization" in parts[0][v].dims]
    acc = parts[0].drop_vars([*per_real, "realization"], errors="ignore")
    n = int(acc.attrs["moment_count"])
    for p in parts[1:]:
        k = int(p.attrs["moment_count"])
        new = acc.copy()
        for v in _FIELDS:
            if f"{v}_mean" in acc:
                d = p[f"{v}_mean"] - acc[f"{v}_mean"]
                new[f"{v}_mean"] = (acc[f"{v}_mean"] + d * (k / (n + k))).assign_attrs(
                    acc[f"{v}_mean"].attrs
                )
                new[f"{v}_m2"] = acc[f"{v}_m2"] + p[f"{v}_m2"] + d**2 * (n * k / (n + k))
        n += k
        new.attrs["moment_count"] = n
        acc = new
    if per_real:
        cat = xr.concat([p[per_real] for p in parts], dim="realization")
        acc = acc.merge(cat, combine_attrs="override")
    return acc


def finish_moments(ds: xr.Dataset) -> xr.Dataset:
    """Mean, standard deviation and standard error of the mean from combined moments."""
    n = int(ds.attrs["moment_count"])
    out = ds.copy()
    for v in _FIELDS:
        if f"{v}_m2" in ds:
            std = np.sqrt(ds[f"{v}_m2"] / max(n - 1, 1))
            units = model_unit(ds[f"{v}_mean"].attrs)
            out[f"{v}_std"] = std.assign_attrs(
                units=units, long_name=f"std of {v} over realizations"
            )
            out[f"{v}_se"] = (std / np.sqrt(n)).assign_attrs(
                units=units, long_name=f"Monte Carlo standard error of the mean of {v}"
            )
            out[f"{v}_mean"].attrs["long_name"] = f"mean of {v} over realizations"
            out = out.drop_vars(f"{v}_m2")
    out.attrs["realizations"] = n
    return out


# --- equilibrium products ------------------------------------------------------------------


def _center(ds: xr.Dataset, var: str = "sigma_yy") -> xr.DataArray:
    return ds[var].sel(x=0.0, method="nearest")


def _window(c: xr.DataArray, y0: float, y1: float) -> xr.DataArray:
    w = c.sel(y=slice(y0, y1))
    if w.sizes["y"] < 2:
        raise ValueError(
            f"window {y0} < y < {y1}: the result holds depths {float(c.y.min()):g} to "
            f"{float(c.y.max()):g} only (run the scene deeper or choose another window)"
        )
    return w


def profiles(ds: xr.Dataset) -> xr.Dataset:
    """sigma_yy at the centerline and at the wall, and its width average, against depth.

    The width average is the trapezoidal integral over the kept nodes (needs ``x: all``);
    the Janssen mean (eq. jansensoln) is added for comparison.
    """
    yy = ds.sigma_yy
    out = xr.Dataset(
        {
            "center": _center(ds)
            .drop_vars("x")
            .assign_attrs(units="rho g D", long_name="sigma_yy at the centerline x = 0"),
            "wall": yy.sel(x=0.5, method="nearest")
            .drop_vars("x")
            .assign_attrs(units="rho g D", long_name="sigma_yy at the wall x = 1/2"),
        }
    )
    round_bin = ds.attrs.get("bin_geometry") == "axisymmetric"
    if yy.sizes["x"] > 2:
        if round_bin:
            # the cross-section mean of a cylinder: 8 int_0^(1/2) r s_zz dr = 4 int |x| s_zz dx
            out["width_mean"] = (4.0 * (abs(yy.x) * yy).integrate("x")).assign_attrs(
                units="rho g D", long_name="cross-section mean of sigma_zz (r-weighted)"
            )
        else:
            out["width_mean"] = yy.integrate("x").assign_attrs(
                units="rho g D", long_name="width average of sigma_yy (sigma_bar)"
            )
    # a cylinder's hydraulic radius D/4 is that of a slot of width D/2
    mean = janssen.mean_stress(
        ds.y.values, float(ds.phi), float(ds.delta), width=0.5 if round_bin else 1.0
    )
    out["janssen"] = (
        "y",
        mean,
        {
            "units": "rho g D",
            "long_name": "Janssen mean stress (eq. jansensoln"
            + (", a cylinder: A/U = D/4)" if round_bin else ")"),
        },
    )
    out.attrs = {**ds.attrs, "product": "profiles"}
    return out


def cross_section(ds: xr.Dataset, y: float = 10.0) -> xr.Dataset:
    """sigma_yy across the bin at the kept level nearest to depth ``y``."""
    sec = ds.sigma_yy.sel(y=y, method="nearest")
    out = xr.Dataset({"sigma_yy": sec})
    out.attrs = {**ds.attrs, "product": "cross_section", "depth": float(sec.y)}
    return out


def saturation_stats(ds: xr.Dataset, y0: float = 20.0, y1: float = 50.0) -> xr.Dataset:
    """Centerline stress over the window y0 < y < y1 (the paper's Fig. 5 procedure).

    Returns, per realization, the window mean, the normalized deviation (s - mean)/mean along
    depth, its standard deviation and its half range (max - min)/2.
    """
    c = _window(_center(ds), y0, y1)
    mean = c.mean("y")
    dev = (c - mean) / mean
    out = xr.Dataset(
        {
            "mean": mean.assign_attrs(units="rho g D", long_name="window mean of centerline"),
            "deviation": dev.assign_attrs(units="1", long_name="(s - mean) / mean"),
            "std": dev.std("y").assign_attrs(units="1", long_name="std of the deviation"),
            "half_range": ((dev.max("y") - dev.min("y")) / 2).assign_attrs(
                units="1", long_name="(max - min)/2 of the deviation"
            ),
        }
    )
    out.attrs = {**ds.attrs, "product": "saturation_stats", "window": f"{y0} < y < {y1}"}
    return out


def spectrum(
    ds: xr.Dataset, y0: float = 20.0, y1: float = 50.0, segment_depth: float = 10.0
) -> xr.Dataset:
    """Welch power spectrum of the normalized centerline deviation, per unit depth.

    The signal is the centerline at every kept node level (every second half step, as the
    paper samples every second step) over y0 < y < y1. Window and segment length are given in
    depth units, not samples, so spectra from runs with different dy are comparable; Hann
    windows with 50% overlap. Frequency is in cycles per unit depth (1/D). The spectrum is
    averaged over realizations, with the standard error of that mean.
    """
    from scipy.signal import welch

    c = _window(_center(ds), y0, y1)
    dy = float(np.diff(c.y.values).mean())
    if not np.allclose(np.diff(c.y.values), dy, rtol=1e-6):
        raise ValueError("spectrum: the depth samples must be uniform (keep every level)")
    nper = round(segment_depth / dy)
    if nper < 8 or nper > c.sizes["y"]:
        raise ValueError(
            f"segment_depth = {segment_depth}: gives {nper} samples at dy = {dy:.4g}, need 8 to "
            f"{c.sizes['y']}"
        )
    dev = (c - c.mean("y")) / c.mean("y")
    f, p = welch(
        dev.values,
        fs=1.0 / dy,
        window="hann",
        nperseg=nper,
        noverlap=nper // 2,
        axis=dev.get_axis_num("y"),
        detrend="constant",
    )
    pa = xr.DataArray(
        p, dims=[d if d != "y" else "wavenumber" for d in dev.dims], coords={"wavenumber": f}
    )
    n = pa.sizes.get("realization", 1)
    mean = pa.mean("realization") if "realization" in pa.dims else pa
    se = pa.std("realization", ddof=1) / np.sqrt(n) if n > 1 else xr.zeros_like(mean)
    out = xr.Dataset(
        {
            "power": mean.assign_attrs(
                units="D", long_name="power spectral density of the normalized centerline deviation"
            ),
            "power_se": se.assign_attrs(units="D", long_name="standard error over realizations"),
        }
    )
    out.wavenumber.attrs = {"units": "1/D", "long_name": "cycles per unit depth"}
    out.attrs = {
        **ds.attrs,
        "product": "spectrum",
        "window": f"{y0} < y < {y1}",
        "segment_depth": segment_depth,
        "sample_spacing": dy,
        "realizations": n,
    }
    return out


def histogram(ds: xr.Dataset, y: float = 50.0, bins: int = 40) -> xr.Dataset:
    """Distribution over realizations of the normalized centerline deviation at depth ``y``.

    With mean, standard deviation, skewness, excess kurtosis, the D'Agostino-Pearson normality
    test, and the best-fit Gaussian and two-sided exponential (Laplace) densities, since the
    paper's point is Gaussian (continuum) against exponential (q-model).
    """
    from scipy import stats

    s = _center(ds).sel(y=y, method="nearest").values.ravel()
    dev = (s - s.mean()) / s.mean()
    counts, edges = np.histogram(dev, bins=bins)
    centers = 0.5 * (edges[1:] + edges[:-1])
    width = edges[1] - edges[0]
    mu, sd = dev.mean(), dev.std(ddof=1)
    loc, scale = stats.laplace.fit(dev)
    normality = normaltest_attrs(dev)
    out = xr.Dataset(
        {
            "count": ("deviation", counts, {"long_name": "realizations per bin", "units": "1"}),
            "density": (
                "deviation",
                counts / (len(dev) * width),
                {"units": "1", "long_name": "probability density of the normalized deviation"},
            ),
            "gaussian": (
                "deviation",
                stats.norm.pdf(centers, mu, sd),
                {"units": "1", "long_name": "Gaussian density with the sample mean and std"},
            ),
            "exponential": (
                "deviation",
                stats.laplace.pdf(centers, loc, scale),
                {"units": "1", "long_name": "Laplace (two-sided exponential) density, fitted"},
            ),
        },
        coords={
            "deviation": ("deviation", centers, {"units": "1", "long_name": "(s - mean) / mean"})
        },
    )
    out.attrs = {
        **ds.attrs,
        "product": "histogram",
        "depth": float(y),
        "realizations": len(dev),
        "mean": float(mu),
        "std": float(sd),
        "skewness": float(stats.skew(dev)),
        "excess_kurtosis": float(stats.kurtosis(dev)),
        **normality,
        "laplace_scale": float(scale),
    }
    return out


# scipy's D'Agostino-Pearson test combines a skewness test that needs 8 values with a kurtosis
# test whose normal approximation scipy documents as valid from 20
NORMALTEST_MIN = 8
NORMALTEST_VALID = 20


def normaltest_attrs(sample: np.ndarray) -> dict[str, float | str]:
    """The D'Agostino-Pearson normality test of ``sample`` as attributes of a product.

    Below the test's minimum size the test is not run (scipy would return NaN with a
    warning): the attributes say so and why, instead of a NaN p-value.
    """
    from scipy import stats

    n = int(np.size(sample))
    if n < NORMALTEST_MIN:
        return {
            "normaltest": f"not run: {n} values; the D'Agostino-Pearson test needs at least "
            f"{NORMALTEST_MIN}"
        }
    k2, p = stats.normaltest(sample)
    out: dict[str, float | str] = {
        "normaltest": "D'Agostino-Pearson (scipy.stats.normaltest)",
        "normaltest_statistic": float(k2),
        "normaltest_pvalue": float(p),
    }
    if n < NORMALTEST_VALID:
        out["normaltest"] += (
            f"; approximate: {n} values, its kurtosis part is valid from {NORMALTEST_VALID}"
        )
    return out
