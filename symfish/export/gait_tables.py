"""Model + wave → checked gait → setpoint table: the one path every table is made by.

:func:`gait_table` is the job behind ``symfish export``, the demo's gait stage,
``symfish optimize --export`` and the notebooks:

1. the gait of one period (:func:`symfish.gait.checked_gait`; ``method="chord"``
   samples the swimmer's and optimiser's chord fit instead of the QP IK);
2. its servo check — the tethered check of the gait stage (head on a steady
   path), or, when ``free_swim`` is given, the free-swimming re-simulation
   that ``symfish optimize`` ran (the tethered check is then recorded too);
   a failed governing check is refused (:class:`~symfish.infra.errors.ExportError`)
   unless ``clip``;
3. one period resampled to the table rate by a periodic spline; when the
   period is not a whole number of table samples it is rounded *up* and the
   loop plays slightly slower (the played frequency is in the metadata and
   in :attr:`GaitTable.notes`);
4. ``periods`` copies calibrated to pulse widths, every setpoint checked
   against its joint's limits (:func:`symfish.export.build_table`).

The metadata is the same whoever calls: wave (family, parameters,
direction), gait (method, head, periods, played frequency), servo check.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from symfish.export.calibrate import build_table
from symfish.export.firmware import unplayable_reasons
from symfish.export.formats import TABLE_FORMATS, write_table
from symfish.export.resample import resample_periodic
from symfish.export.table import SetpointTable
from symfish.gait.checked import CheckedGait, GaitOptions, checked_gait
from symfish.gait.gait import Gait, sample_times
from symfish.gait.generate import is_periodic
from symfish.gait.motion import evaluate_motion
from symfish.gait.servo import ServoCheck
from symfish.infra.errors import BadValue, ExportError
from symfish.model.fish import FishModel
from symfish.swim.motion import chord_joint_motion
from symfish.waves import Wave

__all__ = ["GaitTable", "FreeSwimCheck", "gait_table", "playable_formats", "servo_problems", "write_tables"]


@dataclass(frozen=True)
class FreeSwimCheck:
    """A servo check made elsewhere on the free-swimming fish: passed, and one line saying what."""

    passed: bool
    summary: str


@dataclass(frozen=True)
class GaitTable:
    """A checked gait, its setpoint table, the frequency the loop plays at (Hz), notes to print."""

    checked: CheckedGait
    table: SetpointTable
    played_hz: float
    stretched: bool
    notes: tuple[str, ...]


def servo_problems(check: ServoCheck) -> list[BadValue]:
    """One problem per exceeded limit: joint, limit, usage and the first time it is exceeded."""
    problems = []
    for j in check.joints:
        for limit in j.violated:
            first = float(j.violations[limit][0])
            problems.append(
                BadValue(
                    f"joint {j.name}, {limit} limit",
                    f"{100 * j.usage[limit]:.1f} % (first at t = {first:.3f} s)",
                    "<= 100 % of the limit",
                )
            )
    return problems


def _chord_gait(model: FishModel, wave: Wave, rate_hz: float) -> Gait:
    """One period of the swimmer's chord fit (exact AD derivatives), as a :class:`Gait`."""
    t = sample_times(wave.period, rate_hz)
    motion = chord_joint_motion(model, wave.family, wave.direction)
    q, dq, ddq = evaluate_motion(motion, t, wave.p)
    names = tuple(j.name for j in model.joints)
    periodic = is_periodic(wave, wave.period)
    return Gait(
        t,
        q,
        dq,
        ddq,
        names,
        t.size / wave.period,
        wave.period,
        periodic,
        "chord",
        np.zeros(t.size),
        np.zeros(q.shape, dtype=bool),
        wave.family,
        dict(wave.params),
        "axis",
    )


def _metadata(
    cg: CheckedGait, played_hz: float, periods: int, free_swim: FreeSwimCheck | None, extra: Mapping[str, Any] | None
) -> dict[str, Any]:
    check = cg.check
    tethered = {
        "kind": "tethered gait (head on a steady path)",
        "envelope": check.envelope,
        "passed": check.passed,
        "peak_use": {j.name: round(max(j.usage.values()), 6) for j in check.joints},
    }
    meta: dict[str, Any] = {
        "wave": {"family": cg.wave.family, "parameters": dict(cg.wave.params), "direction": cg.wave.direction},
        "gait": {"method": cg.gait.method, "head": cg.gait.head, "periods": periods, "played_f_hz": played_hz},
        "servo_check": tethered,
    }
    if free_swim is not None:
        meta["servo_check"] = {
            "kind": "free-swimming re-simulation",
            "passed": free_swim.passed,
            "summary": free_swim.summary,
            "tethered": tethered,
        }
    meta.update(extra or {})
    return meta


def _governing(cg: CheckedGait, free_swim: FreeSwimCheck | None, clip: bool) -> list[str]:
    """Refuse a failed governing check unless ``clip``; the notes to print."""
    if free_swim is not None:
        if not free_swim.passed and not clip:
            raise ExportError(
                "the free-swimming servo check failed; nothing written",
                [BadValue("servo check", free_swim.summary, "passed")],
            )
        notes = (
            []
            if cg.check.passed
            else [
                "the tethered check of this gait (head held on its path) exceeds a servo limit; the "
                f"table is exported on the free-swimming check: {free_swim.summary}"
            ]
        )
        return notes + (["exported despite a failed servo check (clip)"] if not free_swim.passed else [])
    if cg.check.passed:
        return []
    if not clip:
        raise ExportError(
            "the gait fails the servo check; nothing written (clip=True, or --clip, exports it anyway)",
            servo_problems(cg.check),
        )
    return ["the gait fails the servo check; exported anyway because of clip"]


def gait_table(
    model: FishModel,
    wave: Wave,
    *,
    rate_hz: float = 50.0,
    periods: int = 1,
    clip: bool = False,
    options: GaitOptions | None = None,
    free_swim: FreeSwimCheck | None = None,
    metadata: Mapping[str, Any] | None = None,
) -> GaitTable:
    """The checked setpoint table of ``periods`` loops of ``wave`` on ``model`` at ``rate_hz`` (Hz).

    See the module docstring for the steps. ``options.method`` may be "qp",
    "closed-form" or "chord". ExportError when the wave does not repeat, the
    governing servo check fails or a setpoint leaves its limits (unless
    ``clip``: then clipped, with counts in the metadata).
    """
    if not isinstance(periods, int) or periods < 1:
        raise ExportError("invalid table length", [BadValue("periods", periods, "an integer >= 1")])
    if wave.frequency_hz is None:
        raise ExportError(
            f"the {wave.family} wave has no tail-beat frequency, so it cannot loop as a table",
            [BadValue("wave", wave.family, "a family periodic in t")],
        )
    options = options or GaitOptions()
    gait = _chord_gait(model, wave, options.rate_hz) if options.method == "chord" else None
    cg = checked_gait(model, wave, options, periods=1.0, gait=gait)
    if not cg.gait.periodic:
        raise ExportError(
            f"the {wave.family} gait is not periodic, so it cannot loop as a table",
            [BadValue("wave", wave.family, "a family periodic in t")],
        )
    notes = _governing(cg, free_swim, clip)
    exact = wave.period * rate_hz
    stretched = abs(exact - round(exact)) > 1e-6 * max(exact, 1.0)
    samples = resample_periodic(cg.gait.t, cg.gait.q, wave.period, rate_hz, stretch=stretched)
    played = 1.0 / samples.period_s
    n = samples.angles_rad.shape[0]
    if stretched:
        notes.append(
            f"one period ({wave.period:.6g} s) is {exact:.4g} samples at {rate_hz:g} Hz: "
            f"played as {n} samples, i.e. at {played:.6g} Hz instead of "
            f"{wave.frequency_hz:.6g} Hz"
        )
    angles = np.tile(samples.angles_rad, (periods, 1))
    table = build_table(model, angles, rate_hz, clip=clip, metadata=_metadata(cg, played, periods, free_swim, metadata))
    return GaitTable(cg, table, played, stretched, tuple(notes))


def playable_formats(table: SetpointTable) -> tuple[tuple[str, ...], list[str]]:
    """The formats ``table`` may be written in, and a note when the C header is left out.

    CSV and JSON are data anyone can read; a C header is firmware for a board
    (:mod:`symfish.export.firmware`), so it is written only when some board
    can compile the table in.
    """
    reasons = unplayable_reasons(table, compiled=True)
    if not reasons:
        return TABLE_FORMATS, []
    return (
        tuple(f for f in TABLE_FORMATS if f != "h"),
        ["no C header written: no symfish board can play this table (" + "; ".join(str(p) for p in reasons) + ")"],
    )


def write_tables(
    table: SetpointTable, folder: str | Path, stem: str, formats: tuple[str, ...] = TABLE_FORMATS
) -> list[Path]:
    """Write ``table`` as ``folder/stem.<fmt>`` for every format (atomic, deterministic)."""
    folder = Path(folder)
    return [write_table(table, folder / f"{stem}.{fmt}") for fmt in formats]
