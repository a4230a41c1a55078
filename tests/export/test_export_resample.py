"""Periodic resampling: the loop closes at the period boundary without a duplicate."""

from __future__ import annotations

import numpy as np
import pytest

from symfish.export import resample_periodic
from symfish.infra.errors import ExportError


def _gait(t: np.ndarray, period: float) -> np.ndarray:
    w = 2 * np.pi / period
    return np.stack([0.4 * np.sin(w * t), 0.6 * np.sin(w * t - 1.0) + 0.1 * np.cos(2 * w * t)], 1)


@pytest.mark.parametrize("with_endpoint", [True, False])
def test_resampled_period_matches_the_gait_and_closes(with_endpoint: bool) -> None:
    period = 0.8
    t = np.linspace(0.0, period, 801) if with_endpoint else np.arange(800) * (period / 800)
    out = resample_periodic(t, _gait(t, period), period, 50.0)
    assert out.angles_rad.shape == (40, 2)
    assert out.period_s == pytest.approx(period)
    np.testing.assert_allclose(out.t_s, np.arange(40) / 50.0)
    np.testing.assert_allclose(out.angles_rad, _gait(out.t_s, period), atol=1e-8)
    # The last sample is the one before the boundary, not a copy of the first.
    assert not np.allclose(out.angles_rad[-1], out.angles_rad[0])
    # Looping: the step from the last sample back to the first is the gait's own step.
    seam = out.angles_rad[0] - out.angles_rad[-1]
    np.testing.assert_allclose(seam, _gait(np.array([period]), period)[0] - out.angles_rad[-1], atol=1e-8)


def test_coarse_input_is_interpolated_smoothly_across_the_seam() -> None:
    period = 1.0
    t = np.arange(20) / 20
    out = resample_periodic(t, np.sin(2 * np.pi * t), period, 100.0)
    assert out.angles_rad.ndim == 1 and out.angles_rad.shape == (100,)
    np.testing.assert_allclose(out.angles_rad, np.sin(2 * np.pi * out.t_s), atol=2e-4)


def test_start_time_offset_sets_the_phase() -> None:
    period = 1.0
    t = 0.25 + np.linspace(0.0, period, 401)
    out = resample_periodic(t, np.sin(2 * np.pi * t), period, 20.0)
    np.testing.assert_allclose(out.angles_rad, np.sin(2 * np.pi * (0.25 + out.t_s)), atol=1e-8)


def test_non_integer_samples_per_period_refused_unless_stretched() -> None:
    period = 1 / 1.1  # the paper's 1.1 Hz tail beat at 50 Hz: 45.45 samples
    t = np.linspace(0.0, period, 201)
    y = np.sin(2 * np.pi * t / period)
    with pytest.raises(ExportError, match="not a whole number"):
        resample_periodic(t, y, period, 50.0)
    out = resample_periodic(t, y, period, 50.0, stretch=True)
    assert out.angles_rad.shape == (46,)  # rounded up: never played faster
    assert out.period_s == pytest.approx(0.92)
    np.testing.assert_allclose(out.angles_rad, np.sin(2 * np.pi * np.arange(46) / 46), atol=1e-6)


def test_non_periodic_input_refused() -> None:
    t = np.linspace(0.0, 1.0, 11)
    with pytest.raises(ExportError, match="not periodic"):
        resample_periodic(t, t.copy(), 1.0, 10.0)


@pytest.mark.parametrize(
    "t, y, period",
    [
        (np.linspace(0, 2, 21), np.zeros(21), 1.0),  # more than a period
        (np.array([0.0, 0.5, 0.4]), np.zeros(3), 1.0),  # not increasing
        (np.array([0.0, 0.5]), np.array([0.0, np.nan]), 1.0),  # NaN
        (np.array([0.0, 0.5]), np.zeros(3), 1.0),  # length mismatch
        (np.array([0.0, 0.5]), np.zeros(2), -1.0),  # bad period
    ],
)
def test_bad_input_refused(t: np.ndarray, y: np.ndarray, period: float) -> None:
    with pytest.raises(ExportError):
        resample_periodic(t, y, period, 10.0)


def test_stretched_loop_is_never_faster_than_the_gait() -> None:
    """Rounding the sample count up keeps every played frequency ≤ the checked one."""
    for f in (0.7, 1.1, 1.3, 1.9, 2.3):
        period = 1 / f
        t = np.linspace(0.0, period, 401)
        out = resample_periodic(t, np.sin(2 * np.pi * f * t), period, 50.0, stretch=True)
        assert out.period_s >= period - 1e-12
