"""Calibration (rad → µs) and table building against hand-computed paper-fish values."""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from hypothesis.extra.numpy import arrays

from symfish.export import angles_to_pulses, build_table, clipped_count, pulses_to_angles
from symfish.infra.errors import ExportError
from symfish.model import FishModel


def test_pulses_match_hand_computed_values(paper_fish: FishModel) -> None:
    # body_yaw: 1500 + 572.96·a; tail_yaw is mirrored (direction −1): 1500 − 572.96·a.
    angles = np.array([[0.0, 0.0], [0.1, 0.1], [-0.5, -0.5], [0.9, 0.9], [-0.9, 0.0]])
    expected = np.array(
        [
            [1500, 1500],
            [1557, 1443],  # 1557.296 / 1442.704
            [1214, 1786],  # 1213.52 / 1786.48
            [2016, 984],  # 2015.664 / 984.336
            [984, 1500],
        ]
    )
    got = angles_to_pulses(paper_fish, angles)
    assert got.dtype.kind == "i"
    np.testing.assert_array_equal(got, expected)


def test_pulses_to_angles_hand_values(paper_fish: FishModel) -> None:
    angles = pulses_to_angles(paper_fish, [[1500 + 572.96, 1500 + 572.96]])
    np.testing.assert_allclose(angles, [[1.0, -1.0]], rtol=0, atol=1e-12)


@settings(max_examples=60, deadline=None)
@given(arrays(float, (7, 2), elements=st.floats(-0.9, 0.9)))
def test_round_trip_within_half_a_microsecond(paper_fish: FishModel, angles: np.ndarray) -> None:
    back = pulses_to_angles(paper_fish, angles_to_pulses(paper_fish, angles))
    assert np.max(np.abs(back - angles)) <= 0.5 / 572.96 + 1e-12


@settings(max_examples=60, deadline=None)
@given(arrays(np.int64, (5, 2), elements=st.integers(900, 2100)))
def test_integer_pulses_survive_the_inverse(paper_fish: FishModel, pulses: np.ndarray) -> None:
    back = angles_to_pulses(paper_fish, pulses_to_angles(paper_fish, pulses))
    np.testing.assert_array_equal(back, pulses)


def test_table_fields(paper_fish: FishModel) -> None:
    angles = np.array([[0.1, 0.1], [0.2, -0.2]])
    table = build_table(paper_fish, angles, 50.0, metadata={"wave": {"family": "lh-cubic"}})
    assert table.joint_names == ("body_yaw", "tail_yaw")
    assert (table.min_us, table.max_us) == ((900, 900), (2100, 2100))
    assert table.neutral_us == (1500, 1500)
    np.testing.assert_array_equal(table.pulses_us, [[1557, 1443], [1615, 1615]])
    np.testing.assert_array_equal(table.angles_rad, angles)
    assert table.metadata["model"] == {"name": "paper_fish", "sha256": paper_fish.sha256}
    assert table.metadata["wave"] == {"family": "lh-cubic"}
    assert table.metadata["deadband_us"] == {"body_yaw": 3.0, "tail_yaw": 3.0}
    assert clipped_count(table) == 0
    assert not table.pulses_us.flags.writeable
    table.check_limits()


def test_angle_outside_limit_is_refused_with_joint_time_value_limit(paper_fish: FishModel) -> None:
    angles = np.zeros((10, 2))
    angles[7, 1] = 1.25
    with pytest.raises(ExportError) as err:
        build_table(paper_fish, angles, 50.0)
    text = str(err.value)
    for part in ("tail_yaw", "t = 0.1400 s", "1.25", "[-0.9, 0.9] rad", "1 setpoint"):
        assert part in text, (part, text)


def test_pulse_outside_servo_limit_is_refused(paper_fish: FishModel) -> None:
    joint = paper_fish.joints[0]
    narrow = dataclasses.replace(joint, calibration=dataclasses.replace(joint.calibration, min_us=1100))
    model = dataclasses.replace(paper_fish, joints=(narrow, paper_fish.joints[1]))
    angles = np.zeros((4, 2))
    angles[2, 0] = -0.8  # 1500 − 458.368 → 1042 µs < 1100 µs
    with pytest.raises(ExportError) as err:
        build_table(model, angles, 100.0)
    text = str(err.value)
    for part in ("body_yaw", "t = 0.0200 s", "1042", "[1100, 2100] µs"):
        assert part in text, (part, text)


@pytest.mark.parametrize("bad", [np.nan, np.inf, -np.inf])
@pytest.mark.parametrize("clip", [False, True])
def test_non_finite_angles_are_refused(paper_fish: FishModel, bad: float, clip: bool) -> None:
    angles = np.zeros((3, 2))
    angles[1, 0] = bad
    with pytest.raises(ExportError, match="NaN or infinite") as err:
        build_table(paper_fish, angles, clip=clip)
    assert "body_yaw" in str(err.value) and "0.0200 s" in str(err.value)


def test_clip_counts_and_clips(paper_fish: FishModel) -> None:
    angles = np.zeros((6, 2))
    angles[1, 0] = 1.0
    angles[1, 1] = -2.0  # same row: one sample, two setpoints
    angles[4, 1] = 0.95
    table = build_table(paper_fish, angles, clip=True)
    assert clipped_count(table) == 2
    assert table.metadata["clipped_samples"] == 2
    assert table.metadata["clipped_per_joint"] == {"body_yaw": 1, "tail_yaw": 2}
    np.testing.assert_allclose(table.angles_rad[[1, 4]], [[0.9, -0.9], [0.0, 0.9]])
    np.testing.assert_array_equal(table.pulses_us[1], [2016, 2016])
    table.check_limits()


def test_clip_to_pulse_limit_keeps_angle_consistent(paper_fish: FishModel) -> None:
    joint = paper_fish.joints[1]
    narrow = dataclasses.replace(joint, calibration=dataclasses.replace(joint.calibration, max_us=1600))
    model = dataclasses.replace(paper_fish, joints=(paper_fish.joints[0], narrow))
    angles = np.array([[0.0, -0.5], [0.0, 0.1]])  # tail −0.5 rad → 1786 µs > 1600
    table = build_table(model, angles, clip=True)
    assert clipped_count(table) == 1
    assert table.pulses_us[0, 1] == 1600
    np.testing.assert_allclose(table.angles_rad[0, 1], -100 / 572.96)


@pytest.mark.parametrize("angles", [np.zeros((4, 3)), np.zeros((0, 2)), np.zeros(4), [["a", "b"]]])
def test_wrong_shape_or_type_refused(paper_fish: FishModel, angles: object) -> None:
    with pytest.raises(ExportError):
        build_table(paper_fish, angles)


@pytest.mark.parametrize("rate", [0.0, -50.0, np.nan, np.inf, "fast"])
def test_bad_rate_refused(paper_fish: FishModel, rate: object) -> None:
    with pytest.raises(ExportError, match="rate"):
        build_table(paper_fish, np.zeros((2, 2)), rate)  # type: ignore[arg-type]
