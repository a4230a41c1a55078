"""Resample one period of a periodic gait to a setpoint table's fixed rate.

A table is played in a loop, so one period of ``n`` samples at ``rate_hz``
must end one sample *before* the period boundary: sample ``n`` would
duplicate sample 0 and make the servo dwell there twice per cycle. The
interpolant is a periodic cubic spline (``scipy.interpolate.CubicSpline``,
``bc_type="periodic"``), so position, speed and acceleration are continuous
across the loop seam.
"""

from __future__ import annotations

import math
from typing import Any, NamedTuple

import numpy as np
from scipy.interpolate import CubicSpline

from symfish.infra.errors import BadValue, ExportError

__all__ = ["PeriodicSamples", "resample_periodic", "CLOSE_TOL_RAD"]

CLOSE_TOL_RAD = 1e-3
"""An input sample at ``t0 + period`` must equal the first one within this (rad).

1 mrad is under 0.6 µs at the paper fish's 573 µs/rad, and loose enough for a
QP-based inverse kinematics solved to OSQP's default tolerance.
"""


class PeriodicSamples(NamedTuple):
    """One loop of a periodic gait at a fixed rate.

    ``t_s``: playback times k / rate_hz (s), from 0; ``angles_rad``: the gait
    at phase ``t0 + k · period_s / n``; ``period_s``: the period actually
    played, n / rate_hz (equal to the requested period unless ``stretch``).
    """

    t_s: np.ndarray
    angles_rad: np.ndarray
    period_s: float


def _samples_per_period(period_s: float, rate_hz: float, stretch: bool) -> int:
    if not (math.isfinite(period_s) and period_s > 0 and math.isfinite(rate_hz) and rate_hz > 0):
        raise ExportError(
            "invalid period or rate",
            [
                BadValue("period_s", period_s, "finite and > 0 s"),
                BadValue("rate_hz", rate_hz, "finite and > 0 Hz"),
            ],
        )
    exact = period_s * rate_hz
    whole = abs(exact - round(exact)) <= 1e-6 * max(exact, 1.0)
    # Stretch by rounding *up*: the loop then plays slightly slower than the
    # checked gait, never faster, so its joint speeds and torques stay within
    # what the servo check passed.
    n = max(int(round(exact)) if whole else math.ceil(exact), 1)
    if not stretch and not whole:
        raise ExportError(
            f"one period of {period_s:.6g} s is {exact:.6g} samples at {rate_hz:g} Hz, "
            "not a whole number, so the loop cannot close",
            [
                BadValue(
                    "period_s · rate_hz",
                    exact,
                    f"an integer (e.g. rate {n / period_s:.6g} Hz), or pass stretch=True "
                    f"to play the period as {n} samples ({n / rate_hz:.6g} s)",
                )
            ],
        )
    if n < 2:
        raise ExportError(
            "a period shorter than two samples cannot be a table loop",
            [BadValue("period_s · rate_hz", exact, ">= 2 samples")],
        )
    return n


def _one_period(t: np.ndarray, y: np.ndarray, period_s: float) -> tuple[np.ndarray, np.ndarray]:
    """Input samples of one period, closed: last time t0 + period, last row = first row."""
    if t.ndim != 1 or y.ndim != 2 or t.shape[0] != y.shape[0] or t.shape[0] < 2:
        raise ExportError(
            "times and angles do not match",
            [
                BadValue(
                    "t.shape / angles.shape",
                    (t.shape, y.shape),
                    "t of shape (M,), M >= 2, angles of shape (M,) or (M, J)",
                )
            ],
        )
    if not (np.all(np.isfinite(t)) and np.all(np.isfinite(y))):
        raise ExportError("times or angles contain NaN or inf", [BadValue("t, angles", "non-finite", "finite values")])
    if np.any(np.diff(t) <= 0):
        raise ExportError(
            "sample times must increase strictly", [BadValue("t", "non-increasing", "strictly increasing times in s")]
        )
    span = t[-1] - t[0]
    tol = 1e-9 * max(period_s, 1.0)
    if span > period_s + tol:
        raise ExportError(
            "input spans more than one period", [BadValue("t[-1] - t[0]", float(span), f"<= period_s = {period_s} s")]
        )
    if abs(span - period_s) <= tol:
        gap = float(np.max(np.abs(y[-1] - y[0])))
        if gap > CLOSE_TOL_RAD:
            raise ExportError(
                "the gait is not periodic: the sample at t0 + period differs from t0",
                [BadValue("|angles[-1] - angles[0]|", gap, f"<= {CLOSE_TOL_RAD} rad for a periodic gait")],
            )
        return np.append(t[:-1], t[0] + period_s), np.vstack([y[:-1], y[:1]])
    return np.append(t, t[0] + period_s), np.vstack([y, y[:1]])


def resample_periodic(
    t: Any, angles: Any, period_s: float, rate_hz: float, *, stretch: bool = False
) -> PeriodicSamples:
    """Resample one period of a gait (times ``t`` in s, angles in rad) at ``rate_hz`` (Hz).

    ``t`` covers at most one period from ``t[0]``; it may include the closing
    sample at ``t[0] + period_s`` (which must equal the first within
    :data:`CLOSE_TOL_RAD`) or stop short of it. Returns n = period_s · rate_hz
    samples at phases ``t[0] + k / rate_hz``, k = 0 … n-1, so the last sample
    does not duplicate the first. When period_s · rate_hz is not an integer
    it is refused, unless ``stretch=True``: then n = ceil(period_s · rate_hz)
    samples cover the period and the loop plays at period n / rate_hz — never
    faster than the gait that was checked (reported in
    :attr:`PeriodicSamples.period_s`; e.g. 1.1 Hz at 50 Hz plays 46 samples,
    1.087 Hz).
    """
    tt = np.asarray(t, dtype=float)
    y = np.asarray(angles, dtype=float)
    one_d = y.ndim == 1
    y2 = y[:, None] if one_d else y
    n = _samples_per_period(float(period_s), float(rate_hz), stretch)
    tc, yc = _one_period(tt, y2, float(period_s))
    spline = CubicSpline(tc, yc, axis=0, bc_type="periodic")
    phase = tt[0] + np.arange(n) * (float(period_s) / n)
    out = spline(phase)
    rate = float(rate_hz)
    return PeriodicSamples(np.arange(n) / rate, out[:, 0] if one_d else out, n / rate)
