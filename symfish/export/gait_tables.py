"""From a wave to checked setpoint tables: gait → servo check → one period → table.

This is the export path shared by ``symfish export`` and ``symfish optimize
--export``: the gait is solved (QP IK with the joint limits), its torques are
computed with the hydrodynamic load, the servo check must pass (or an
:class:`~symfish.errors.ExportError` names what failed), one period is
resampled at the table rate and calibrated into pulses.
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

from symfish.errors import ExportError, Problem
from symfish.export.calibrate import build_table
from symfish.export.formats import write_table
from symfish.export.resample import resample_periodic
from symfish.export.table import SetpointTable
from symfish.model import FishModel

__all__ = ["GaitTable", "table_from_angles", "table_from_wave", "write_tables", "FORMATS"]

FORMATS = ("csv", "json", "h")


@dataclass(frozen=True)
class GaitTable:
    """A table with the servo check it passed and the loop frequency it plays at (Hz)."""

    table: SetpointTable
    check: object
    played_hz: float


def table_from_wave(model: FishModel, wave, rate_hz: float = 50.0, *, envelope: str = "torque-speed",
                    forward_speed_m_s: float = 0.0, clip: bool = False, gait_rate_hz: float = 1000.0) -> GaitTable:
    """One period of ``wave``'s gait as a table at ``rate_hz``; ExportError if the servos cannot play it."""
    from symfish.gait import check_servos, gait_torques, solve_gait

    gait = solve_gait(model, wave, rate_hz=gait_rate_hz, periods=1.0)
    torques = gait_torques(model, gait, forward_speed_m_s=forward_speed_m_s)
    check = check_servos(model, gait, torques, envelope=envelope)
    if not check.passed and not clip:
        raise ExportError("the gait fails the servo check; nothing exported (use clip to force)",
                          [Problem("servo check", "failed", check.report())])
    meta = {"wave": {"family": wave.family, "parameters": dict(wave.params), "L_m": wave.L},
            "servo_check": "passed" if check.passed else "failed (clipped)"}
    table, played = table_from_angles(model, gait.t, gait.q, 1.0 / wave.params["f"], rate_hz,
                                      metadata=meta, clip=clip)
    return GaitTable(table, check, played)


def table_from_angles(model: FishModel, t, q, period_s: float, rate_hz: float = 50.0, *,
                      metadata: dict | None = None, clip: bool = False) -> tuple[SetpointTable, float]:
    """One period of joint angles ``q`` (rad) at times ``t`` (s) as a table; returns (table, played Hz).

    When the period is not a whole number of table samples, the loop is played
    slightly stretched (``resample_periodic(stretch=True)``); the frequency it
    plays at is recorded in the metadata as ``played_hz``.
    """
    samples = resample_periodic(t, q, period_s, rate_hz, stretch=True)
    played = 1.0 / samples.period_s
    meta = {**(metadata or {}), "played_hz": played}
    return build_table(model, samples.angles_rad, rate_hz, metadata=meta, clip=clip), played


def write_tables(table: SetpointTable, folder: str | Path, stem: str,
                 formats: tuple[str, ...] = FORMATS) -> list[Path]:
    """Write ``table`` as ``folder/stem.<fmt>`` for every format (atomic, deterministic)."""
    folder = Path(folder)
    return [write_table(table, folder / f"{stem}.{fmt}") for fmt in formats]
