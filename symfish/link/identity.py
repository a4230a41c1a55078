"""What a board holds: its firmware, active table, persisted table and reset cause.

:func:`read_identity` opens a session, greets the board and reads STATUS (it
changes nothing on the board, not even the reset flags); :func:`describe`
turns the answers into lines for a person (``symfish status``).
"""

from __future__ import annotations

from dataclasses import dataclass

from symfish.link.board import Board
from symfish.link.messages import BoardInfo, BoardStatus

__all__ = ["Identity", "read_identity", "describe"]


@dataclass(frozen=True)
class Identity:
    """A board's HELLO and STATUS answers, read on ``port``."""

    port: str
    info: BoardInfo
    status: BoardStatus


def read_identity(port: str, *, timeout_s: float = 0.3, retries: int = 3, connect_timeout_s: float = 3.0) -> Identity:
    """HELLO and STATUS of the board on ``port`` (:class:`~symfish.infra.errors.LinkError` if none)."""
    with Board(port, timeout_s=timeout_s, retries=retries, connect_timeout_s=connect_timeout_s) as board:
        return Identity(port, board.hello(), board.status())


def describe(ident: Identity) -> list[str]:
    """Lines for a person: firmware, active table, persisted table, outputs, reset cause."""
    i, s = ident.info, ident.status
    steps = "/".join(map(str, s.max_step_us))
    lines = [
        f"board on {ident.port}: {i.mcu}, firmware {i.fw_version[0]}.{i.fw_version[1]}, "
        f"link protocol v{i.proto_version}, {i.joints} joints, uploads up to {i.max_samples} "
        f"samples",
        f"table: {s.source}, CRC 0x{s.crc16:04x}, {s.length} samples of {s.joints} joints at "
        f"{s.rate_hz} Hz, slew limit {steps} µs per frame",
        f"persisted table (EEPROM): {s.stored}"
        + (f", CRC 0x{s.stored_crc16:04x}" if s.stored == "valid" else "")
        + (f", {s.store_written} of {s.store_total} bytes written" if s.stored == "writing" else ""),
        f"mode: {s.mode}"
        + (" (ramping to the first sample)" if s.ramping else "")
        + (f", failsafe returned joint(s) {', '.join(map(str, s.failsafe))} to neutral" if s.failsafe else "")
        + f", pulses {' '.join(f'{p} µs' for p in s.pulse_us)}, frame {s.frames}",
        "last reset: " + (", ".join(s.reset_cause) if s.reset_cause else "seen and cleared by a host"),
        f"link: {s.bad_frames} bad frames, {s.uart_overruns} UART overruns; stack never reached {s.stack_free_bytes} B",
    ]
    if not i.flash_table_valid:
        lines.append("compiled-in table: none or invalid")
    return lines
