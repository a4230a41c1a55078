"""Speed-limited gaits: honest accelerations, and a period that closes or fails fast (issue 10).

Before the corner rounding, ``gait paper_fish --c3 1 --f 2`` reversed the tail
joint at full speed within one sample: the central second difference was
``2 ω_max / Δt`` and the peak torque grew with the sample rate (18.6 N·m at
200 Hz, 21.0 at 250 Hz, 34.1 at 500 Hz, 71 N·m at 1 kHz). Before the accelerated settling,
the 4-joint fish's c3 = 0.8, f = 2 Hz gait ran 40 plain passes (87 s at 1 kHz)
and then failed: the passes close the period by only a factor 0.73 each.
"""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from symfish.gait import gait_torques, planar_chain, solve_gait
from symfish.gait import settle as settle_module
from symfish.gait.gait import round_corners
from symfish.infra.errors import GaitError
from symfish.model import load_model
from symfish.waves import make_wave

FOUR_JOINTS = Path(__file__).parents[1] / "data" / "four_joint_fish.toml"


def _wave(model, c3: float, f: float):
    L = model.body_length_m
    return make_wave("lh-cubic", L=L, c3=c3, f=f, k=2 * math.pi / (0.95 * L))


@settings(max_examples=30, deadline=None)
@given(st.lists(st.floats(-1.0, 1.0), min_size=8, max_size=60), st.integers(3, 15), st.booleans())
def test_round_corners_keeps_every_bound(steps, width, periodic):
    q = np.cumsum(steps)[:, None] * np.array([[1.0, -0.5]])
    smooth = round_corners(q, width, periodic)
    wrap = np.vstack([q, q[:1]]) if periodic else q
    limit = np.abs(np.diff(wrap, axis=0)).max(axis=0)
    swrap = np.vstack([smooth, smooth[:1]]) if periodic else smooth
    assert (np.abs(np.diff(swrap, axis=0)) <= limit + 1e-12).all()
    assert (smooth >= q.min(axis=0) - 1e-12).all() and (smooth <= q.max(axis=0) + 1e-12).all()


def test_speed_limited_torques_do_not_depend_on_the_sample_rate():
    model = load_model("paper_fish")
    wave = _wave(model, 1.0, 2.0)
    speed = np.array(planar_chain(model).max_speed_rad_s)
    peaks = []
    for rate in (250.0, 500.0):
        gait = solve_gait(model, wave, rate_hz=rate)
        assert gait.any_limit_active and gait.periodic
        assert (np.abs(gait.dq) <= speed + 1e-6).all()
        peaks.append(np.abs(gait_torques(model, gait).tau).max(axis=0))
    # before: 21.0 and 34.1 N·m at the body joint (the spike grows with the rate)
    assert np.allclose(peaks[0], peaks[1], rtol=0.03), peaks
    assert peaks[1].max() < 5.0, peaks


def test_slowly_closing_speed_limited_gait_settles_with_progress():
    model = load_model(FOUR_JOINTS)
    lines: list[str] = []
    gait = solve_gait(model, _wave(model, 0.8, 2.0), rate_hz=100.0, progress=lines.append)
    passes = [line for line in lines if "pass" in line]
    assert 1 <= len(passes) < settle_module.MAX_PASSES, lines
    steps = np.abs(np.diff(np.vstack([gait.q, gait.q[:1]]), axis=0))
    dt = gait.t[1] - gait.t[0]
    assert (steps <= np.array(planar_chain(model).max_speed_rad_s) * dt + 1e-12).all()
    assert (np.abs(gait.dq) <= np.array(planar_chain(model).max_speed_rad_s) + 1e-9).all()


def test_a_gait_that_cannot_close_fails_fast_naming_the_joint(monkeypatch):
    monkeypatch.setattr(settle_module, "MAX_PASSES", 3)
    model = load_model(FOUR_JOINTS)
    lines: list[str] = []
    with pytest.raises(
        GaitError,
        match=r"after 3 passes .* at yaw\d, which the wave drives at up "
        r"to [\d.]+ rad/s against the servo's 5.24 rad/s",
    ):
        solve_gait(model, _wave(model, 0.8, 2.0), rate_hz=100.0, progress=lines.append)
    assert len([line for line in lines if "pass" in line]) == 3


def test_closing_makes_the_speed_limit_exact_across_the_boundary():
    step = np.array([0.01, 0.02])
    # joint 0: the wrap step 3e-9 over its limit; joint 1: at full speed across the boundary
    q = np.column_stack(
        [[0.0, 0.008, 0.0, -0.008, -0.008, -0.008, -0.01 - 3e-9], [0.02 + 3e-9, 0.03, 0.03, 0.01, -0.01, -0.02, 0.0]]
    )
    assert (np.abs(np.diff(q, axis=0)) <= step + 1e-15).all()
    closed = settle_module._close(q, step)
    wrap = np.abs(np.diff(np.vstack([closed, closed[:1]]), axis=0))
    assert (wrap <= step + 1e-15).all()
    assert np.abs(closed - q).max() <= 3e-9 + 1e-15 and (closed[0] == q[0]).all()
    assert (closed[:4] == q[:4]).all()  # the clamp stops where a step has room
