"""Joint angles (rad) → servo pulse widths (µs), and a setpoint table built from them.

Each joint's :class:`~symfish.model.Calibration` maps an angle to a pulse:
``pulse_us = neutral_us + direction · us_per_rad · angle_rad``, rounded to the
nearest integer microsecond (``numpy.rint``, ties to even — ties are a set of
measure zero for real gaits, and the rule is deterministic).

Dead band: **not applied** here. ``deadband_us`` is a property of the servo's
own controller, which already ignores command changes smaller than it. Holding
samples in the table as well would apply the dead band twice, add up to one
dead band of lag and amplitude error, and (if done between consecutive
samples) freeze any slow motion whose per-sample step is below the band. The
table therefore encodes the ideal command; the dead band is recorded in the
table metadata (``deadband_us`` per joint) so a reader knows the resolution
the servo will actually deliver.
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from typing import Any

import numpy as np

from symfish.export.table import SetpointTable
from symfish.infra.errors import BadValue, ExportError
from symfish.model.fish import FishModel

__all__ = [
    "angles_to_pulses",
    "pulses_to_angles",
    "build_table",
    "clipped_count",
    "ANGLE_TOL_RAD",
    "MAX_LISTED",
]

ANGLE_TOL_RAD = 1e-9
"""Float noise (rad) tolerated beyond an angle limit before a sample is refused."""

MAX_LISTED = 20
"""At most this many offending samples are listed in one ExportError."""


def _angles_2d(model: FishModel, angles_rad: Any) -> np.ndarray:
    """Angles as a float (N, J) array with J = model.n_joints, N >= 1."""
    try:
        angles = np.asarray(angles_rad, dtype=float)
    except (TypeError, ValueError) as exc:
        raise ExportError(f"joint angles are not numeric: {exc}") from None
    if angles.ndim == 1 and model.n_joints == 1:
        angles = angles[:, None]
    if angles.ndim != 2 or angles.shape[1] != model.n_joints or angles.shape[0] < 1:
        raise ExportError(
            "joint angles have the wrong shape",
            [
                BadValue(
                    "angles_rad.shape",
                    tuple(angles.shape),
                    f"(samples >= 1, {model.n_joints}) for model {model.name!r}",
                )
            ],
        )
    return angles


def _calibration_arrays(model: FishModel) -> tuple[np.ndarray, np.ndarray]:
    """Per-joint neutral (µs) and signed gain direction · us_per_rad (µs/rad)."""
    cals = [j.calibration for j in model.joints]
    neutral = np.array([c.neutral_us for c in cals], dtype=float)
    gain = np.array([c.direction * c.us_per_rad for c in cals], dtype=float)
    return neutral, gain


def angles_to_pulses(model: FishModel, angles_rad: Any) -> np.ndarray:
    """Pulse widths (integer µs, int64, shape (N, J)) for joint angles (rad, (N, J)).

    No limit is checked here (see :func:`build_table`); non-finite angles are
    refused because they have no pulse.
    """
    angles = _angles_2d(model, angles_rad)
    _refuse_non_finite(model, angles, rate_hz=None)
    neutral, gain = _calibration_arrays(model)
    return np.rint(neutral + gain * angles).astype(np.int64)


def pulses_to_angles(model: FishModel, pulses_us: Any) -> np.ndarray:
    """Joint angles (rad, float, (N, J)) encoded by pulse widths (µs, (N, J)).

    The exact inverse of the affine calibration; after rounding in
    :func:`angles_to_pulses` the round trip is within ``0.5 / us_per_rad`` rad.
    """
    pulses = _angles_2d(model, pulses_us)
    neutral, gain = _calibration_arrays(model)
    return (pulses - neutral) / gain


def _where(model: FishModel, i: int, j: int, rate_hz: float | None) -> str:
    """Human-readable location of sample i of joint j."""
    name = model.joints[j].name
    if rate_hz is None:
        return f"joint {name}, sample {i}"
    return f"joint {name}, t = {i / rate_hz:.4f} s (sample {i})"


def _refuse_non_finite(model: FishModel, angles: np.ndarray, rate_hz: float | None) -> None:
    bad = np.argwhere(~np.isfinite(angles))
    if bad.size:
        problems = [
            BadValue(_where(model, int(i), int(j), rate_hz), float(angles[i, j]), "a finite angle in rad")
            for i, j in bad[:MAX_LISTED]
        ]
        raise ExportError(f"{len(bad)} joint angle(s) are NaN or infinite; no table built", problems)


def _limit_arrays(model: FishModel) -> dict[str, np.ndarray]:
    return {
        "amin": np.array([j.angle_min_rad for j in model.joints]),
        "amax": np.array([j.angle_max_rad for j in model.joints]),
        "pmin": np.array([j.calibration.min_us for j in model.joints], dtype=np.int64),
        "pmax": np.array([j.calibration.max_us for j in model.joints], dtype=np.int64),
    }


def _limit_problems(
    model: FishModel, angles: np.ndarray, pulses: np.ndarray, rate_hz: float
) -> tuple[int, list[BadValue]]:
    """Count and list every sample outside its angle or pulse limit."""
    lim = _limit_arrays(model)
    bad_a = (angles < lim["amin"] - ANGLE_TOL_RAD) | (angles > lim["amax"] + ANGLE_TOL_RAD)
    bad_p = (pulses < lim["pmin"]) | (pulses > lim["pmax"])
    problems: list[BadValue] = []
    for i, j in np.argwhere(bad_a | bad_p)[:MAX_LISTED]:
        where = _where(model, int(i), int(j), rate_hz)
        if bad_a[i, j]:
            problems.append(
                BadValue(where, float(angles[i, j]), f"angle within [{lim['amin'][j]}, {lim['amax'][j]}] rad")
            )
        if bad_p[i, j]:
            problems.append(
                BadValue(
                    where,
                    int(pulses[i, j]),
                    f"pulse within [{lim['pmin'][j]}, {lim['pmax'][j]}] µs (angle {float(angles[i, j]):.6g} rad)",
                )
            )
    return int(np.count_nonzero(bad_a | bad_p)), problems


def _clip(model: FishModel, angles: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Clip angles then pulses to their limits; return angles, pulses, changed mask."""
    lim = _limit_arrays(model)
    clipped = np.clip(angles, lim["amin"], lim["amax"])
    changed = np.abs(clipped - angles) > ANGLE_TOL_RAD
    raw = angles_to_pulses(model, clipped)
    pulses = np.clip(raw, lim["pmin"], lim["pmax"])
    pulse_clipped = pulses != raw
    # Where the pulse was clipped, the angle stored is the one the pulse encodes.
    clipped = np.where(pulse_clipped, pulses_to_angles(model, pulses), clipped)
    return clipped, pulses, changed | pulse_clipped


def _check_rate(rate_hz: Any) -> float:
    try:
        rate = float(rate_hz)
    except (TypeError, ValueError):
        rate = math.nan
    if not (math.isfinite(rate) and rate > 0.0):
        raise ExportError("invalid table rate", [BadValue("rate_hz", rate_hz, "a finite sample rate > 0 Hz")])
    return rate


def build_table(
    model: FishModel,
    angles_rad: Any,
    rate_hz: float = 50.0,
    *,
    metadata: Mapping[str, Any] | None = None,
    clip: bool = False,
) -> SetpointTable:
    """Setpoint table for joint angles (rad, shape (N, J)) sampled at ``rate_hz`` (Hz).

    Refuses with :class:`ExportError` (joint, time in s, value and limit of
    every offending sample, at most :data:`MAX_LISTED` listed) any NaN/inf
    angle, any angle outside ``[angle_min_rad, angle_max_rad]`` and any pulse
    outside ``[min_us, max_us]``. With ``clip=True`` out-of-limit samples are
    clipped instead (angle limit first, then pulse limit) and the number of
    changed samples is recorded in ``metadata["clipped_samples"]`` (rows with
    at least one changed joint; see :func:`clipped_count`) and
    ``metadata["clipped_per_joint"]``. NaN/inf is refused even when clipping.

    ``metadata`` (JSON-able) is copied into the table; by convention
    ``{"wave": {"family": "lh-cubic", "parameters": {...}}}``. The model's
    name and sha256 and each joint's dead band are added under ``"model"``
    and ``"deadband_us"``.
    """
    rate = _check_rate(rate_hz)
    angles = _angles_2d(model, angles_rad)
    _refuse_non_finite(model, angles, rate)
    meta: dict[str, Any] = dict(metadata or {})
    meta["model"] = {"name": model.name, "sha256": model.sha256}
    meta["deadband_us"] = {j.name: j.calibration.deadband_us for j in model.joints}
    if clip:
        angles, pulses, changed = _clip(model, angles)
        meta["clipped_samples"] = int(np.count_nonzero(changed.any(axis=1)))
        meta["clipped_per_joint"] = {j.name: int(n) for j, n in zip(model.joints, changed.sum(axis=0), strict=True)}
    else:
        angles = angles.copy()
        pulses = angles_to_pulses(model, angles)
        count, problems = _limit_problems(model, angles, pulses, rate)
        if count:
            raise ExportError(
                f"{count} setpoint(s) outside the joint or servo limits; no table built (clip=True clips them)",
                problems,
            )
    pulses.setflags(write=False)
    angles.setflags(write=False)
    cals = [j.calibration for j in model.joints]
    return SetpointTable(
        joint_names=tuple(j.name for j in model.joints),
        rate_hz=rate,
        pulses_us=pulses,
        min_us=tuple(int(c.min_us) for c in cals),
        max_us=tuple(int(c.max_us) for c in cals),
        neutral_us=tuple(int(round(c.neutral_us)) for c in cals),
        angles_rad=angles,
        metadata=meta,
    )


def clipped_count(table: SetpointTable) -> int:
    """Samples (rows) that :func:`build_table` changed by clipping; 0 if none or not clipped."""
    return int(table.metadata.get("clipped_samples", 0))
