"""What the symfish firmware (``codegen/firmware``) plays: the one statement of its limits.

The firmware is a table player for two boards. Everything the host must know
about it before exporting a C header, uploading a table or building and
flashing the firmware is stated here once; ``tests/firmware`` checks every
number against the C headers (``src/protocol.h``, ``src/board.h``) and the
firmware Makefile, so the two sides cannot drift apart.

- **Rate**: one table sample per servo frame, an integer rate in
  :data:`RATE_MIN_HZ`..:data:`RATE_MAX_HZ` Hz (``SYMFISH_RATE_MIN/MAX``).
- **Joints**: one Timer1 output-compare channel per joint: 2 on the Uno
  (ATmega328P), 3 on the Mega (ATmega2560) (``BOARD_MAX_JOINTS``).
- **Pulses**: every limit and sample in :data:`PULSE_MIN_US`..
  :data:`PULSE_MAX_US` µs (``SYMFISH_PULSE_MIN/MAX_US``); channel j rises
  ``PULSE_MAX_US × j`` after channel 0, so pulses never overlap.
- **Table size**: an upload goes to a RAM buffer of ``ram_values`` setpoints
  (``BOARD_RAM_VALUES``); a compiled-in table is one ``PROGMEM`` array of at
  most ``flash_table_bytes`` bytes: avr-gcc's 32767-byte object limit, and on
  the Uno the flash left after the bootloader and :data:`CODE_RESERVE_BYTES`
  for the firmware's code.

:func:`check_playable` refuses a table a board cannot play, naming the reason
and the board it would fit.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import TYPE_CHECKING

from symfish.infra.errors import BadValue, ExportError
from symfish.link.boards import BOARDS

if TYPE_CHECKING:
    from symfish.export.table import SetpointTable

__all__ = [
    "RATE_MIN_HZ",
    "RATE_MAX_HZ",
    "PULSE_MIN_US",
    "PULSE_MAX_US",
    "AVR_MAX_OBJECT_BYTES",
    "CODE_RESERVE_BYTES",
    "Mcu",
    "MCUS",
    "get_mcu",
    "playable_problems",
    "boards_for",
    "check_playable",
    "unplayable_reasons",
]

RATE_MIN_HZ = 40
"""Slowest table rate (Hz): one sample per servo frame of at most 25 ms."""
RATE_MAX_HZ = 100
"""Fastest table rate (Hz): a 10 ms frame still holds three staggered pulses."""
PULSE_MIN_US = 400
"""Shortest pulse (µs); the compare ISR re-arms the falling edge well within it."""
PULSE_MAX_US = 2600
"""Longest pulse (µs), and the stagger between channels (so pulses never overlap)."""
AVR_MAX_OBJECT_BYTES = 32767
"""Largest single object avr-gcc accepts (16-bit ``size_t``): 16383 uint16 setpoints."""
CODE_RESERVE_BYTES = 8192
"""Flash kept for the firmware's code and data (measured 7.6 KB without a table on the Mega; a test keeps it below)."""


@dataclass(frozen=True)
class Mcu:
    """One board the firmware runs on, as the host's limits need it (from :data:`symfish.link.boards.BOARDS`).

    ``name`` is avr-gcc's ``-mmcu`` (and the firmware build folder);
    ``mcu_id`` the id HELLO reports; ``ram_values`` the setpoints of one RAM
    upload buffer; ``flash_bytes`` and ``bootloader_bytes`` the flash (bytes)
    and the part the Arduino bootloader keeps.
    """

    key: str
    name: str
    board: str
    mcu_id: int
    max_joints: int
    ram_values: int
    flash_bytes: int
    bootloader_bytes: int

    @property
    def label(self) -> str:
        """``"the Uno (atmega328p)"``, for messages."""
        return f"the {self.board} ({self.name})"

    @property
    def flash_table_bytes(self) -> int:
        """Largest compiled-in table (bytes of ``symfish_table``)."""
        free = self.flash_bytes - self.bootloader_bytes - CODE_RESERVE_BYTES
        return min(AVR_MAX_OBJECT_BYTES, free)

    def max_samples(self, joints: int, compiled: bool) -> int:
        """Longest table of ``joints`` joints: compiled in (flash) or uploaded (RAM)."""
        values = self.flash_table_bytes // 2 if compiled else self.ram_values
        return values // max(joints, 1)


MCUS: dict[str, Mcu] = {
    b.key: Mcu(b.key, b.mcu, b.label, b.mcu_id, b.max_joints, b.ram_values, b.flash_bytes, b.bootloader_bytes)
    for b in BOARDS
}
"""The boards of :data:`symfish.link.boards.BOARDS`, by the short name the CLI takes (``--mcu uno|mega``)."""


def get_mcu(name: str | Mcu) -> Mcu:
    """The board named ``name``: ``uno``/``mega`` or the MCU (``atmega328p``/``atmega2560``)."""
    if isinstance(name, Mcu):
        return name
    for mcu in MCUS.values():
        if str(name).lower() in (mcu.key, mcu.name):
            return mcu
    names = ", ".join(f"{m.key} ({m.name})" for m in MCUS.values())
    raise ExportError("unknown board", [BadValue("mcu", name, f"one of: {names}")])


def _rate_problems(table: SetpointTable) -> list[BadValue]:
    rate = float(table.rate_hz)
    whole = abs(rate - round(rate)) <= 1e-9 * max(abs(rate), 1.0)
    if not (whole and RATE_MIN_HZ <= round(rate) <= RATE_MAX_HZ):
        return [
            BadValue(
                "rate_hz",
                table.rate_hz,
                f"a whole number of Hz in {RATE_MIN_HZ}..{RATE_MAX_HZ} (the firmware plays one sample per servo frame)",
            )
        ]
    return []


def _pulse_problems(table: SetpointTable) -> list[BadValue]:
    import numpy as np  # the board table itself is read by the command line without NumPy

    problems = []
    allowed = f"in the firmware's pulse range {PULSE_MIN_US}..{PULSE_MAX_US} µs"
    for key in ("min_us", "max_us", "neutral_us"):
        for name, value in zip(table.joint_names, getattr(table, key), strict=False):
            if not PULSE_MIN_US <= int(value) <= PULSE_MAX_US:
                problems.append(BadValue(f"joint {name} {key}", int(value), allowed))
    pulses = np.asarray(table.pulses_us)
    bad = (pulses < PULSE_MIN_US) | (pulses > PULSE_MAX_US)
    if pulses.ndim == 2 and bad.any():
        i, j = (int(v) for v in np.argwhere(bad)[0])
        problems.append(
            BadValue(
                f"sample {i} of joint {table.joint_names[j]} ({int(bad.sum())} in all)", int(pulses[i, j]), allowed
            )
        )
    return problems


def playable_problems(table: SetpointTable, mcu: str | Mcu, *, compiled: bool) -> list[BadValue]:
    """Why ``mcu`` cannot play ``table`` (empty when it can).

    ``compiled`` — the table is compiled into the firmware (C header, flash
    limit) rather than uploaded into RAM (buffer limit).
    """
    board = get_mcu(mcu)
    problems = _rate_problems(table)
    if table.joints > board.max_joints:
        problems.append(
            BadValue(
                "joints", table.joints, f"at most {board.max_joints} on {board.label} (one Timer1 channel per joint)"
            )
        )
    limit = board.max_samples(table.joints, compiled)
    if table.length > limit:
        where = "its flash (compiled-in table)" if compiled else "its RAM upload buffer"
        problems.append(
            BadValue("length", table.length, f"at most {limit} samples of {table.joints} joints in {where}")
        )
    return problems + _pulse_problems(table)


def boards_for(table: SetpointTable, *, compiled: bool) -> list[Mcu]:
    """The boards that can play ``table``."""
    return [m for m in MCUS.values() if not playable_problems(table, m, compiled=compiled)]


def unplayable_reasons(table: SetpointTable, *, compiled: bool) -> list[BadValue]:
    """Why no board can play ``table``, one problem per field (empty when some board can)."""
    if boards_for(table, compiled=compiled):
        return []
    reasons = {p.field: p for m in MCUS.values() for p in playable_problems(table, m, compiled=compiled)}
    return list(reasons.values())


def check_playable(
    table: SetpointTable, mcu: str | Mcu | None = None, *, compiled: bool, consequence: str = "nothing written"
) -> Mcu:
    """The board that plays ``table`` (``mcu``, else the first that fits); ExportError if none.

    The error names every reason and, when only another board fits, that board.
    """
    fits = boards_for(table, compiled=compiled)
    if mcu is None:
        if fits:
            return fits[0]
        raise ExportError(
            f"no symfish board can play this table; {consequence}", unplayable_reasons(table, compiled=compiled)
        )
    board = get_mcu(mcu)
    problems = playable_problems(table, board, compiled=compiled)
    if problems:
        other = f"it would fit {' or '.join(m.label for m in fits)}" if fits else "no symfish board plays it"
        raise ExportError(f"{board.label} cannot play this table ({other}); {consequence}", problems)
    return board
