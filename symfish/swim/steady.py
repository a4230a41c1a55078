"""When a swim is steady: the one rule ``swim``, ``sweep``, the region map, ``p2p`` and the demo use.

A swim of tail-beat frequency f (beat T = 1/f) is compared over two windows
of ``n = max(MIN_BEATS, ⌈WINDOW_S · f⌉)`` whole beats that end at its last
sample: the last window B = [t_end − nT, t_end] and the one before it,
A = [t_end − 2nT, t_end − nT]. Each window's speed is the centre of mass's
net displacement over it divided by its length (m/s; 3-D on a 6-DOF base,
positions at the window ends interpolated linearly between samples).
The swim is **steady** when

* the speed changes by at most :data:`SPEED_TOL` (0.5 %) from A to B,
  ``|U_B − U_A| ≤ SPEED_TOL · max(U_B, SPEED_FLOOR_M_S)``, and
* on a 6-DOF base, the window-mean pitch and roll change by at most
  :data:`ATTITUDE_TOL_RAD` (0.5°) from A to B.

Its metrics are taken over window B: whole beats of the steady part. A swim
shorter than the two windows is not (yet) steady. The rule does not apply at
f = 0 (no beats: no motion to average, no steady speed); :func:`steady_state`
then returns ``steady=None`` with that reason. With the fish's speed settling
as ``1 − e^(−t/τ)``, a change ΔU between the windows leaves the B speed
``ΔU / (e^(nT/τ) − 1)`` below its limit: for the bundled fish and the user fish
of ``tests/data`` (τ ≲ 4 s) well under the 2 % the floors ask
(``benchmarks/bench_steady.py`` measures it).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

__all__ = [
    "Steady",
    "steady_state",
    "steady_states",
    "window_beats",
    "window_speed",
    "window_speeds",
    "interp_at",
    "SPEED_TOL",
    "SPEED_FLOOR_M_S",
    "ATTITUDE_TOL_RAD",
    "WINDOW_S",
    "MIN_BEATS",
]

#: largest relative change of the window speed between the last two windows of a steady swim
SPEED_TOL = 0.005
#: speeds below this (m/s) count as this in the relative change (a fish that barely moves)
SPEED_FLOOR_M_S = 1e-4
#: largest change of the window-mean pitch and roll (rad, 0.5°) of a steady 6-DOF swim
ATTITUDE_TOL_RAD = math.radians(0.5)
#: each window spans at least this long (s) ...
WINDOW_S = 2.0
#: ... and at least this many whole beats
MIN_BEATS = 3


@dataclass(frozen=True)
class Steady:
    """The rule's verdict on one swim.

    ``steady``: True, False, or None where the rule does not apply (f = 0);
    ``reason`` says why in words. ``t_from_s``/``t_to_s`` bound the measured
    window B (s; whole beats), ``beats`` its beats, ``speed_m_s`` its speed,
    ``previous_speed_m_s`` window A's, ``change`` the relative speed change,
    ``attitude_change_rad`` the largest change of mean pitch/roll (0 when planar).
    """

    steady: bool | None
    reason: str
    t_from_s: float = math.nan
    t_to_s: float = math.nan
    beats: int = 0
    speed_m_s: float = math.nan
    previous_speed_m_s: float = math.nan
    change: float = math.nan
    attitude_change_rad: float = 0.0

    @property
    def measured(self) -> bool:
        """True when the swim held both windows (the numbers are defined)."""
        return self.beats > 0


def window_beats(f_hz: float) -> int:
    """Whole beats per window at frequency ``f_hz`` (Hz > 0)."""
    return max(MIN_BEATS, math.ceil(WINDOW_S * f_hz - 1e-9))


def _at(t: np.ndarray, values: np.ndarray, when: float) -> np.ndarray:
    return np.array([np.interp(when, t, values[:, k]) for k in range(values.shape[1])])


def window_speed(t: np.ndarray, com: np.ndarray, t0: float, t1: float) -> float:
    """Net COM displacement over [t0, t1] divided by t1 − t0 (m/s; ends interpolated)."""
    return float(np.linalg.norm(_at(t, com, t1) - _at(t, com, t0)) / (t1 - t0))


def interp_at(t: np.ndarray, values: np.ndarray, when: float) -> np.ndarray:
    """``np.interp(when, t, v)`` for every series ``v`` along the second-last axis of ``values``
    (… × N × d), with numpy's arithmetic (the same bits)."""
    j = int(np.searchsorted(t, when, side="right")) - 1
    if j < 0:
        return values[..., 0, :]
    if j >= len(t) - 1 or t[j] == when:
        return values[..., j, :]
    lo, hi = values[..., j, :], values[..., j + 1, :]
    slope = (hi - lo) / (t[j + 1] - t[j])
    out = slope * (when - t[j]) + lo
    nan = np.isnan(out)
    if nan.any():  # numpy's fallbacks for an infinite slope
        alt = slope * (when - t[j + 1]) + hi
        out = np.where(nan, np.where(np.isnan(alt) & (lo == hi), lo, alt), out)
    return out


def window_speeds(t: np.ndarray, com: np.ndarray, t0: float, t1: float) -> np.ndarray:
    """:func:`window_speed` of each swim of ``com`` (swims × N × 2 or 3, m) sampled at the
    shared times ``t`` (s): m/s, one per swim, equal to the one-swim value."""
    d = interp_at(t, com, t1) - interp_at(t, com, t0)
    # each row's dot product with itself, as np.linalg.norm takes it (numpy's dot per row: the same bits)
    return np.sqrt((d[:, None, :] @ d[:, :, None])[:, 0, 0]) / (t1 - t0)


def _window_mean(t: np.ndarray, a: np.ndarray, t0: float, t1: float) -> np.ndarray:
    """Time mean of the columns of ``a`` over [t0, t1] (trapezoids, ends interpolated)."""
    inside = (t > t0) & (t < t1)
    tt = np.r_[t0, t[inside], t1]
    aa = np.vstack([_at(t, a, t0), a[inside], _at(t, a, t1)])
    return np.trapezoid(aa, tt, axis=0) / (t1 - t0)


def steady_state(t: np.ndarray, com: np.ndarray, f_hz: float, attitude: np.ndarray | None = None) -> Steady:
    """The rule (module docstring) on samples ``t`` (s), COM ``com`` (N×2 or N×3, m) of a wave
    of ``f_hz`` (Hz); ``attitude`` (N×2: pitch, roll, rad) on a 6-DOF base."""
    t, com = np.asarray(t, dtype=float), np.asarray(com, dtype=float)
    if not f_hz > 0:
        return Steady(None, "no beats: at f = 0 the wave does not move, so there is no steady speed")
    n = window_beats(f_hz)
    span = n / f_hz
    t_end = float(t[-1])
    if t_end - 2 * span < float(t[0]) - 1e-9:
        return Steady(
            False,
            f"the {t_end - t[0]:.3g} s swim is shorter than the two windows of "
            f"{n} beats ({2 * span:.3g} s) the rule compares",
        )
    a0, b0 = t_end - 2 * span, t_end - span
    ub, ua = window_speed(t, com, b0, t_end), window_speed(t, com, a0, b0)
    att = 0.0
    if attitude is not None:
        diff = _window_mean(t, np.asarray(attitude, float), b0, t_end) - _window_mean(
            t, np.asarray(attitude, float), a0, b0
        )
        att = float(np.abs(diff).max())
    return _verdict(n, b0, t_end, ub, ua, att, attitude is not None)


def _verdict(n: int, b0: float, t_end: float, ub: float, ua: float, att: float, has_att: bool) -> Steady:
    change = abs(ub - ua) / max(ub, SPEED_FLOOR_M_S)
    ok = bool(change <= SPEED_TOL and att <= ATTITUDE_TOL_RAD)
    words = (
        f"speed {ua:.4g} → {ub:.4g} m/s ({100 * change:.2g} % change, tolerance "
        f"{100 * SPEED_TOL:g} %) between the last two windows of {n} beats"
    )
    if has_att:
        words += (
            f"; mean pitch/roll changed by {math.degrees(att):.2g}° (tolerance {math.degrees(ATTITUDE_TOL_RAD):g}°)"
        )
    return Steady(ok, words, b0, t_end, n, ub, ua, float(change), att)


def steady_states(t: np.ndarray, com: np.ndarray, f_hz: float) -> list[Steady]:
    """:func:`steady_state` of each planar swim of ``com`` (swims × N × 2 or 3, m) sampled at the
    shared times ``t`` (s), all of ``f_hz`` (Hz): the same verdicts, one per swim."""
    t, com = np.asarray(t, dtype=float), np.asarray(com, dtype=float)
    if not f_hz > 0 or float(t[-1]) - 2 * window_beats(f_hz) / f_hz < float(t[0]) - 1e-9:
        return [steady_state(t, c, f_hz) for c in com]
    n = window_beats(f_hz)
    span = n / f_hz
    t_end = float(t[-1])
    a0, b0 = t_end - 2 * span, t_end - span
    ub, ua = window_speeds(t, com, b0, t_end), window_speeds(t, com, a0, b0)
    return [_verdict(n, b0, t_end, float(u), float(a), 0.0, False) for u, a in zip(ub, ua, strict=True)]
