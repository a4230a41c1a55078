"""Servo check: the SPEC §5 speed bound (Θ ≤ 0.76 rad at 1.1 Hz), envelopes, reports."""

from __future__ import annotations

import math

import numpy as np
import pytest

from symfish.compile.build import build_dynamics
from symfish.gait import Torques, check_servos, gait_from_angles, gait_torques, sample_times
from symfish.infra.errors import GaitError

F = 1.1


def sinusoid(model, amplitude: float, f: float = F, lag: float = 1.0):
    t = sample_times(1 / f, 1000.0)
    w = 2 * math.pi * f * t
    q = np.stack([amplitude * np.sin(w), amplitude * np.sin(w - lag)], axis=1)
    return gait_from_angles(t, q, tuple(j.name for j in model.joints), 1 / f)


def test_speed_bound_of_spec(model):
    """2πfΘ ≤ ω_noload: at 1.1 Hz and 5.24 rad/s, Θ = 0.7 passes and 0.8 fails on speed."""
    assert 5.24 / (2 * math.pi * F) == pytest.approx(0.758, abs=1e-3)
    dry = build_dynamics(model, water=False)
    for amplitude, ok in ((0.7, True), (0.8, False)):
        gait = sinusoid(model, amplitude)
        torques = gait_torques(model, gait, hydro=False, dynamics=dry)
        flat = check_servos(model, gait, torques, envelope="flat")
        kinematic = check_servos(model, gait, None, envelope="torque-speed")
        for check in (flat, kinematic):
            assert check.passed is ok
            for j in check.joints:
                assert j.peak_speed_rad_s == pytest.approx(2 * math.pi * F * amplitude, rel=1e-4)
                assert ("speed" in j.violated) is (not ok)
                if not ok:
                    assert j.binding in ("speed", "envelope")
        if not ok:
            assert all(j.binding == "speed" for j in flat.joints)
            times = flat.joint("body_yaw").violations["speed"]
            w = 2 * math.pi * F * times
            assert (np.abs(np.cos(w)) > 5.24 / (2 * math.pi * F * amplitude) - 1e-3).all()


def test_envelope_is_the_torque_speed_line(model):
    gait = sinusoid(model, 0.5)
    n = gait.n_samples
    tau = np.full((n, 2), 0.4)
    torques = Torques(gait.t, tau, tau, np.zeros((n, 2)), np.zeros((n, 3)), gait.joint_names, 0.0, False)
    check = check_servos(model, gait, torques)
    servo = model.joints[0].servo
    speed = np.abs(gait.dq[:, 0]).max()
    expected = 0.4 / servo.stall_torque_N_m + speed / servo.no_load_speed_rad_s
    assert check.joints[0].usage["envelope"] == pytest.approx(expected)
    assert check.passed == bool(expected <= 1.0)
    flat = check_servos(model, gait, torques, envelope="flat")
    assert flat.joints[0].usage["torque"] == pytest.approx(0.4 / (servo.torque_limit_fraction * servo.stall_torque_N_m))
    assert flat.joints[0].margin == pytest.approx(1 - max(flat.joints[0].usage.values()))


def test_angle_limit_and_report(model):
    gait = sinusoid(model, 1.0, f=0.2)  # slow, but beyond the ±0.9 rad joint limits
    check = check_servos(model, gait, None)
    assert not check.passed
    for j in check.joints:
        assert "angle" in j.violated and j.binding in ("angle", "envelope")
        assert j.usage["angle"] == pytest.approx(1.0 / 0.9, rel=1e-6)
    text = check.report()
    assert "FAILED" in text and "body_yaw" in text and "tail_yaw" in text and "angle at" in text
    assert "PASSED" in check_servos(model, sinusoid(model, 0.3), None).report()


def test_water_loads_make_the_torque_bind(model):
    """With the entrained water the paper fish's servos are torque-bound at Θ = 0.7 rad."""
    gait = sinusoid(model, 0.7)
    check = check_servos(model, gait, gait_torques(model, gait))
    assert not check.passed
    assert check.joint("body_yaw").binding == "envelope"


def test_bad_input(model):
    gait = sinusoid(model, 0.3)
    with pytest.raises(GaitError, match="envelope"):
        check_servos(model, gait, None, envelope="round")
    short = sinusoid(model, 0.3, f=2.0)
    with pytest.raises(GaitError, match="torques"):
        check_servos(model, gait, gait_torques(model, short))
    with pytest.raises(GaitError, match="unknown joint"):
        check_servos(model, gait, None).joint("fin")
