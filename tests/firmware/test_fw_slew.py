"""Slew limits on the board (issue 23): a CRC-valid table with a jump is refused, and
every pulse change (START, a swap, SET, STOP) stays within the limit sent with the table."""

from __future__ import annotations

import numpy as np
import pytest

from symfish.export.table import SetpointTable
from symfish.infra.errors import ExportError
from symfish.link.board import Board, RejectedError
from symfish.link.protocol import MsgType, Reason, begin_payload, chunk_payload
from symfish.link.simulator import SimulatedBoard
from symfish.link.upload import plan_upload, upload
from tests.helpers.firmware import board_steps, max_step, ramp_frames, sine_table, steady_widths, wait_frames

UNO = "atmega328p"


def _jumpy(n: int = 40) -> np.ndarray:
    """A sine with one 400 µs jump on joint 0 at sample 20 (inside the board's limits)."""
    pulses = sine_table(n, amp=100.0).pulses_us.copy()
    pulses[20:, 0] += 400
    return pulses


def test_a_crc_valid_table_with_a_jump_is_refused_and_never_played(fw):
    jumpy = _jumpy()
    table = sine_table(40, amp=100.0)
    wrap = table.pulses_us.copy()
    wrap[:, 1] = np.rint(np.linspace(1200, 1700, 40))  # smooth, but 500 µs from last to first
    with SimulatedBoard(fw.harness, fw.elf(UNO), UNO) as sim, Board(sim.port) as board:
        board.hello()
        rejections = []
        for pulses in (jumpy, wrap):
            t = SetpointTable(("a", "b"), 50.0, pulses, (900,) * 2, (2100,) * 2, (1500,) * 2)
            values = [int(v) for v in pulses.ravel()]
            board.request(MsgType.BEGIN, begin_payload(2, 50, 40, t.crc16, (60, 60)))
            try:
                for off in range(0, 80, 32):
                    board.request(MsgType.CHUNK, chunk_payload(off, values[off : off + 32]))
                board.request(MsgType.COMMIT)
            except RejectedError as err:
                rejections.append((err.request, err.reason, err.detail))
        status = wait_frames(board, 20)
    # the jump at sample 20 of joint 0 is value 40; the wrap is the last value of joint 1
    assert rejections == [(MsgType.CHUNK, Reason.SLEW, 40), (MsgType.COMMIT, Reason.SLEW, 79)]
    assert (status.source, status.crc16) == ("flash", fw.table.crc16)
    k = ramp_frames(sim.record, fw.table)
    assert k >= 1  # the compiled table played throughout, never a refused one


def test_the_host_refuses_a_jump_before_sending_anything():
    t = sine_table(40, amp=100.0)
    jumpy = SetpointTable(t.joint_names, 50.0, _jumpy(), t.min_us, t.max_us, t.neutral_us)
    with pytest.raises(ExportError, match="faster than the servos can follow") as err:
        plan_upload(jumpy, (60, 60))
    assert "joint joint1, sample 19 -> 20" in str(err.value) and "at most 60 µs" in str(err.value)
    plan_upload(jumpy, (500, 60))  # the same table under a limit it keeps


def test_start_set_stop_and_a_swap_move_within_the_limit(fw):
    step = (25, 25)
    far = sine_table(50, amp=150.0, phase=3.0)  # sample 0 far from where the first one is
    near = sine_table(50, amp=300.0)
    with SimulatedBoard(fw.harness, fw.elf(UNO), UNO) as sim, Board(sim.port) as board:
        board.hello()
        upload(board, near, progress=False, max_step_us=(40, 40))
        board.stop()
        board.set_setpoint(0, 2000, timeout_s=30.0)  # 500 µs from neutral: 20 frames at 25
        board.set_setpoint(1, 1000, timeout_s=30.0)
        wait_frames(board, 20)
        board.start()  # ramps from the present pulses to sample 0
        ramping = board.status()
        wait_frames(board, 30)
        upload(board, far, progress=False, max_step_us=step)  # swapped in while playing
        swapped = board.status()
        wait_frames(board, 60)
        board.set_setpoint(1, 2100, timeout_s=30.0)
        wait_frames(board, 40)
        board.stop()
        stopped = wait_frames(board, 40)
    assert ramping.ramping and ramping.mode == "playing" and ramping.next_index == 0
    assert swapped.max_step_us == step
    assert (stopped.mode, stopped.pulse_us) == ("neutral", (1500, 1500))
    limit = np.maximum(board_steps(fw.table), 40)  # the compiled table's, then the uploads'
    for j in range(2):
        widths = steady_widths(sim.record, j)
        assert max_step(np.append(1500, widths)) <= limit[j]
        assert (2000, 1000, 2100)[j] in widths and (j == 0 or 2100 in widths)  # setpoints reached
    # the swap: the far table plays from its first sample
    tail = [steady_widths(sim.record, j) for j in range(2)]
    start = next(
        i
        for i in range(len(tail[0]))
        if tail[0][i] == far.pulses_us[0, 0]
        and tail[1][i] == far.pulses_us[0, 1]
        and tail[0][i + 1] == far.pulses_us[1, 0]
    )
    for j in range(2):
        assert np.array_equal(tail[j][start : start + 50], far.pulses_us[:, j])
