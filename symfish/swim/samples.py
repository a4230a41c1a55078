"""A swim's samples: how many a swim may keep, checked as they come, unpacked into a result.

A swim that goes non-finite or faster than ``max_speed`` raises
:class:`~symfish.infra.errors.SimulationError` naming the model, family, time and
state (no NaN is ever returned). On a 6-DOF base a sample with pitch
``|θ| > PITCH_LIMIT_RAD`` (85°) raises too: the Z-Y-X Euler angles are
singular at ±90° (yaw and roll become one axis, their rates unbounded), so
the swim stops, naming time and state, before the integrator meets it. A swim
keeps at most ``MAX_SAMPLES`` samples — a longer one is refused up front
(:func:`sample_count`).
"""

from __future__ import annotations

import math

import numpy as np

from symfish.infra.errors import BadValue, SimulationError
from symfish.swim.result import SwimResult
from symfish.swim.swimmer import SwimSystem

__all__ = [
    "MAX_SAMPLES",
    "PITCH_LIMIT_RAD",
    "check_samples",
    "failing",
    "result_from_outputs",
    "result_from_samples",
    "sample_count",
]

#: The most samples one swim keeps (≈ 70 MB for a 6-joint fish); longer swims are refused.
MAX_SAMPLES = 200_000
#: A 6-DOF swim whose pitch exceeds this (rad, 85°) is stopped: Z-Y-X Euler angles are singular at 90°.
PITCH_LIMIT_RAD = math.radians(85.0)


def _base_speeds(system: SwimSystem, Y: np.ndarray) -> np.ndarray:
    """The base's translational speeds of each sample of Y (planar: ẋ, ẏ; 6-DOF: ẋ, ẏ, ż)."""
    nb = system.n_base
    return Y[..., system.output_slices["dq"]][..., : nb - 1 if nb == 3 else 3]


def _pitch(system: SwimSystem, Y: np.ndarray) -> np.ndarray:
    """The 6-DOF base's pitch θ (rad) of each sample of Y."""
    return Y[..., system.output_slices["q"].start + 4]


def _flags(system: SwimSystem, Y: np.ndarray, max_speed: float) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Per sample (the last axis of Y holds a sample's outputs): non-finite, too fast, too steep."""
    bad = ~np.isfinite(Y).all(axis=-1)
    with np.errstate(invalid="ignore"):
        fast = np.abs(_base_speeds(system, Y)).max(axis=-1) > max_speed
        steep = np.abs(_pitch(system, Y)) > PITCH_LIMIT_RAD if system.n_base == 6 else np.zeros(Y.shape[:-1], bool)
    return bad, fast, steep


def failing(system: SwimSystem, Y: np.ndarray, max_speed: float = 50.0) -> np.ndarray:
    """Per swim of Y (swims × samples × outputs): True where :func:`check_samples` would raise."""
    if _clean(system, Y, max_speed):  # the usual case, by whole-array reductions
        return np.zeros(Y.shape[0], dtype=bool)
    bad, fast, steep = _flags(system, Y, max_speed)
    return (bad | fast | steep).any(axis=-1)


def _clean(system: SwimSystem, Y: np.ndarray, max_speed: float) -> bool:
    """No sample of Y is flagged by :func:`_flags` (whole-array reductions: a quarter of its time)."""
    if not np.isfinite(Y).all():
        return False
    v = _base_speeds(system, Y)
    if v.size and max(v.max(), -v.min()) > max_speed:
        return False
    return system.n_base != 6 or not Y.size or np.abs(_pitch(system, Y)).max() <= PITCH_LIMIT_RAD


def check_samples(system: SwimSystem, Y: np.ndarray, max_speed: float) -> None:
    """Raise SimulationError at the first non-finite, too fast or (6-DOF) near-vertical sample of Y."""
    if _clean(system, Y, max_speed):
        return
    s, nb = system.output_slices, system.n_base
    bad, fast, steep = _flags(system, Y, max_speed)  # some sample is flagged (_clean said so)
    i = int(np.argmax(bad | fast | steep))
    last = Y[i] if not bad[i] else (Y[i - 1] if i > 0 else Y[i])
    fam = f", {system.family}" if system.family else ""
    state = (
        f"state at t = {last[0]:.4g} s: q = {np.array2string(last[s['q']], precision=4)}, "
        f"dq = {np.array2string(last[s['dq']], precision=4)}"
    )
    if steep[i] and not bad[i]:
        raise SimulationError(
            f"the swim of {system.model_name} ({system.mode} mode{fam}) pitched to "
            f"{math.degrees(_pitch(system, Y[i])):.1f}° at t = {Y[i, 0]:.4g} s, beyond "
            f"±{math.degrees(PITCH_LIMIT_RAD):.0f}°: the Z-Y-X Euler angles of the 6-DOF base are "
            f"singular at ±90°; {state}",
            [BadValue("theta_rad", float(_pitch(system, Y[i])), f"|θ| ≤ {PITCH_LIMIT_RAD:.4f} rad")],
        )
    raise SimulationError(
        f"the swim of {system.model_name} ({system.mode} mode{fam}) diverged at "
        f"t = {Y[i, 0]:.4g} s ("
        + ("non-finite state" if bad[i] else f"base speed above {max_speed} m/s")
        + f"); {state}; try a smaller dt bound or check the gait and the model"
        + (
            "; the pitch was near ±90°, where the Euler angles are singular"
            if nb == 6 and abs(_pitch(system, last)) > math.radians(60.0)
            else ""
        ),
        [BadValue("t_s", float(Y[i, 0]), "a finite swim")],
    )


def result_from_outputs(
    system: SwimSystem, y: np.ndarray, y0: np.ndarray, max_speed: float = 50.0, meta: dict | None = None
) -> SwimResult:
    """Unpack a (n_y [+1 work row] × N) output block (plus the initial sample y0) into a SwimResult."""
    y = np.asarray(y)
    y0 = np.asarray(y0, dtype=float).ravel()
    if y.shape[0] == y0.size + 1:
        y0 = np.r_[y0, 0.0]
    return result_from_samples(system, np.hstack([y0.reshape(-1, 1), y]).T, max_speed, meta)


def result_from_samples(
    system: SwimSystem, Y: np.ndarray, max_speed: float = 50.0, meta: dict | None = None, check: bool = True
) -> SwimResult:
    """A SwimResult of samples ``Y`` (N × n_y [+1 work column], the first at the swim's start);
    ``check=False`` where :func:`failing` has already passed them (the same test)."""
    if check:
        check_samples(system, Y, max_speed)
    s = system.output_slices
    col = lambda k: Y[:, s[k]]  # noqa: E731
    one = lambda k: Y[:, s[k]][:, 0]  # noqa: E731
    work = Y[:, -1] if Y.shape[1] > s["delta"].stop else None
    return SwimResult(
        t=Y[:, 0],
        q=col("q"),
        dq=col("dq"),
        tau=col("tau"),
        Q=col("Q"),
        servo_power=one("servo_power"),
        water_power=one("water_power"),
        com=col("com"),
        tip=col("tip"),
        delta=one("delta"),
        n_base=system.n_base,
        meta={"mode": system.mode, "model": system.model_name, "family": system.family, **(meta or {})},
        servo_work=work,
    )


def sample_count(duration_s: float, output_dt_s: float) -> int:
    """Samples of a swim; SimulationError for a bad duration or more than ``MAX_SAMPLES``."""
    if not (math.isfinite(duration_s) and duration_s > 0):
        raise SimulationError(
            "a swim needs a positive, finite duration", [BadValue("duration_s", duration_s, "> 0 (s)")]
        )
    n = max(1, math.ceil(duration_s / output_dt_s - 1e-9))
    if n > MAX_SAMPLES:
        raise SimulationError(
            f"a swim of {duration_s:g} s sampled every {output_dt_s:g} s has {n} samples; "
            f"symfish keeps at most {MAX_SAMPLES}",
            [BadValue("duration_s", duration_s, f"≤ {MAX_SAMPLES * output_dt_s:g} s at this sampling")],
        )
    return n
