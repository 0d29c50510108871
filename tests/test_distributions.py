"""The distribution product against samples of known law: the q-model's mean-field Gamma(2)
and a Gaussian (pipeline.distributions)."""

import numpy as np
import pytest
import xarray as xr

from pipeline import distributions as dist


def result(sample: np.ndarray, name: str = "w") -> xr.Dataset:
    """A result-shaped dataset holding ``sample`` (realization, position) at one depth."""
    r, n = sample.shape
    return xr.Dataset(
        {name: (("realization", "y", "x"), sample[:, None, :])},
        coords={"realization": np.arange(r), "y": [1.0], "x": np.linspace(-0.5, 0.5, n)},
        attrs={"q_distribution": "uniform", "neighbours": 2},
    )


def test_the_mean_field_law_is_recovered_from_its_own_samples():
    rng = np.random.default_rng(5)
    sample = rng.gamma(2.0, 0.5, size=(2000, 8))  # v ~ Gamma(2, rate 2): mean 1, variance 1/2
    d = dist.distribution(result(sample)).isel(y=0)
    assert abs(float(d.variance) - 0.5) < 4 * float(d.variance_se)
    rate = dist.mean_field_tail_rate(2)
    assert abs(float(d.tail_rate) - rate) < 4 * float(d.tail_rate_se)
    assert float(d.lr_pvalue) < 1e-6 and abs(float(d.gamma_shape) - 2) < 0.5
    # the histogram is the density it was drawn from, within counting error
    width = float(d.v[1] - d.v[0])
    expected = dist.mean_field_density(d.v.values, 2)
    counts = d.density.values * sample.size * width
    mask = expected * sample.size * width > 50
    z = (counts[mask] - expected[mask] * sample.size * width) / np.sqrt(
        expected[mask] * sample.size * width
    )
    assert np.abs(z).max() < 5
    np.testing.assert_allclose(d.mean_field, expected)


def test_the_mean_field_tail_rate_is_the_exponential_fit_of_the_law_itself():
    # the excess over 2 of Gamma(N, N) integrated numerically
    for n in (2, 3):
        v = np.linspace(2, 60, 600001)
        p = dist.mean_field_density(v, n)
        excess = np.trapezoid((v - 2) * p, v) / np.trapezoid(p, v)
        assert dist.mean_field_tail_rate(n) == pytest.approx(1 / excess, rel=1e-6)


def test_a_gaussian_load_keeps_the_gaussian():
    rng = np.random.default_rng(6)
    sample = 1 + 0.02 * rng.standard_normal((3000, 3))
    d = dist.distribution(result(sample, "sigma_yy")).isel(y=0)
    assert float(d.lr_pvalue) > 1e-3  # a 1-in-1000 false rejection at most
    assert abs(float(d.variance) - 0.02**2) < 4 * float(d.variance_se)
    assert np.isnan(float(d.tail_rate))  # nothing beyond twice the mean
    assert "mean_field" in d  # the attrs say uniform q; a continuum result has none
    z = d.z.values
    np.testing.assert_allclose(
        d.density_z.values[np.abs(z) < 2],
        np.exp(-0.5 * z[np.abs(z) < 2] ** 2) / np.sqrt(2 * np.pi),
        rtol=0.15,
    )


def test_one_realization_is_refused():
    with pytest.raises(ValueError, match="1 realization: a distribution needs at least 2"):
        dist.distribution(result(np.ones((1, 4))))
