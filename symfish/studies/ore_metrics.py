"""The numbers an operating-region cell reports, from its samples and its steady verdict.

:func:`cell_metrics` measures one swim (a :class:`~symfish.swim.simulate.SwimResult`) over the
steady rule's last window, or its last ``measure_s`` where the rule did not hold both windows;
:func:`swims_metrics` measures the swims a chunk retires in one round straight from the chunk's
sample array (:mod:`symfish.studies.ore_cells`), with the same bits: all at once where they share
their window and their sample times, else one at a time.
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np

from symfish.studies.ore_result import NO_BEATS, NOT_STEADY, STEADY
from symfish.swim import metrics as M
from symfish.swim.samples import result_from_samples
from symfish.swim.servo import ServoModel
from symfish.swim.simulate import SwimResult
from symfish.swim.steady import Steady, interp_at, window_speed, window_speeds
from symfish.swim.swimmer import SwimSystem

__all__ = ["COLUMNS", "SATURATION", "cell_metrics", "drive_saturated", "swims_metrics"]

#: the per-row numbers of a chunk: speed (m/s), mean positive servo power (W), tail excursion
#: (m), status code (ore_result), servo drive saturated in the measured beats (0/1), swum (s)
COLUMNS = ("speed", "power", "excursion", "status", "saturated", "swim_s")
#: a servo drive at this fraction of full (|u| = |τ/τ_stall + q̇/ω_noload|) counts as saturated
SATURATION = 1.0 - 1e-6


def drive_saturated(r: SwimResult, sel: np.ndarray, servo: ServoModel) -> bool:
    """True when some servo's drive ``|τ/τ_stall + q̇/ω_noload|`` reaches full (the DC-motor
    envelope of :class:`~symfish.swim.system.ServoModel`) at a selected sample."""
    nb = 3 if r.n_base == 3 else 6
    return bool(_drives_saturated(r.tau[sel][None], r.dq[sel, nb:][None], servo)[0])


def _drives_saturated(tau: np.ndarray, dq_joints: np.ndarray, servo: ServoModel) -> np.ndarray:
    """:func:`drive_saturated` per swim of (swims, samples, joints) torques (N m) and joint rates (rad/s)."""
    u = tau / np.asarray(servo.stall_torque_N_m) + dq_joints / np.asarray(servo.no_load_speed_rad_s)
    return np.abs(u).reshape(len(u), -1).max(axis=1, initial=0.0) >= SATURATION


def _status(v: Steady) -> int:
    return NO_BEATS if v.steady is None else (STEADY if v.steady else NOT_STEADY)


def cell_metrics(r: SwimResult, v: Steady, measure_s: float, servo: ServoModel) -> np.ndarray:
    """The :data:`COLUMNS` of one swim: over the rule's last window when it held both
    windows, else (too short, or f = 0) over the last ``measure_s``."""
    t0 = v.t_from_s if v.measured else float(r.t[-1]) - measure_s
    t1 = float(r.t[-1])
    sel = r.t >= t0 - 1e-9
    speed = v.speed_m_s if v.measured else window_speed(r.t, r.com, max(t0, r.t[0]), t1)
    if r.servo_work is not None:
        power = (r.servo_work[-1] - np.interp(t0, r.t, r.servo_work)) / (t1 - t0)
    else:
        power = float(np.mean(np.maximum(r.servo_power[sel], 0.0)))
    moved = np.hypot(*(r.xy[-1] - r.xy[sel][0])) > 0
    excursion = M.tail_excursion(r.tip[sel, :2], r.xy[sel]) if moved else 0.0
    return np.array([speed, power, excursion, _status(v), drive_saturated(r, sel, servo), t1])


def swims_metrics(
    system: SwimSystem, S: np.ndarray, vs: Sequence[Steady], measure_s: float, servo: ServoModel
) -> np.ndarray:
    """:func:`cell_metrics` of each swim of ``S`` (swims × samples × (outputs + work), as a
    chunk holds them) with its verdict in ``vs``: one row per swim, the same bits. Swims sampled
    at the same times whose verdicts are of one kind (each measured, or none) and share the
    window (as one frequency's swims retired in one round do) are measured on the arrays at once
    (the last column of ``S`` their positive servo work); others one at a time."""
    if not len(vs):
        return np.empty((0, len(COLUMNS)))
    t, s, nb = S[0, :, 0], system.output_slices, 3 if system.n_base == 3 else 6
    windows = {(v.measured, v.t_from_s if v.measured else float(t[-1]) - measure_s) for v in vs}
    t0, t1 = min(w[1] for w in windows), float(t[-1])
    sel = t >= t0 - 1e-9
    # one window, at least two samples in it, the same times, and a work column
    together = len(windows) == 1 and sel.sum() >= 2 and bool((S[:, :, 0] == t).all()) and S.shape[2] > s["delta"].stop
    if not together:
        return np.array(
            [
                cell_metrics(result_from_samples(system, y, check=False), v, measure_s, servo)
                for y, v in zip(S, vs, strict=True)
            ]
        )
    com = S[:, :, s["com"]]
    speed = np.array([v.speed_m_s for v in vs]) if vs[0].measured else window_speeds(t, com, max(t0, t[0]), t1)
    work = S[:, :, -1:]
    power = (work[:, -1, 0] - interp_at(t, work, t0)[:, 0]) / (t1 - t0)
    ref, tip = com[:, sel, :2], S[:, :, s["tip"]][:, sel, :2]
    d = ref[:, -1] - ref[:, 0]
    moved = np.hypot(d[:, 0], d[:, 1]) > 0
    excursion = np.zeros(len(S))
    excursion[moved] = M.tail_excursions(tip[moved], ref[moved])
    saturated = _drives_saturated(S[:, :, s["tau"]][:, sel], S[:, :, s["dq"]][:, sel, nb:], servo)
    status = [_status(v) for v in vs]
    return np.stack([speed, power, excursion, status, saturated, np.full(len(S), t1)], axis=1)
