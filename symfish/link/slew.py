"""Slew limits: the largest change of a joint's pulse per servo frame (µs).

A servo cannot follow a setpoint that moves faster than its no-load speed.
The limit of joint j at a table rate f is ``floor(ω · g / f)`` µs per frame,
with ω the servo's no-load speed (rad/s, ``Servo.no_load_speed_rad_s``) and g
the calibration gain (µs/rad, ``Calibration.us_per_rad``). The upload carries
it to the board (protocol v3), which refuses a table whose consecutive samples
(and the step from the last sample back to the first) exceed it and moves
every pulse (START, SET, STOP, failsafe) by at most that much per frame; the
host refuses such a table before sending anything.
"""

from __future__ import annotations

import math

import numpy as np

from symfish.export.table import SetpointTable
from symfish.infra.errors import BadValue, ExportError
from symfish.model.fish import FishModel

__all__ = ["DEFAULT_SERVO_US_PER_S", "model_max_step_us", "default_max_step_us", "table_steps_us", "check_slew"]

DEFAULT_SERVO_US_PER_S = 3000.0
"""Pulse speed (µs/s) assumed when no model is known: the HS-5646WP of the bundled
models at 6 V (0.20 s/60° = 5.24 rad/s at 572.96 µs/rad, i.e. ~10 µs per degree)."""


def _steps(speeds_us_s: list[float], rate_hz: float) -> tuple[int, ...]:
    return tuple(max(1, min(0xFFFF, math.floor(s / float(rate_hz)))) for s in speeds_us_s)


def model_max_step_us(model: FishModel, rate_hz: float) -> tuple[int, ...]:
    """Per-joint slew limit (µs per frame at ``rate_hz`` Hz) from the model's servos."""
    return _steps([j.servo.no_load_speed_rad_s * j.calibration.us_per_rad for j in model.joints], rate_hz)


def default_max_step_us(joints: int, rate_hz: float) -> tuple[int, ...]:
    """Per-joint slew limit (µs per frame) at :data:`DEFAULT_SERVO_US_PER_S`."""
    return _steps([DEFAULT_SERVO_US_PER_S] * joints, rate_hz)


def table_steps_us(table: SetpointTable) -> np.ndarray:
    """Largest |change| of each joint's pulse from one sample to the next, cyclically (µs)."""
    p = np.asarray(table.pulses_us, dtype=np.int64)
    return np.abs(np.roll(p, -1, axis=0) - p).max(axis=0)


def check_slew(table: SetpointTable, max_step_us: tuple[int, ...], consequence: str) -> None:
    """Refuse a table with a step above ``max_step_us`` (naming joint, sample, step and limit)."""
    if len(max_step_us) != table.joints:
        raise ExportError(f"slew limits for {len(max_step_us)} joints, the table has {table.joints}; {consequence}")
    p = np.asarray(table.pulses_us, dtype=np.int64)
    step = np.abs(np.roll(p, -1, axis=0) - p)
    problems = []
    for j, name in enumerate(table.joint_names):
        limit = int(max_step_us[j])
        if not 1 <= limit <= 0xFFFF:
            problems.append(BadValue(f"joint {name} slew limit", limit, "1..65535 µs per frame"))
            continue
        bad = np.nonzero(step[:, j] > limit)[0]
        if bad.size:
            i = int(bad[0])
            problems.append(
                BadValue(
                    f"joint {name}, sample {i} -> {(i + 1) % table.length} ({bad.size} steps in all)",
                    int(step[i, j]),
                    f"at most {limit} µs per frame (the servo's speed limit at {float(table.rate_hz):g} Hz)",
                )
            )
    if problems:
        raise ExportError(f"the table moves faster than the servos can follow; {consequence}", problems)
