"""`symfish upload` end to end: exported CSV → simulated board over a pty."""

from __future__ import annotations

from symfish.cli import main
from symfish.export.formats import write_table
from symfish.export.table import SetpointTable
from symfish.link.board import Board
from symfish.link.simulator import SimulatedBoard
from tests.helpers.firmware import max_step, ramp_frames, sine_table, steady_widths, wait_frames


def test_cli_upload_plays_the_exported_table(fw, tmp_path, capsys):
    mcu = "atmega328p"
    table = sine_table(80, amp=250.0, phase=2.0)
    path = write_table(table, tmp_path / "gait.csv")
    wide = table.pulses_us.copy()
    wide[3, 1] = 2300  # fine for the file's limits, not for the board's (2100 µs)
    wide_path = write_table(
        SetpointTable(table.joint_names, 50.0, wide, (900, 900), (2400, 2400), (1500, 1500)), tmp_path / "wide.csv"
    )
    with SimulatedBoard(fw.harness, fw.elf(mcu), mcu) as sim:
        assert main(["upload", str(path), "--port", sim.port, "--dry-run"]) == 0
        assert "would send 7 frames" in capsys.readouterr().out
        # a slew limit that lets the jump to 2300 µs through to the board-limit check
        assert main(["upload", str(wide_path), "--port", sim.port, "--max-step-us", "1200"]) == 2
        assert "limits compiled into the board" in capsys.readouterr().err
        with Board(sim.port) as board:
            refused = board.status()
            wait_frames(board, 20)  # the compiled table plays past pulse 15 (ramp included) first
        assert main(["upload", str(path), "--port", sim.port, "--start"]) == 0
        assert "sent 7 frames" in capsys.readouterr().out
        with Board(sim.port) as board:
            status = wait_frames(board, 10)
    assert not refused.uploading and refused.upload_received == 0  # nothing was sent
    assert (status.source, status.crc16, status.length) == ("ram", table.crc16, 80)
    # the compiled table after the power-on ramp, then (ramped in at 60 µs per frame,
    # the default slew limit) the uploaded one
    k = ramp_frames(sim.record, fw.table, upto=15)
    widths = steady_widths(sim.record, 0, skip=k)
    swap = next(i for i, w in enumerate(widths) if w != fw.table.pulses_us[i % 50, 0])
    assert swap > 0 and max_step(widths[swap - 1 :]) <= 60
    assert ramp_frames(sim.record, table, skip=k + swap) >= 0


def test_cli_names_a_missing_port(tmp_path, capsys):
    path = write_table(sine_table(20), tmp_path / "gait.json")
    assert main(["upload", str(path), "--port", "/dev/nonexistent-symfish", "--max-step-us", "200"]) == 2
    assert "cannot open serial port /dev/nonexistent-symfish" in capsys.readouterr().err
