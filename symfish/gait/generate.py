"""Body wave → :class:`~symfish.gait.gait.Gait`: the one call the CLI and notebooks use.

``method="qp"`` (default) fits the chain per sample with joint-angle and
joint-speed limits (:class:`~symfish.gait.ik.QPIK`); velocities and
accelerations then come from a (periodic) cubic spline of the angles, or,
when a limit was active (the angles have corners), the corners are rounded
over ``IKOptions.corner_s`` by a window that keeps every limit
(:func:`~symfish.gait.gait.round_corners`: without it a full-speed reversal
within one sample gives an acceleration, and a torque, that grows with the
sample rate) and the derivatives are central differences, which respect the
sampled speed limit where a spline would overshoot it.
``method="closed-form"`` is the unconstrained recursive fit, evaluated through
the CasADi "joint_motion" Function, whose dq and ddq are exact (AD).
A model with pitch joints (``paper_fish_3d``) is fitted as its 3-D chain, to
planar and 3-D waves alike (:mod:`symfish.gait.spatial`, head on the axis).

A periodic wave (one with a frequency ``f`` that repeats after ``1/f``,
checked numerically) sampled over a whole number of periods gives a periodic
gait. With speed limits, when a limit was active or the step across the
period boundary exceeds the limit, the QP passes over the period again from
the end of the previous pass until the gait closes on itself
(:func:`~symfish.gait.settle.settle_period`: accelerated, bounded, with a
clear error when it cannot close), so the limit also holds across the boundary.
"""

from __future__ import annotations

import math
from collections.abc import Callable

import numpy as np

from symfish.gait.chain import planar_chain
from symfish.gait.dimension import spatial_fit_needed
from symfish.gait.fit import midline_residual
from symfish.gait.fit3d import fit_closed_form_3d
from symfish.gait.gait import (
    Gait,
    difference_derivatives,
    round_corners,
    sample_times,
    spline_derivatives,
)
from symfish.gait.ik import IKOptions, build_qp_ik
from symfish.gait.motion import build_joint_motion, evaluate_motion
from symfish.gait.options import METHODS
from symfish.gait.settle import settle_period
from symfish.infra.errors import BadValue, GaitError
from symfish.model.fish import FishModel
from symfish.waves import Wave

__all__ = ["solve_gait", "is_periodic", "METHODS"]


def is_periodic(wave: Wave, duration_s: float) -> bool:
    """True when ``wave`` has a frequency, ``duration_s`` spans whole periods and h repeats."""
    f = wave.frequency_hz
    if f is None:
        return False
    periods = duration_s * f
    if abs(periods - round(periods)) > 1e-9 or round(periods) < 1:
        return False
    x = np.linspace(0.0, wave.L, 7)[:, None]
    t = np.linspace(0.0, 1.0 / f, 11)[None, :]
    h0, h1 = wave.h(x, t), wave.h(x, t + 1.0 / f)
    return bool(np.max(np.abs(h1 - h0)) <= 1e-9 * max(1e-3, float(np.max(np.abs(h0)))))


def _duration(wave: Wave, periods: float, duration_s: float | None) -> float:
    if duration_s is not None:
        return float(duration_s)
    if wave.frequency_hz is None:
        raise GaitError(
            f"wave {wave.family!r} has no frequency: give duration_s",
            [BadValue("duration_s", None, "finite number > 0 (s)")],
        )
    if not (isinstance(periods, (int, float)) and math.isfinite(periods) and periods > 0):
        raise GaitError("invalid gait length", [BadValue("periods", periods, "finite number > 0")])
    return periods / wave.frequency_hz


def solve_gait(
    model: FishModel,
    wave: Wave,
    rate_hz: float = 1000.0,
    periods: float = 1.0,
    duration_s: float | None = None,
    method: str = "qp",
    options: IKOptions | None = None,
    progress: Callable[[str], None] | None = None,
) -> Gait:
    """Joint trajectories that put ``model``'s chain on ``wave``'s midline.

    ``rate_hz`` (Hz) sample rate; ``periods`` tail-beat periods (or
    ``duration_s``, s); ``method`` "qp" or "closed-form" (unconstrained: it
    ignores the joint limits, which :func:`~symfish.gait.check_servos` then
    reports); ``options`` the fit settings (head reference, limits, stations,
    backend); ``progress`` gets a plain line per pass of a long,
    speed-limited fit. GaitError for bad input or a fit that cannot close.
    """
    if method not in METHODS:
        raise GaitError("unknown gait method", [BadValue("method", method, f"one of {METHODS}")])
    if not isinstance(wave, Wave):
        raise GaitError(
            "solve_gait needs a symfish.waves.Wave", [BadValue("wave", type(wave).__name__, "a Wave from make_wave")]
        )
    opts = options or IKOptions()
    spatial = spatial_fit_needed(model, wave.family)  # a yaw/pitch chain, or None if planar
    chain = planar_chain(model) if spatial is None else spatial
    opts.check(chain.n_joints)
    duration = _duration(wave, periods, duration_s)
    t = sample_times(duration, rate_hz)
    periodic = is_periodic(wave, duration)
    if method == "closed-form":
        motion = build_joint_motion(model, wave, head=opts.head)
        q, dq, ddq = evaluate_motion(motion, t, wave.p)
        if spatial is not None:
            fit_closed_form_3d(spatial, wave, t)  # GaitError where a unit misses the midline
        active = np.zeros(q.shape, dtype=bool)
        stations = 0
    else:
        ik = build_qp_ik(model, wave, opts)
        if progress is not None:
            progress(f"fitting {t.size} samples with the joint limits")
        q, active = ik.solve(t)
        if periodic and opts.speed_limits:
            q, active = settle_period(ik, t, q, active, progress)
        if active.any():
            width = round(opts.corner_time(wave.frequency_hz) * t.size / duration)
            q = round_corners(q, min(width, t.size), periodic)
            dq, ddq = difference_derivatives(t, q, periodic)
        else:
            dq, ddq = spline_derivatives(t, q, duration, periodic)
            if opts.speed_limits and (np.abs(dq) > ik.max_speed).any():
                # samples just inside the limit, a spline just outside it: differences keep it
                dq, ddq = difference_derivatives(t, q, periodic)
        stations = opts.stations
    residual = midline_residual(chain, wave, t, q, stations, opts.head)
    if not (np.isfinite(q).all() and np.isfinite(dq).all() and np.isfinite(ddq).all() and np.isfinite(residual).all()):
        raise GaitError(
            "the gait has non-finite values", [BadValue("wave", wave.family, "a midline the chain can follow")]
        )
    return Gait(
        t,
        q,
        dq,
        ddq,
        chain.joint_names,
        t.size / duration,
        duration,
        periodic,
        method,
        residual,
        active,
        wave.family,
        dict(wave.params),
        opts.head,
    )
