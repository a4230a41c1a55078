"""SetpointTable: a time series of servo pulse widths, the unit of export.

A table holds ``length`` samples of ``joints`` pulse widths in microseconds,
played at ``rate_hz`` (sample-major: row ``i`` is time ``i / rate_hz`` s). It
carries the per-joint pulse limits it must respect, so every boundary that
could let a bad setpoint through (export, upload, firmware) can re-check it.
"""

from __future__ import annotations

import binascii
import hashlib
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from symfish.infra.errors import BadValue, ExportError

__all__ = ["SetpointTable", "table_crc16", "table_sha256"]


def table_crc16(pulses_us: np.ndarray) -> int:
    """CRC-16/XMODEM of the samples as little-endian uint16, sample-major.

    This is the whole-table checksum the firmware verifies after an upload
    (avr-libc ``_crc_xmodem_update``; ``binascii.crc_hqx`` on the host).
    """
    data = np.ascontiguousarray(pulses_us, dtype="<u2").tobytes()
    return binascii.crc_hqx(data, 0)


def table_sha256(pulses_us: np.ndarray) -> str:
    """SHA-256 (hex) of the same bytes as :func:`table_crc16` (little-endian uint16)."""
    data = np.ascontiguousarray(pulses_us, dtype="<u2").tobytes()
    return hashlib.sha256(data).hexdigest()


@dataclass(frozen=True)
class SetpointTable:
    """Servo setpoints of one gait, ready to export or upload.

    Attributes
    ----------
    joint_names
        Names of the joints, one per column.
    rate_hz
        Sample rate of the table (Hz).
    pulses_us
        Integer pulse widths (µs), shape (length, joints).
    min_us, max_us
        Per-joint pulse limits (µs) the table must respect.
    neutral_us
        Per-joint neutral pulse (µs), the safe position.
    angles_rad
        The joint angles (rad) the pulses encode, shape (length, joints).
    metadata
        Model name + hash, wave family + parameters, etc. (JSON-able).
    """

    joint_names: tuple[str, ...]
    rate_hz: float
    pulses_us: np.ndarray
    min_us: tuple[int, ...]
    max_us: tuple[int, ...]
    neutral_us: tuple[int, ...]
    angles_rad: np.ndarray | None = None
    metadata: dict[str, Any] = field(default_factory=dict)

    @property
    def length(self) -> int:
        """Number of samples (rows)."""
        return int(self.pulses_us.shape[0])

    @property
    def joints(self) -> int:
        """Number of joints (columns)."""
        return int(self.pulses_us.shape[1])

    @property
    def crc16(self) -> int:
        """Whole-table CRC-16/XMODEM (see :func:`table_crc16`)."""
        return table_crc16(self.pulses_us)

    @property
    def samples_sha256(self) -> str:
        """SHA-256 (hex) of the samples as little-endian uint16 (see :func:`table_sha256`)."""
        return table_sha256(self.pulses_us)

    @property
    def times_s(self) -> np.ndarray:
        """Time of each sample, i / rate_hz (s)."""
        return np.arange(self.length) / self.rate_hz

    def violations(self) -> list[BadValue]:
        """Every sample outside its joint's [min_us, max_us], as problems."""
        problems: list[BadValue] = []
        pulses = np.asarray(self.pulses_us)
        for j, name in enumerate(self.joint_names):
            lo, hi = self.min_us[j], self.max_us[j]
            bad = np.nonzero((pulses[:, j] < lo) | (pulses[:, j] > hi))[0]
            for i in bad:
                problems.append(
                    BadValue(
                        field=f"joint {name}, t = {i / self.rate_hz:.4f} s (sample {i})",
                        value=int(pulses[i, j]),
                        allowed=f"pulse within [{lo}, {hi}] µs",
                    )
                )
        return problems

    def check_limits(self) -> None:
        """Raise :class:`ExportError` naming every out-of-limit setpoint."""
        if self.pulses_us.ndim != 2 or self.pulses_us.shape[1] != len(self.joint_names):
            raise ExportError(f"table shape {self.pulses_us.shape} does not match {len(self.joint_names)} joints")
        problems = self.violations()
        if problems:
            raise ExportError(
                f"{len(problems)} setpoint(s) outside the servo limits; nothing written",
                problems[:20],
            )
