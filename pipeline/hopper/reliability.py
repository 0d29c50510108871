"""The odds of the wrong flow when the wall friction is random.

A design is a cone of half-angle theta at delta; the wall friction angle phi_w is random
(normal with mean and standard deviation, or drawn from measured values). Funnel flow is
theta > theta_c(delta, phi_w), read from the chart interpolated (:class:`.boundary.Chart`;
the interpolation's error is bounded in tests/test_hopper.py). A draw outside the chart, or
whose wall has no admissible radial field, counts as funnel flow: the wrong flow is never
under-counted.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from scipy.optimize import brentq
from scipy.stats import norm

from .boundary import Chart


@dataclass(frozen=True)
class Odds:
    """P(funnel flow) from ``n`` draws and its Monte Carlo standard error."""

    p: float
    se: float
    n: int


def draw_wall_friction(rng: np.random.Generator, n: int, mean: float, std: float, values=None):
    """``n`` wall friction angles [deg]: normal(mean, std), or resampled from ``values``."""
    if values is not None:
        return rng.choice(np.asarray(values, dtype=float), size=n, replace=True)
    return rng.normal(mean, std, size=n)


def funnel(chart: Chart, theta_deg, delta_deg, phi_w_deg) -> np.ndarray:
    """True where a hopper of half-angle theta is past the mass-flow limit (or off the
    chart)."""
    tc = chart.at(delta_deg, phi_w_deg)
    return ~(np.asarray(theta_deg) <= tc)


def p_funnel(chart: Chart, theta_deg: float, delta_deg, phi_w_deg) -> Odds:
    """P(funnel flow) of the draws, with its binomial standard error."""
    f = funnel(chart, theta_deg, delta_deg, phi_w_deg)
    n = f.size
    p = float(f.mean())
    return Odds(p, float(np.sqrt(p * (1 - p) / n)), n)


def critical_wall_friction(chart: Chart, theta_deg: float, delta_deg: float) -> float:
    """phi_w [deg] at which theta_c(delta, phi_w) = theta (theta_c falls as phi_w rises):
    the roughest wall that still gives mass flow at theta; NaN off the chart."""
    p = chart.phi_w_deg
    tc = chart.at(delta_deg, p)
    ok = np.isfinite(tc)
    if not ok.any() or theta_deg > tc[ok].max() or theta_deg < tc[ok].min():
        return np.nan
    lo, hi = p[ok][0], p[ok][-1]
    return float(brentq(lambda x: float(chart.at(delta_deg, x)) - theta_deg, lo, hi, xtol=1e-10))


def p_funnel_normal(chart: Chart, theta_deg: float, delta_deg: float, mean: float, std: float):
    """P(funnel flow) of a normal phi_w, directly: 1 - Phi((phi_crit - mean) / std)."""
    crit = critical_wall_friction(chart, theta_deg, delta_deg)
    return float(norm.sf((crit - mean) / std))


def margin_for(chart: Chart, delta_deg: float, mean: float, std: float, target: float) -> float:
    """The margin m [deg] below theta_c(delta, mean) whose P(funnel flow) is ``target``:
    theta_c(mean) - theta_c(mean + z std), z = Phi^-1(1 - target)."""
    z = norm.isf(target)
    return float(chart.at(delta_deg, mean) - chart.at(delta_deg, mean + z * std))
