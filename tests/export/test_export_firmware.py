"""The firmware contract refuses what a board cannot play, naming the reason and the board."""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest

from symfish.export import SetpointTable, write_table
from symfish.export.firmware import (
    MCUS,
    PULSE_MAX_US,
    boards_for,
    check_playable,
    get_mcu,
    playable_problems,
)
from symfish.infra.errors import ExportError


def table(joints: int = 2, n: int = 50, rate: float = 50.0) -> SetpointTable:
    pulses = np.full((n, joints), 1500) + np.arange(n)[:, None] % 7
    return SetpointTable(
        tuple(f"j{k}" for k in range(joints)), rate, pulses, (900,) * joints, (2100,) * joints, (1500,) * joints
    )


@pytest.mark.parametrize("rate", [39.0, 30.0, 101.0, 50.5])
def test_rates_outside_40_to_100_whole_hz_are_refused(rate, tmp_path):
    with pytest.raises(ExportError, match="rate_hz") as err:
        write_table(table(rate=rate), tmp_path / "t.h")
    assert "no symfish board" in str(err.value) and not (tmp_path / "t.h").exists()


def test_rate_limits_themselves_play():
    assert [m.key for m in boards_for(table(rate=40.0), compiled=True)] == ["uno", "mega"]
    assert [m.key for m in boards_for(table(rate=100.0), compiled=False)] == ["uno", "mega"]


def test_joints_per_board():
    assert check_playable(table(3), compiled=True).key == "mega"
    with pytest.raises(ExportError, match=r"it would fit the Mega \(atmega2560\)"):
        check_playable(table(3), "uno", compiled=True)
    with pytest.raises(ExportError, match="joints = 4: at most 3 on the Mega"):
        check_playable(table(4), compiled=True)
    with pytest.raises(ExportError, match="no symfish board plays it"):
        check_playable(table(4), "mega", compiled=True)


def test_ram_buffer_limits_uploads_not_compiled_tables():
    assert MCUS["uno"].max_samples(2, compiled=False) == 100
    assert MCUS["mega"].max_samples(3, compiled=False) == 500
    long = table(2, n=101)
    assert [m.key for m in boards_for(long, compiled=False)] == ["mega"]
    assert [m.key for m in boards_for(long, compiled=True)] == ["uno", "mega"]
    problems = playable_problems(long, "uno", compiled=False)
    assert [p.field for p in problems] == ["length"] and "at most 100" in problems[0].allowed


def test_pulse_range_applies_to_limits_and_samples():
    wide = dataclasses.replace(table(), max_us=(2100, PULSE_MAX_US + 100))
    problems = playable_problems(wide, "mega", compiled=True)
    assert [p.field for p in problems] == ["joint j1 max_us"]
    assert not playable_problems(dataclasses.replace(table(), max_us=(2100, PULSE_MAX_US)), "uno", compiled=True)


def test_board_names():
    assert get_mcu("atmega2560") is MCUS["mega"] and get_mcu("UNO") is MCUS["uno"]
    with pytest.raises(ExportError, match="uno .atmega328p., mega .atmega2560."):
        get_mcu("leonardo")
