"""Live-setpoint failsafe (issue 23): a host streaming SET that dies leaves no joint held."""

from __future__ import annotations

import time

import numpy as np

from symfish.link.board import Board
from symfish.link.protocol import MsgType
from symfish.link.simulator import SimulatedBoard
from symfish.link.upload import upload
from tests.helpers.firmware import max_step, sine_table, steady_widths, wait_frames, wire_frames

UNO = "atmega328p"
F = 16_000_000
FRAME = F // 50


def test_a_dead_hosts_set_stream_returns_to_neutral_within_the_slew_limit(fw):
    table = sine_table(50, amp=150.0)
    with SimulatedBoard(fw.harness, fw.elf(UNO), UNO) as sim, Board(sim.port) as board:
        board.hello()
        upload(board, table, progress=False, max_step_us=(30, 30))
        board.start()
        playing = wait_frames(board, 30)  # 0.6 s of table playback: no failsafe
        for k in range(20):  # a host streams joint 0 every 40 ms, 250 ms timeout (default)
            board.set_setpoint(0, 1800 + 5 * (k % 2))
            time.sleep(0.04)
        live = board.status()
        time.sleep(0.6)  # ... and dies
        dead = wait_frames(board, 5)
    assert (playing.mode, playing.failsafe) == ("playing", ())
    # joint 1, held at its pulse when SET began but never refreshed, timed out meanwhile
    assert (live.mode, live.failsafe) == ("manual", (1,))
    assert live.pulse_us[0] in (1800, 1805)
    assert (dead.mode, dead.failsafe, dead.pulse_us) == ("manual", (0, 1), (1500, 1500))
    rec = sim.record
    last_set = [r for r in wire_frames(rec.rx) if r[0].type == MsgType.SET][-1][2]
    widths = steady_widths(rec, 0)
    rises = rec.pulses[0][:, 0]
    held = widths[(rises > last_set + FRAME) & (rises < last_set + F // 4 - FRAME)]
    assert len(held) >= 10 and np.all(np.isin(held, (1800, 1805)))  # held until the timeout
    after = rises > last_set + F // 4 + FRAME
    first_move = int(np.argmax(after & (widths < 1800)))
    # 250 ms = 12.5 frames: stale 13 frames after the frame the SET arrived in
    assert last_set + 12 * FRAME <= rises[first_move] <= last_set + F // 4 + 2 * FRAME
    assert max_step(widths[first_move - 1 :]) <= 30 and widths[-1] == 1500
    assert np.count_nonzero(widths[first_move:] < 1800) >= 300 // 30  # a ramp, not a jump
