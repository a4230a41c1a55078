"""Joint angles of one gait period → a checked setpoint table, and writing it in every format.

Used by ``symfish optimize --export`` on the joint motion the optimiser
used; ``symfish export`` builds its table from a solved gait the same way
(one period, periodic resampling, calibration with the limits re-checked by
:func:`symfish.export.build_table`).
"""

from __future__ import annotations

from pathlib import Path

from symfish.export.calibrate import build_table
from symfish.export.formats import TABLE_FORMATS, write_table
from symfish.export.resample import resample_periodic
from symfish.export.table import SetpointTable
from symfish.model import FishModel

__all__ = ["table_from_angles", "write_tables"]


def table_from_angles(model: FishModel, t, q, period_s: float, rate_hz: float = 50.0, *,
                      metadata: dict | None = None, clip: bool = False) -> tuple[SetpointTable, float]:
    """One period of joint angles ``q`` (rad) at times ``t`` (s) as a table; returns (table, played Hz).

    When the period is not a whole number of table samples, the loop is played
    slightly stretched (``resample_periodic(stretch=True)``); the frequency it
    plays at is recorded in the metadata as ``played_hz``. Out-of-limit
    setpoints raise :class:`~symfish.errors.ExportError` (unless ``clip``).
    """
    samples = resample_periodic(t, q, period_s, rate_hz, stretch=True)
    played = 1.0 / samples.period_s
    meta = {**(metadata or {}), "played_hz": played}
    return build_table(model, samples.angles_rad, rate_hz, metadata=meta, clip=clip), played


def write_tables(table: SetpointTable, folder: str | Path, stem: str,
                 formats: tuple[str, ...] = TABLE_FORMATS) -> list[Path]:
    """Write ``table`` as ``folder/stem.<fmt>`` for every format (atomic, deterministic)."""
    folder = Path(folder)
    return [write_table(table, folder / f"{stem}.{fmt}") for fmt in formats]
