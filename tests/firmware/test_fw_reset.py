"""Resets in the middle of a session (issue 11, defects 1 and 2).

The harness must stay in real time and keep its pty and UART working across
an MCU reset (simavr 1.6 cancels its cycle timers and leaves the UART flow
control blocked), and a board reset by anything but power-on must come up
stopped and say why until the host clears it.
"""

from __future__ import annotations

import time

import numpy as np

from symfish.infra.errors import LinkError
from symfish.link.board import Board
from symfish.link.simulator import SimulatedBoard
from symfish.link.upload import upload
from tests.helpers.firmware import CYCLES_PER_US, make, sine_table, status_after_reset, wait_frames

UNO = "atmega328p"
F = 16_000_000


def test_external_reset_mid_session_board_stops_and_host_goes_on(fw):
    table = sine_table(100, amp=200.0, phase=1.0)
    t0 = time.monotonic()
    with SimulatedBoard(fw.harness, fw.elf(UNO), UNO) as sim, Board(sim.port) as board:
        board.hello()
        boot = board.status()
        first_clear = board.clear_reset()
        cleared = board.status()
        upload(board, table, progress=False)
        playing = wait_frames(board, 5)
        sim.reset()  # the reset pin, while the RAM table plays
        time.sleep(0.05)
        after = status_after_reset(board)
        held = wait_frames(board, 10)
        second_clear = board.clear_reset()
        upload(board, table, progress=False)
        board.start()
        again = wait_frames(board, 5)
    wall_s = time.monotonic() - t0
    rec = sim.record
    assert (boot.mode, boot.source, boot.reset_cause) == ("playing", "flash", ("power-on",))
    assert first_clear == 0x81 and cleared.reset_flags == 0 and cleared.reset_cause == ()
    assert (playing.mode, playing.source) == ("playing", "ram")
    # the reset: RAM table gone, compiled table not started, the cause reported
    assert rec.resets.shape == (1, 2) and rec.resets[0, 1] == 0x02  # MCUSR: EXTRF
    assert (after.mode, after.source, after.reset_cause) == ("neutral", "flash", ("external",))
    assert after.frames < playing.frames  # a new boot
    assert held.mode == "neutral" and held.reset_flags == 0x82 and second_clear == 0x82
    assert (again.mode, again.source, again.crc16, again.reset_flags) == ("playing", "ram", table.crc16, 0)
    # pulses went on being recorded after the reset, neutral until the START
    for j in range(2):
        rises, widths = rec.pulses[j][:, 0], np.rint(rec.pulses[j][:, 1] / CYCLES_PER_US)
        stopped = (rises > rec.resets[0, 0]) & (rises < rec.resets[0, 0] + F // 5)
        assert np.count_nonzero(stopped) >= 8 and np.all(widths[stopped] == 1500)
        assert np.isin(widths[-3:], table.pulses_us[:, j]).all()
    # and simulated time stayed on the wall clock across the reset
    assert rec.end_cycle / F <= wall_s + 0.2, (rec.end_cycle / F, wall_s)


def test_watchdog_resets_in_a_pty_session_leave_the_harness_talking(fw):
    # the hang build's main loop stops 25 frames after each boot: a watchdog
    # reset every ~0.75 s; the host must reach the board after each of them
    elf = fw.dir / UNO / "symfish-hang.elf"
    proc = make(fw.dir, fw.dir / "symfish_table.h", str(elf))
    assert proc.returncode == 0, proc.stderr
    t0 = time.monotonic()
    causes = set()
    with SimulatedBoard(fw.harness, elf, UNO) as sim, Board(sim.port, timeout_s=0.1, retries=2) as board:
        board.hello()
        # talk for 2.5 s, and on (a slow host runs the simulation slower than
        # real time) until a reply came from a board reset by its watchdog
        while time.monotonic() - t0 < 2.5 or ("watchdog",) not in causes:
            assert time.monotonic() - t0 < 30, f"no reply after a watchdog reset: {causes}"
            try:
                st = board.status()
            except LinkError:
                continue  # the main loop hangs for 250 ms before each reset
            causes.add(st.reset_cause)
            time.sleep(0.05)
    wall_s = time.monotonic() - t0
    rec = sim.record
    assert len(rec.resets) >= 1 and np.all(rec.resets[:, 1] == 0x08)
    assert causes == {("power-on",), ("watchdog",)}
    assert rec.tx[-1, 0] > rec.resets[0, 0]  # the host was answered after a reset
    # simulated time never ran ahead of the wall clock (the throttle survived)
    assert rec.end_cycle / F <= wall_s + 0.2
