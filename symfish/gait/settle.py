"""A speed-limited periodic gait: the period that closes on itself.

A speed limit makes each sample depend on the one before, so a periodic gait
is the fixed point of one pass over the period as a function of the angles
``s`` one sample before ``t = 0``: ``G(s)`` = the last sample of the pass
started from ``s``. Plain repetition (``s ← G(s)``) converges linearly, and
slowly when a joint rides its limit for most of the period (a 4-joint fish at
c3 = 0.8, f = 2 Hz: 0.73 per pass, about 60 passes). :func:`settle_period`
solves ``G(s) = s`` by Anderson acceleration (each pass one evaluation of G,
plain steps as the fallback), stops when the period closes to the fit's own
accuracy (``IKOptions.tol_rad``; the speed limit then holds across the
boundary to that accuracy too), and gives up early, with the joint, the speed the wave
asks of it and the servo's, when the gap stops shrinking.
"""

from __future__ import annotations

from collections.abc import Callable
from typing import Any, Protocol

import numpy as np

from symfish.gait.fit import fit_closed_form
from symfish.infra.errors import BadValue, GaitError

__all__ = ["settle_period", "MAX_PASSES", "STALL_PASSES"]

MAX_PASSES = 40  #: at most this many passes over the period
STALL_PASSES = 4  #: give up when the gap has not reached a new low for this many passes
MEMORY = 4  #: Anderson memory (previous passes used in the extrapolation)

Progress = Callable[[str], None]


class SpeedLimitedIK(Protocol):
    """What settling needs of an IK (:class:`symfish.gait.ik.QPIK` is one): its chain, wave and
    options, the joints' speed limits (rad/s) and angle range (rad), and one pass over the samples."""

    chain: Any
    wave: Any
    options: Any
    max_speed: np.ndarray
    lo: np.ndarray
    hi: np.ndarray

    def solve(
        self, t: np.ndarray, start: np.ndarray | None = ..., q_prev: np.ndarray | None = ..., reference: Any = ...
    ) -> tuple[np.ndarray, np.ndarray]: ...


def _anderson(s_hist: list[np.ndarray], g_hist: list[np.ndarray]) -> np.ndarray:
    """The next boundary state from the last passes (type-II Anderson; a plain step with one)."""
    g = g_hist[-1]
    if len(s_hist) < 2:
        return g
    F = np.array([gi - si for si, gi in zip(s_hist, g_hist, strict=True)])
    dF, dG = np.diff(F, axis=0).T, np.diff(np.array(g_hist), axis=0).T
    gamma = np.linalg.lstsq(dF, F[-1], rcond=None)[0]
    return g - dG @ gamma


def _needed_speed(ik: SpeedLimitedIK, t: np.ndarray) -> np.ndarray:
    """Peak joint speed (rad/s) of the unconstrained fit: what the wave asks of each joint."""
    q = fit_closed_form(ik.chain, ik.wave, t, ik.options.head)
    dt = float(t[1] - t[0])
    return np.abs(np.diff(np.vstack([q, q[:1]]), axis=0)).max(axis=0) / dt


def _stalled(ik: SpeedLimitedIK, t: np.ndarray, passes: int, gap: np.ndarray) -> GaitError:
    j = int(np.argmax(gap))
    name, limit = ik.chain.joint_names[j], ik.max_speed[j]
    head = (
        f"the speed-limited gait does not settle into a period: after {passes} passes it "
        f"still fails to close by {gap[j]:.2g} rad at {name}"
    )
    try:
        need = _needed_speed(ik, t)[j]
    except GaitError:  # the unconstrained fit cannot follow the midline everywhere either
        return GaitError(
            head,
            [BadValue("wave", "a midline the chain cannot reach", "a wave the chain and its servos can nearly follow")],
        )
    return GaitError(
        f"{head}, which the wave drives at up to {need:.3g} rad/s against the servo's {limit:.3g} rad/s",
        [
            BadValue(
                "wave",
                f"{need / limit:.2g}× the speed limit at {name}",
                "a wave the servos can nearly follow: lower the frequency or amplitude, or raise the sample rate",
            )
        ],
    )


def _passes_needed(gaps: list[float], tol: float) -> float:
    """Passes still needed at the last two gaps' linear rate (inf when not shrinking)."""
    rate = gaps[-1] / gaps[-2]
    if rate >= 1.0 or gaps[-1] <= 0:
        return np.inf
    return float(np.log(tol / gaps[-1]) / np.log(rate))


def _close(q: np.ndarray, step: np.ndarray) -> np.ndarray:
    """``q`` (N, n) with the speed limit ``|Δq| ≤ step`` (rad) made exact across the period boundary.

    The period closes to the fit's accuracy, so the step from the last sample
    to sample 0 may exceed the limit by that much. Each joint's last sample is
    clamped into the range sample 0 allows, and, where that breaks the step
    before it (a joint at full speed across the boundary), the clamp runs
    backwards until a step has room: every sample moves by at most the
    closing gap, towards its neighbour, so the angle limits hold too.
    """
    out = np.array(q)
    for j in range(out.shape[1]):
        w, x = step[j], out[:, j]
        x[-1] = np.clip(x[-1], x[0] - w, x[0] + w)
        for k in range(len(x) - 2, 0, -1):
            if abs(x[k + 1] - x[k]) <= w:
                break
            x[k] = np.clip(x[k], x[k + 1] - w, x[k + 1] + w)
    return out


def settle_period(
    ik: SpeedLimitedIK, t: np.ndarray, q: np.ndarray, active: np.ndarray, progress: Progress | None = None
) -> tuple[np.ndarray, np.ndarray]:
    """The periodic speed-limited fit from a first pass ``q`` (N, n) rad; GaitError if it won't close.

    Plain passes until the gap shrinks at a steady rate (the active sets have
    stopped changing and G is affine), then Anderson steps; a step that widens
    the gap falls back to plain passes from the best state. ``progress`` gets
    one plain line per pass. The work is bounded: at most :data:`MAX_PASSES`
    passes, and it stops as soon as the gap grows for :data:`STALL_PASSES`
    passes or shrinks too slowly to close within the budget.
    """
    step = ik.max_speed * (t[1] - t[0]) + 1e-9
    if not active.any() and np.all(np.abs(q[0] - q[-1]) <= step):
        return q, active
    s_hist: list[np.ndarray] = []
    g_hist: list[np.ndarray] = []
    gaps: list[float] = []
    s = q[-1].copy()
    best = (np.inf, s)
    for k in range(1, MAX_PASSES + 1):
        previous = q
        q, active = ik.solve(t, start=q[0], q_prev=s, reference=previous)
        gap = np.abs(q[-1] - s)
        gaps.append(float(gap.max()))
        if progress is not None:
            progress(f"speed-limited gait, pass {k}: the period closes within {gaps[-1]:.1e} rad")
        if gaps[-1] <= ik.options.tol_rad:
            return _close(q, step - 1e-9), active
        if gaps[-1] < best[0]:
            best = (gaps[-1], q[-1].copy())
        elif k - int(np.argmin(gaps)) > STALL_PASSES:
            raise _stalled(ik, t, k, gap)
        if k >= 3 and not s_hist and k + _passes_needed(gaps, ik.options.tol_rad) > 3 * MAX_PASSES:
            raise _stalled(ik, t, k, gap)  # even an accelerated close is out of reach
        steady = k >= 3 and abs(gaps[-1] / gaps[-2] - gaps[-2] / gaps[-3]) < 0.05
        if s_hist and gaps[-1] > gaps[-2]:  # the extrapolation overshot: plain passes again
            s_hist, g_hist = [], []
            s = best[1]
            continue
        if steady or s_hist:
            s_hist, g_hist = [*s_hist[-MEMORY:], s], [*g_hist[-MEMORY:], q[-1].copy()]
            s = np.clip(_anderson(s_hist, g_hist), ik.lo, ik.hi)
        else:
            s = q[-1].copy()
    raise _stalled(ik, t, MAX_PASSES, gap)
