"""Reductions against signals with known answers."""

import warnings

import numpy as np
import pytest
import xarray as xr

from pipeline import products

DY = 0.01


def synthetic(center: np.ndarray, y: np.ndarray) -> xr.Dataset:
    """A result-shaped dataset whose centerline is ``center`` (realization, y)."""
    x = np.array([-0.5, 0.0, 0.5])
    yy = np.repeat(center[:, :, None], 3, axis=2)
    return xr.Dataset(
        {"sigma_yy": (("realization", "y", "x"), yy, {"units": "rho g D"})},
        coords={
            "realization": np.arange(center.shape[0]),
            "y": y,
            "x": x,
            "phi": 30.0,
            "delta": 15.0,
        },
    )


def test_welch_spectrum_finds_a_sinusoid_at_its_wavenumber_with_its_power():
    y = np.arange(0, 50 + DY / 2, DY)
    k, amp = 1.7, 0.03  # cycles per unit depth, relative amplitude
    rng = np.random.default_rng(0)
    phases = rng.uniform(0, 2 * np.pi, 4)
    center = np.array([0.6 * (1 + amp * np.sin(2 * np.pi * k * y + ph)) for ph in phases])
    sp = products.spectrum(synthetic(center, y), segment_depth=10.0)
    f = sp.wavenumber.values
    df = f[1] - f[0]
    assert df == pytest.approx(0.1, rel=1e-6)  # 1 / segment_depth: depth units, not samples
    assert abs(f[np.argmax(sp.power.values)] - k) <= df
    # Parseval: the spectrum integrates to the variance of the deviation, amp^2 / 2
    assert np.sum(sp.power.values) * df == pytest.approx(amp**2 / 2, rel=0.05)


def test_spectra_of_the_same_signal_sampled_at_different_steps_agree():
    k, amp = 0.9, 0.02
    powers = []
    for dy in (0.01, 0.004):
        y = np.arange(0, 50 + dy / 2, dy)
        sp = products.spectrum(synthetic(0.6 * (1 + amp * np.sin(2 * np.pi * k * y))[None], y))
        powers.append(sp.power.sel(wavenumber=k, method="nearest").item())
    assert powers[0] == pytest.approx(powers[1], rel=0.05)


def test_saturation_stats_of_a_known_signal():
    y = np.arange(0, 50 + DY / 2, DY)
    amp = 0.04
    center = 0.6 * (1 + amp * np.sin(2 * np.pi * 0.5 * y))[None]
    st = products.saturation_stats(synthetic(center, y))
    # 15 whole periods in the window: the mean and the rms are those of the sinusoid
    assert st["mean"].item() == pytest.approx(0.6, rel=1e-3)
    assert st["std"].item() == pytest.approx(amp / np.sqrt(2), rel=1e-2)
    assert st["half_range"].item() == pytest.approx(amp, rel=1e-2)


def test_histogram_statistics_of_a_gaussian_sample_and_rejection_of_an_exponential_one():
    n = 10000
    rng = np.random.default_rng(3)
    y = np.array([49.0, 50.0])

    def hist(sample):
        center = np.stack([sample, sample], axis=1)
        return products.histogram(synthetic(center, y), y=50.0)

    sd = 0.02
    h = hist(0.6 * (1 + sd * rng.standard_normal(n)))
    a = h.attrs
    assert abs(a["mean"]) < 1e-12  # deviations from the sample mean
    assert a["std"] == pytest.approx(sd, rel=4 / np.sqrt(2 * n) + 1e-3)
    assert abs(a["skewness"]) < 4 * np.sqrt(6 / n)
    assert abs(a["excess_kurtosis"]) < 4 * np.sqrt(24 / n)
    assert a["normaltest_pvalue"] > 1e-3
    assert float(h["count"].sum()) == n
    assert np.sum(h.density.values) * float(np.diff(h.deviation.values)[0]) == pytest.approx(1)
    lap = hist(0.6 * (1 + rng.laplace(0, sd, n)))
    assert lap.attrs["normaltest_pvalue"] < 1e-6
    assert lap.attrs["excess_kurtosis"] == pytest.approx(3.0, abs=4 * np.sqrt(24 * 25 / n))


@pytest.mark.parametrize("n", [2, 7])
def test_a_histogram_too_small_for_the_normality_test_records_why_and_warns_nothing(n):
    rng = np.random.default_rng(4)
    center = np.stack([0.6 + 0.01 * rng.standard_normal(n)] * 2, axis=1)
    with warnings.catch_warnings():
        warnings.simplefilter("error")  # scipy's SmallSampleWarning would fail here
        h = products.histogram(synthetic(center, np.array([49.0, 50.0])), y=50.0)
    assert "normaltest_pvalue" not in h.attrs and "normaltest_statistic" not in h.attrs
    assert (
        h.attrs["normaltest"].startswith(f"not run: {n} values")
        and "at least 8" in (h.attrs["normaltest"])
    )


def test_a_histogram_at_the_normality_tests_minimum_runs_it():
    rng = np.random.default_rng(4)
    center = np.stack([0.6 + 0.01 * rng.standard_normal(8)] * 2, axis=1)
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        h = products.histogram(synthetic(center, np.array([49.0, 50.0])), y=50.0)
    assert 0 <= h.attrs["normaltest_pvalue"] <= 1 and "approximate" in h.attrs["normaltest"]


def test_profiles_of_a_hydrostatic_run():
    from pipeline.point import resolve
    from pipeline.runs import run as solve
    from pipeline.scene import validate

    ds = solve(
        resolve(
            validate(
                {
                    "name": "h",
                    "model": "equilibrium",
                    "material": {"phi": 30, "delta": 0},
                    "grid": {"dx": 0.05, "depth": 2.0},
                }
            )
        )
    )
    pr = products.profiles(ds)
    y = ds.y.values
    for v in ("center", "wall", "width_mean", "janssen"):
        np.testing.assert_allclose(pr[v].values.squeeze(), y, atol=1e-12)
