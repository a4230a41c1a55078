"""The heading/depth controller: planar swims unchanged, offsets by joint role, gains from the model."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from symfish.infra.errors import SimulationError
from symfish.model import load_model
from symfish.studies.p2p import BASELINE, run_p2p
from symfish.swim.control import (
    HeadingController,
    control_sizes,
    offset_basis,
    scaled_controller,
    target_distance,
)
from symfish.swim.fish import SwimWave, build_fish, wave_params
from symfish.swim.simulate import simulate
from symfish.waves import DEFAULT_WAVE

DATA = Path(__file__).resolve().parents[1] / "data"
#: Controlled planar swims made by main at 441511a, before the 3-D controller (3 s, 1 ms RK4,
#: interpreted, every 0.1 s): the planar controller must be the special case, unchanged.
GOLDEN = DATA / "golden" / "planar_controlled_swims.npz"


@pytest.mark.parametrize("model", ["paper_fish", "fish_4link"])
@pytest.mark.parametrize("mode", ["torque", "prescribed"])
def test_planar_controlled_swim_is_unchanged(model, mode):
    ref = np.load(GOLDEN)
    fish = build_fish(model, "lh-cubic", mode=mode, controller=HeadingController(target_m=(0.5, 0.6)))
    wave = SwimWave("lh-cubic", 1.1, 0.95, 0.1)  # 1.1 Hz, 0.95 L, 0.1 L tail amplitude
    r = simulate(
        fish.system,
        wave_params(fish.model, wave),
        3.0,
        pose=(0.1, -0.05, 0.2),
        dt_s=1e-3,
        output_dt_s=0.1,
        method="rk4",
        compiled=False,
    )
    assert np.abs(r.delta).max() > 0.1  # the controller acted
    np.testing.assert_allclose(r.q, ref[f"{model}_{mode}_q"], rtol=0, atol=1e-12)
    np.testing.assert_allclose(r.delta, ref[f"{model}_{mode}_delta"], rtol=0, atol=1e-12)


def test_offsets_follow_the_joint_roles():
    m3 = load_model("paper_fish_3d")  # head_yaw, body_pitch, tail_yaw, tail_pitch
    assert offset_basis(m3).tolist() == [[1, 0], [0, 0], [1, 0], [0, -1]]  # depth: the caudal pitch joint
    assert offset_basis(load_model("paper_fish")).tolist() == [[1, 0], [1, 0]]
    assert control_sizes(3) == (4, 6) and control_sizes(6) == (8, 10)
    c = HeadingController(target_m=(1.0, 2.0, -0.2))
    assert c.params(6)[:2] == [1.0, 2.0] and c.params(6)[6] == -0.2 and len(c.params(6)) == 10
    assert HeadingController().params(6)[6] == 0.0  # a 2-D target on a 6-DOF base: z = 0
    with pytest.raises(SimulationError, match="planar fish swims in the plane"):
        c.params(3)


def test_target_distance_in_the_points_dimensions():
    assert target_distance(np.array([[0.0, 0.0]]), (3.0, 4.0))[0] == pytest.approx(5.0)
    assert target_distance(np.array([[0.0, 0.0, 0.0]]), (2.0, 3.0, 6.0))[0] == pytest.approx(7.0)
    assert target_distance(np.array([[0.0, 0.0, 1.0]]), (0.0, 0.0))[0] == pytest.approx(1.0)


def test_default_gains_are_shared_among_the_joints():
    paper = scaled_controller(load_model("paper_fish"))
    assert paper == HeadingController()  # two yaw joints: the published settings
    four = scaled_controller(load_model("tests/data/four_joint_fish.toml"))
    assert four.max_offset_rad == pytest.approx(0.25) and four.kp == pytest.approx(2.0)
    m3 = scaled_controller(load_model("paper_fish_3d"))  # two yaw, two pitch joints
    assert m3 == HeadingController()


@pytest.mark.parametrize("model", ["fish_4link", str(DATA / "four_joint_fish.toml")])
def test_four_joint_fish_arrive_with_the_default_controller(model):
    """Issue 10: with the default wave (lh-cubic) the 4-joint fish circled the target and never
    arrived in 20 s (closest 3.09 cm and 3.64 cm against the 3 cm stop radius, main at 821c722)."""
    wave = SwimWave(BASELINE, DEFAULT_WAVE.f_hz, DEFAULT_WAVE.wavelength_L, 0.1)
    study = run_p2p([DEFAULT_WAVE.family], model=model, wave=wave, max_time_s=20.0)
    row = study.row(DEFAULT_WAVE.family)
    assert row.arrived and row.time_s < 20.0
    assert row.deviation_percent < 15.0
