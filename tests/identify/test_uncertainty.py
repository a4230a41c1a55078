"""Covariance inflation for correlated residuals, and the speed band's delta method, against known cases."""

from __future__ import annotations

import numpy as np
import pytest

from symfish.identify.uncertainty import Z95, autocorrelation_time, inflated_covariance, speed_band, speed_gradient


def _ar1(rho: float, n: int, seed: int) -> np.ndarray:
    rng = np.random.default_rng(seed)
    x, e = np.empty(n), rng.normal(size=n)
    x[0] = e[0]
    for i in range(1, n):
        x[i] = rho * x[i - 1] + np.sqrt(1 - rho**2) * e[i]
    return x


@pytest.mark.parametrize("rho", [0.0, 0.5, 0.9])
def test_autocorrelation_time_of_an_ar1_series_is_its_textbook_value(rho):
    """τ = (1 + ρ)/(1 − ρ) for AR(1) (Sokal 1997): 1, 3 and 19 frames."""
    taus = [autocorrelation_time(_ar1(rho, 20_000, s)) for s in range(3)]
    assert np.mean(taus) == pytest.approx((1 + rho) / (1 - rho), rel=0.15)


def test_inflation_weighs_blocks_by_their_squared_residuals():
    a, b = _ar1(0.9, 4000, 1), 1e-3 * _ar1(0.0, 4000, 2)
    J = np.random.default_rng(0).normal(size=(8000, 2))
    cov, tau = inflated_covariance(J, np.concatenate([a, b]), [a, b])
    assert tau == pytest.approx(autocorrelation_time(a), rel=1e-3)  # the tiny white block hardly counts
    r = np.concatenate([a, b])
    plain = float(r @ r) / (8000 - 2) * np.linalg.inv(J.T @ J)
    assert np.allclose(cov, tau * plain, rtol=1e-10)


def test_speed_gradient_is_the_slope_of_the_distance_sensitivity_and_the_band_its_delta_method():
    t = np.linspace(0, 3, 91)
    ds = np.stack([0.02 * t + 0.001 * np.sin(5 * t), -0.5 * t**2], 1)
    g = speed_gradient(t, ds)
    assert np.allclose(g, [np.polyfit(t, ds[:, 0], 1)[0], np.polyfit(t, ds[:, 1], 1)[0]], rtol=1e-12)
    cov = np.array([[4e-4, 1e-5], [1e-5, 9e-6]])
    lo, hi = speed_band(0.1, g, cov)
    assert (lo + hi) / 2 == pytest.approx(0.1, abs=1e-15)
    assert (hi - lo) / 2 == pytest.approx(1.959964 * np.sqrt(g @ cov @ g), rel=1e-6) and Z95 == pytest.approx(1.959964)
