"""Decoded replies of the board: HELLO (board info) and STATUS."""

from __future__ import annotations

import struct
from dataclasses import dataclass

from symfish.export.firmware import MCUS
from symfish.link.protocol import FrameError

__all__ = [
    "BoardInfo",
    "BoardStatus",
    "MCU_NAMES",
    "MODE_NAMES",
    "SOURCE_NAMES",
    "RESET_UNSEEN",
    "STORE_NAMES",
    "reset_cause",
]

MCU_NAMES = {m.mcu_id: m.name for m in MCUS.values()}
MODE_NAMES = {0: "neutral", 1: "playing", 2: "manual"}
SOURCE_NAMES = {0: "none", 1: "flash", 2: "ram", 3: "persisted"}
#: STATUS state of the persisted table (EEPROM record): why it is (not) used at power-on
STORE_NAMES = {
    0: "none",
    1: "valid",
    2: "writing",
    3: "incomplete (a write never finished)",
    4: "invalid (unknown record version)",
    5: "invalid (joints, rate or length this board cannot play)",
    6: "invalid (CRC mismatch)",
    7: "invalid (a pulse outside the board's limits)",
}
RESET_UNSEEN = 0x80  # STATUS reset flags: a reset the host has not cleared
_MCUSR_BITS = ((0x01, "power-on"), (0x02, "external"), (0x04, "brown-out"), (0x08, "watchdog"), (0x10, "jtag"))


def reset_cause(flags: int) -> tuple[str, ...]:
    """Names of the reset causes in STATUS reset flags (MCUSR | RESET_UNSEEN).

    ``()`` once the host cleared them; ``("unknown",)`` for a reset whose
    MCUSR was 0 (e.g. cleared by a bootloader).
    """
    if not flags & RESET_UNSEEN:
        return ()
    return tuple(name for bit, name in _MCUSR_BITS if flags & bit) or ("unknown",)


@dataclass(frozen=True)
class BoardInfo:
    """What a board reports on HELLO.

    ``max_samples`` is the longest table its RAM buffer takes; ``min_us``,
    ``max_us`` and ``neutral_us`` are its compiled-in per-joint pulse limits
    (µs), which an upload can never widen.
    """

    proto_version: int
    fw_version: tuple[int, int]
    mcu: str
    joints: int
    max_samples: int
    flash_table_valid: bool
    min_us: tuple[int, ...]
    max_us: tuple[int, ...]
    neutral_us: tuple[int, ...]

    @classmethod
    def from_payload(cls, data: bytes) -> BoardInfo:
        """Parse the ACK payload of HELLO (after the echoed request type)."""
        if len(data) < 8:
            raise FrameError(f"HELLO reply of {len(data)} bytes is too short")
        proto, major, minor, mcu, joints, max_samples, flash_ok = struct.unpack_from("<BBBBBHB", data)
        if len(data) != 8 + 6 * joints:
            raise FrameError(f"HELLO reply of {len(data)} bytes for {joints} joints")
        lims = struct.unpack_from(f"<{3 * joints}H", data, 8)
        return cls(
            proto_version=proto,
            fw_version=(major, minor),
            mcu=MCU_NAMES.get(mcu, f"unknown mcu {mcu}"),
            joints=joints,
            max_samples=max_samples,
            flash_table_valid=bool(flash_ok),
            min_us=tuple(lims[0::3]),
            max_us=tuple(lims[1::3]),
            neutral_us=tuple(lims[2::3]),
        )


@dataclass(frozen=True)
class BoardStatus:
    """What a board reports on STATUS.

    ``source`` is where the active table lives: ``none``, ``flash`` (compiled
    in), ``ram`` (uploaded) or ``persisted`` (uploaded and the same as the
    valid EEPROM record, or loaded from it at boot). ``next_index`` is the
    table sample the next 1/rate_hz frame plays; ``pulse_us`` the widths (µs)
    of the current frame, one per joint; ``max_step_us`` the slew limit (µs
    per frame) every pulse change obeys; ``frames`` counts servo frames since
    boot; ``stack_free_bytes`` is the RAM the stack has never reached since
    boot (high-water mark, bytes); ``reset_flags`` the MCU's reset cause
    (MCUSR) with :data:`RESET_UNSEEN`, kept until
    :meth:`~symfish.link.board.Board.clear_reset`. After any reset but a
    power-on the board starts stopped at neutral. ``stored`` is the state of
    the persisted table (:data:`STORE_NAMES`), ``stored_crc16`` its table CRC,
    ``store_written``/``store_total`` the bytes of an EEPROM write; ``ramping``
    says a START is still moving to the table's first sample; ``failsafe``
    lists the joints whose SET setpoint went stale and returned to neutral.
    """

    mode: str
    source: str
    joints: int
    rate_hz: int
    length: int
    crc16: int
    next_index: int
    frames: int
    uploading: bool
    upload_received: int
    bad_frames: int
    uart_overruns: int
    reset_flags: int
    stack_free_bytes: int
    stored: str
    stored_crc16: int
    store_written: int
    store_total: int
    ramping: bool
    failsafe: tuple[int, ...]
    max_step_us: tuple[int, ...]
    pulse_us: tuple[int, ...]

    @property
    def reset_cause(self) -> tuple[str, ...]:
        """Causes of a reset the host has not cleared yet (see :func:`reset_cause`)."""
        return reset_cause(self.reset_flags)

    @classmethod
    def from_payload(cls, data: bytes) -> BoardStatus:
        """Parse the ACK payload of STATUS (after the echoed request type)."""
        head = struct.Struct("<BBBBHHHIBHHHBHBHHHBB")
        if len(data) < head.size:
            raise FrameError(f"STATUS reply of {len(data)} bytes is malformed")
        (
            mode,
            src,
            joints,
            rate,
            length,
            crc,
            index,
            frames,
            up,
            received,
            bad,
            overruns,
            flags,
            stack_free,
            stored,
            stored_crc,
            written,
            total,
            ramping,
            failsafe,
        ) = head.unpack_from(data)
        if len(data) != head.size + 4 * joints:
            raise FrameError(f"STATUS reply of {len(data)} bytes for {joints} joints")
        steps = struct.unpack_from(f"<{joints}H", data, head.size)
        pulses = struct.unpack_from(f"<{joints}H", data, head.size + 2 * joints)
        return cls(
            mode=MODE_NAMES.get(mode, str(mode)),
            source=SOURCE_NAMES.get(src, str(src)),
            joints=joints,
            rate_hz=rate,
            length=length,
            crc16=crc,
            next_index=index,
            frames=frames,
            uploading=bool(up),
            upload_received=received,
            bad_frames=bad,
            uart_overruns=overruns,
            reset_flags=flags,
            stack_free_bytes=stack_free,
            stored=STORE_NAMES.get(stored, f"unknown state {stored}"),
            stored_crc16=stored_crc,
            store_written=written,
            store_total=total,
            ramping=bool(ramping),
            failsafe=tuple(j for j in range(joints) if failsafe >> j & 1),
            max_step_us=tuple(steps),
            pulse_us=tuple(pulses),
        )
