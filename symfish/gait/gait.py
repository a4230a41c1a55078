"""The :class:`Gait`: joint trajectories over one or more periods, and their sampling.

A gait is sampled at ``N`` uniform times ``t_k = k Δt`` over ``duration_s``
with the end point excluded, so a periodic gait closes on itself
(``t_N = duration`` is sample 0 of the next period). ``N = round(duration ·
rate)``; ``rate_hz`` stores the rate actually used (``N / duration``), which
can differ from the requested one by less than one sample per duration.
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field

import numpy as np
from scipy.interpolate import CubicSpline
from scipy.ndimage import convolve1d

from symfish.infra.errors import BadValue, GaitError

__all__ = ["Gait", "sample_times", "gait_from_angles", "spline_derivatives", "difference_derivatives", "round_corners"]


@dataclass(frozen=True)
class Gait:
    """Joint trajectories of a chain following a body wave.

    ``t`` (N,) s; ``q`` (N, n) rad; ``dq`` (N, n) rad/s; ``ddq`` (N, n)
    rad/s²; ``residual_m`` (N,) RMS distance (m) of the chain's points (nose,
    joints, tail tip and any interior stations) to the midline at each
    sample; ``active`` (N, n) True where a joint-angle or joint-speed limit
    was active in the IK. ``periodic``: the wave repeats after ``duration_s``
    and q, dq, ddq are periodic. ``method``: "closed-form", "qp" or
    "samples" (built from given angles). ``head``: the head reference of the
    fit, "axis" or "chord" (:mod:`symfish.gait.chain`).
    """

    t: np.ndarray
    q: np.ndarray
    dq: np.ndarray
    ddq: np.ndarray
    joint_names: tuple[str, ...]
    rate_hz: float
    duration_s: float
    periodic: bool
    method: str
    residual_m: np.ndarray
    active: np.ndarray
    wave_family: str = ""
    wave_params: Mapping[str, float] = field(default_factory=dict)
    head: str = "axis"

    def __post_init__(self) -> None:
        for name in ("t", "q", "dq", "ddq", "residual_m", "active"):
            array = np.array(getattr(self, name))  # a private, read-only copy
            array.setflags(write=False)
            object.__setattr__(self, name, array)

    @property
    def n_joints(self) -> int:
        """Number of joints n."""
        return self.q.shape[1]

    @property
    def n_samples(self) -> int:
        """Number of samples N."""
        return self.t.shape[0]

    @property
    def max_residual_m(self) -> float:
        """Worst per-sample RMS distance to the midline (m)."""
        return float(self.residual_m.max()) if self.residual_m.size else 0.0

    @property
    def any_limit_active(self) -> bool:
        """True when the IK had to bend the gait away from the midline at a limit."""
        return bool(self.active.any())

    def joint_index(self, name: str) -> int:
        """Column of joint ``name``; GaitError for an unknown joint."""
        if name not in self.joint_names:
            raise GaitError(
                f"unknown joint {name!r}", [BadValue("joint", name, "one of " + ", ".join(self.joint_names))]
            )
        return self.joint_names.index(name)


def sample_times(duration_s: float, rate_hz: float) -> np.ndarray:
    """Uniform sample times over ``[0, duration)`` at (about) ``rate_hz``; see module doc."""
    problems = []
    if not (isinstance(rate_hz, (int, float)) and math.isfinite(rate_hz) and rate_hz > 0):
        problems.append(BadValue("rate_hz", rate_hz, "finite number > 0 (Hz)"))
    if not (isinstance(duration_s, (int, float)) and math.isfinite(duration_s) and duration_s > 0):
        problems.append(BadValue("duration_s", duration_s, "finite number > 0 (s)"))
    if problems:
        raise GaitError("invalid gait sampling", problems)
    n = max(4, int(round(duration_s * rate_hz)))
    if n > 10_000_000:
        raise GaitError("too many gait samples", [BadValue("duration_s * rate_hz", n, "at most 1e7 samples")])
    return np.arange(n) * (duration_s / n)


def spline_derivatives(
    t: np.ndarray, q: np.ndarray, duration_s: float, periodic: bool
) -> tuple[np.ndarray, np.ndarray]:
    """First and second time derivatives of sampled angles by a cubic spline.

    Periodic gaits use a periodic spline through the samples and sample 0
    repeated at ``t = duration``; others a not-a-knot spline.
    """
    if periodic:
        tt = np.append(t, duration_s)
        qq = np.vstack([q, q[:1]])
        spline = CubicSpline(tt, qq, axis=0, bc_type="periodic")
    else:
        spline = CubicSpline(t, q, axis=0)
    return spline(t, 1), spline(t, 2)


def difference_derivatives(t: np.ndarray, q: np.ndarray, periodic: bool) -> tuple[np.ndarray, np.ndarray]:
    """Central first and second differences (wrapping when ``periodic``, one-sided at the ends).

    Used where the angles have corners (a limit was active): a central
    difference is the mean of two neighbouring differences, so a speed limit
    ``|Δq| ≤ ω Δt`` imposed on the samples also bounds it, where a spline
    would overshoot.
    """
    dt = float(t[1] - t[0])
    if periodic:
        nxt, prv = np.roll(q, -1, axis=0), np.roll(q, 1, axis=0)
        return (nxt - prv) / (2 * dt), (nxt - 2 * q + prv) / dt**2
    dq = np.gradient(q, dt, axis=0)
    return dq, np.gradient(dq, dt, axis=0)


def round_corners(q: np.ndarray, width_samples: int, periodic: bool) -> np.ndarray:
    """``q`` (N, n) averaged over a Hann window of ``width_samples``: the corners of a limited fit rounded.

    A speed-limited fit reverses a joint at full speed within one sample, so
    its second difference grows as 1/Δt (a torque spike set by the sample
    rate, not by the motion). The window is a convex combination (weights
    ≥ 0, sum 1), so every bound of the samples survives exactly: angles stay
    within the range the samples span and ``|q_{k+1} − q_k|`` within the
    largest step of ``q`` (the speed limit); the second difference becomes
    ``≈ 4 ω_max / width`` at a full-speed reversal, independent of Δt. Wraps
    around when ``periodic`` (the fit then closes on itself within the speed
    limit), else holds the end values. A width below 3 samples returns ``q``.
    """
    if width_samples < 3:
        return np.array(q, dtype=float)
    odd = width_samples | 1  # centred on the sample
    w = np.hanning(odd + 2)[1:-1]  # the zero end points carry no weight
    return convolve1d(np.asarray(q, dtype=float), w / w.sum(), axis=0, mode="wrap" if periodic else "nearest")


def gait_from_angles(
    t: Sequence[float] | np.ndarray,
    q: np.ndarray,
    joint_names: Sequence[str],
    duration_s: float | None = None,
    periodic: bool = True,
) -> Gait:
    """A :class:`Gait` from sampled joint angles (rad) at uniform times ``t`` (s).

    Velocities and accelerations come from :func:`spline_derivatives`;
    ``duration_s`` defaults to ``N Δt``. The residual is not known (zeros).
    """
    ta = np.asarray(t, dtype=float)
    qa = np.asarray(q, dtype=float)
    if qa.ndim == 1:
        qa = qa[:, None]
    problems = []
    if ta.ndim != 1 or ta.size < 4 or qa.shape != (ta.size, len(joint_names)):
        problems.append(BadValue("q", qa.shape, f"shape (N, {len(joint_names)}) with N = len(t) >= 4"))
    elif not (np.isfinite(ta).all() and np.isfinite(qa).all()):
        problems.append(BadValue("t, q", "non-finite", "finite numbers"))
    elif np.any(np.diff(ta) <= 0) or np.ptp(np.diff(ta)) > 1e-9 * max(1.0, ta[-1]):
        problems.append(BadValue("t", "not uniform", "uniform, increasing sample times"))
    if problems:
        raise GaitError("invalid gait samples", problems)
    dt = ta[1] - ta[0]
    duration = float(duration_s) if duration_s is not None else ta.size * dt
    dq, ddq = spline_derivatives(ta, qa, duration, periodic)
    return Gait(
        ta,
        qa,
        dq,
        ddq,
        tuple(joint_names),
        1.0 / dt,
        duration,
        periodic,
        "samples",
        np.zeros(ta.size),
        np.zeros(qa.shape, dtype=bool),
    )
