"""Measured figures: a synthetic swim with known answers, and the real recordings' README values."""

from __future__ import annotations

import math

import numpy as np
import pytest

from symfish.infra.errors import MarkerError
from symfish.markers import Recording, dominant_frequency, summarise


def _synthetic(f=1.3, U=0.12, A=0.05, yaw_rate=0.02, n=600, fps=60.0) -> Recording:
    """Head markers 0.142 m apart swimming at U along a slowly turning axis; tail marker a sine of amplitude A."""
    t = np.arange(n) / fps
    yaw = yaw_rate * t
    e = np.stack([np.cos(yaw), np.sin(yaw)], axis=1)
    nrm = np.stack([-e[:, 1], e[:, 0]], axis=1)
    s = np.cumsum(np.full(n, U / fps)) - U / fps
    mid = np.stack([np.cumsum(U / fps * e[:, 0]), np.cumsum(U / fps * e[:, 1])], axis=1)
    mid -= mid[0]
    front, rear = mid + 0.071 * e, mid - 0.071 * e
    tail = mid - 0.45 * e + A * np.sin(2 * math.pi * f * t)[:, None] * nrm
    xy = np.stack([front, rear, tail], axis=1)
    assert s[-1] > 0
    return Recording("synthetic", fps, xy, (0, 1), 1.0, "")


def test_synthetic_swim_is_recovered():
    s = summarise(_synthetic())
    assert s.tail_beat_hz == pytest.approx(1.3, abs=2e-3)
    assert s.speed_m_s == pytest.approx(0.12, rel=1e-6)
    assert s.tail_amplitude_m == pytest.approx(0.05, rel=0.03)  # the slow turn leaks into the lateral motion
    assert s.strouhal == pytest.approx(1.3 * 0.1 / 0.12, rel=0.03)
    assert s.heading_drift_deg == pytest.approx(math.degrees(0.02 * 599 / 60), rel=1e-6)


def test_dominant_frequency_refines_between_bins():
    t = np.arange(300) / 60
    for f in (0.51, 0.77, 1.234, 2.9):
        assert dominant_frequency(np.sin(2 * math.pi * f * t + 0.3), 60) == pytest.approx(f, abs=3e-3)


def test_too_short_or_backwards_is_refused():
    rec = _synthetic(f=0.2, n=120)
    with pytest.raises(MarkerError, match="too short"):
        summarise(rec)
    back = _synthetic()
    back = Recording("back", back.fps, back.xy, (1, 0), 1.0, "")
    with pytest.raises(MarkerError, match="does not swim forward"):
        summarise(back)


# README: the tail's dominant frequency is ≈ 0.38, 0.75, 1.31, 1.66 Hz; stride 0.058 → 0.133 m
README_HZ = {"markers_f0_50.csv": 0.38, "markers_f1_00.csv": 0.75, "markers_f1_75.csv": 1.31, "markers_f2_25.csv": 1.66}


def test_real_recordings_match_the_readme(fishsim):
    strides = []
    for name, rec in fishsim.items():
        s = summarise(rec)
        assert s.tail_beat_hz == pytest.approx(README_HZ[name], abs=0.01)
        assert 0.04 < s.tail_amplitude_m < 0.08  # the fin sweeps ±4–8 cm
        strides.append(s.stride_m)
    assert strides[0] == pytest.approx(0.058, abs=0.003)
    assert strides[-1] == pytest.approx(0.133, abs=0.003)
    assert np.all(np.diff(strides) > 0)  # stride length rises with frequency
