"""Pulses in simavr: the compiled-in table, exact widths, 50 Hz frames, neutral boot."""

from __future__ import annotations

import numpy as np
import pytest

from symfish.export.firmware import PULSE_MAX_US
from symfish.link.simulator import run_sim
from tests.helpers.firmware import (
    CYCLES_PER_US,
    board_steps,
    make,
    max_step,
    ramp_frames,
    sine_table,
    steady_widths,
    write_header,
)

FRAME_CYCLES = 16_000_000 // 50
MCUS = ["atmega328p", "atmega2560"]


@pytest.mark.parametrize("mcu", MCUS)
def test_pulses_play_the_compiled_table_exactly(fw, mcu):
    rec = run_sim(fw.harness, fw.elf(mcu), mcu, seconds=3.0)
    pulses = fw.table.pulses_us
    # issue 23: power-on ramps from neutral to sample 0 within the slew limit
    # (the table's own largest step), then plays the table
    k = ramp_frames(rec, fw.table)
    assert 1 <= k <= 10, k
    for j in range(fw.table.joints):
        cycles = rec.pulses[j][:, 1]
        assert len(cycles) >= 145  # 3 s at 50 Hz
        ramp = np.append(1500, cycles[: k + 1] // CYCLES_PER_US)
        assert max_step(ramp) <= board_steps(fw.table)[j]
        # sample i plays in frame k + i, with 0 µs error
        expect = pulses[np.arange(len(cycles) - k) % len(pulses), j]
        assert np.max(np.abs(cycles[k:] / CYCLES_PER_US - expect)) <= 1.0
        assert np.array_equal(cycles[k:], expect * CYCLES_PER_US)


@pytest.mark.parametrize("mcu", MCUS)
def test_frames_are_50_hz_and_channels_staggered(fw, mcu):
    rec = run_sim(fw.harness, fw.elf(mcu), mcu, seconds=2.0)
    rises0, rises1 = rec.pulses[0][:, 0], rec.pulses[1][:, 0]
    assert np.all(np.diff(rises0) == FRAME_CYCLES)
    assert np.all(np.diff(rises1) == FRAME_CYCLES)
    n = min(len(rises0), len(rises1))
    assert np.all(rises1[:n] - rises0[:n] == PULSE_MAX_US * CYCLES_PER_US)  # the stagger


@pytest.mark.parametrize("mcu", MCUS)
def test_boots_to_neutral_without_a_table(fw, mcu):
    rec = run_sim(fw.harness, fw.elf(mcu, notable=True), mcu, seconds=1.0)
    for j in range(2):
        widths = steady_widths(rec, j, skip=0)
        assert len(widths) >= 45
        assert np.all(widths == 1500)
        assert np.all(np.diff(rec.pulses[j][:, 0]) == FRAME_CYCLES)


def test_table_with_a_bad_crc_is_not_played(fw, tmp_path):
    table = sine_table(30)
    header = write_header(table, tmp_path / "bad.h", crc=table.crc16 ^ 0x0101)
    build = tmp_path / "b"
    proc = make(build, header, str(build / "atmega328p" / "symfish.elf"), "harness")
    assert proc.returncode == 0, proc.stderr
    rec = run_sim(build / "host" / "harness", build / "atmega328p" / "symfish.elf", "atmega328p", seconds=0.5)
    assert np.all(steady_widths(rec, 0, skip=0) == 1500)
    assert np.all(steady_widths(rec, 1, skip=0) == 1500)


def test_three_joints_on_mega_and_another_rate(fw, tmp_path):
    table = sine_table(40, joints=3, rate=80.0)
    header = write_header(table, tmp_path / "t3.h")
    build = tmp_path / "b"
    proc = make(build, header, str(build / "atmega2560" / "symfish.elf"), "harness")
    assert proc.returncode == 0, proc.stderr
    rec = run_sim(build / "host" / "harness", build / "atmega2560" / "symfish.elf", "atmega2560", seconds=1.0)
    assert ramp_frames(rec, table) >= 0
    for j in range(3):
        assert np.all(np.diff(rec.pulses[j][:, 0]) == 16_000_000 // 80)


def test_watchdog_resets_a_hung_main_loop_and_the_board_comes_up_stopped(fw):
    # test-only build whose main loop stops after 25 frames (SYMFISH_TEST_HANG)
    build = fw.dir
    header = build / "symfish_table.h"
    proc = make(build, header, str(build / "atmega328p" / "symfish-hang.elf"))
    assert proc.returncode == 0, proc.stderr
    rec = run_sim(fw.harness, build / "atmega328p" / "symfish-hang.elf", "atmega328p", 2.0)
    assert len(rec.resets) >= 1, "the board never rebooted"
    assert rec.resets[0, 1] == 0x08  # MCUSR: WDRF, a watchdog reset
    rises = rec.pulses[0][:, 0]
    # a busy CPU lets simavr stamp edges up to one instruction late: round to µs
    exact = rec.pulses[0][:, 1] / CYCLES_PER_US
    us = np.rint(exact)
    col = fw.table.pulses_us[:, 0]
    first = int(np.searchsorted(rises, rec.resets[0, 0]))  # first pulse after the reset
    # pulses keep coming (hardware timer) until the 250 ms watchdog fires
    assert 25 + 11 <= first <= 25 + 15
    # joint 0 holds neutral (its sample 0) while joint 1 ramps in, then the table
    # plays; the last pulse before the reset may be cut short
    k = next(k for k in range(15) if np.array_equal(us[k : first - 1], col[np.arange(first - 1 - k) % 50]))
    before = slice(0, first - 1)
    assert 1 <= k <= 10 and np.all(us[:k] == 1500)
    assert np.max(np.abs(exact[before] - us[before])) <= 0.25
    # issue 11: after a watchdog reset the board stays at neutral (it used to
    # replay its compiled table from sample 0)
    upto = int(np.searchsorted(rises, rec.resets[1, 0])) if len(rec.resets) > 1 else len(us)
    after = us[first : upto - 1]
    assert len(after) >= 20 and np.all(after == 1500), after[:10]
