"""MuJoCo cross-check: both simulators swim the same fish forward (direction only)."""

from __future__ import annotations

import pytest

pytest.importorskip("mujoco")

from symfish.reference.mujoco import mujoco_swim  # noqa: E402
from symfish.swim.fish import SwimWave, build_fish, wave_params  # noqa: E402
from symfish.swim.motion import chord_joint_motion, ramped  # noqa: E402
from symfish.swim.simulate import simulate  # noqa: E402


def test_both_swim_forward():
    fish = build_fish("paper_fish", "lh-quadratic", mode="prescribed")
    p = wave_params(fish.model, SwimWave("lh-quadratic", f_hz=1.1, tail_amplitude_L=0.1))
    ours = simulate(fish.system, p, 8.0)
    motion = ramped(chord_joint_motion(fish.model, fish.family), 0.5)
    theirs = mujoco_swim(fish.model, motion, p, 8.0)
    u_ours = ours.mean_velocity(4.0)
    assert u_ours[0] > 0.05 and abs(u_ours[1]) < 0.1 * u_ours[0]
    assert theirs.mean_velocity[0] > 0  # forward, +x, head first, as ours
    assert abs(theirs.mean_velocity[1]) < abs(theirs.mean_velocity[0])
