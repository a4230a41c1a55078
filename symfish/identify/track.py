"""The simulated head seen like the measured one, and the fit residual with its exact Jacobian.

A replay (:mod:`symfish.identify.replay`) gives per frame the base pose
``(X, Y, ψ)`` of frame 0 (joint 1) and its sensitivity to the coefficients.
The simulated head markers are on the head axis at the nose and
``head_distance_m`` behind it, so their midpoint is ``O + a e(ψ)``, ``a =
ℓ_head − d/2``. The residual of one recording, per frame k:

* ``s_sim(k) − s_meas(k)`` (m): distance travelled along the head axis, the
  protocol of :func:`symfish.markers.summary.track_speed` (increments
  ``Δm · e(ψ̄)``, ψ̄ the mean yaw of the two frames);
* ``w_ψ · (ψ_sim − ψ_meas)`` with both linear trends removed (``w_ψ`` m/rad,
  default 0.05: 1° counts as 0.9 mm): the head's yaw recoil. The measured
  heading drift is left out: the replayed gait is symmetric (the markers'
  mean offsets are removed), so no coefficient can produce it;
* one entry ``w_U · (U_sim − U_meas)``: the cruising speed, the slope of
  the along-axis distance over time (:func:`symfish.markers.summary.track_speed`,
  so it is the number :func:`predicted_speed` reports), weighted
  ``w_U = SPEED_WEIGHT · T √(N/3)`` (s; T the recording's duration, N its
  frames): with ``SPEED_WEIGHT = 1`` a speed error counts once more as much
  as the linear trend it leaves in the N distance residuals, so the fit
  matches the head track within a beat *and* the speed it is judged by.

The residual's Jacobian ``∂r/∂c = (∂r/∂pose) · (∂pose/∂c)`` is exact: the
pose sensitivities come from the replay's AD, the rest by the chain rule
written out here (the increments, the mean yaw, the linear detrend).
"""

from __future__ import annotations

import os
from collections.abc import Callable, Sequence
from concurrent.futures import ThreadPoolExecutor
from dataclasses import dataclass
from typing import TypeVar

import numpy as np

from symfish.identify.cases import N_START, Replay, ReplayCase
from symfish.infra.background import usable_cores
from symfish.infra.errors import SimulationError
from symfish.markers.summary import HeadTrack, track_speed

__all__ = [
    "CaseRun",
    "run_case",
    "side_by_side",
    "close_pools",
    "residual",
    "simulated_track",
    "measured_along",
    "predicted_speed",
    "YAW_WEIGHT_M",
    "SPEED_WEIGHT",
]

YAW_WEIGHT_M = 0.05
SPEED_WEIGHT = 1.0  #: the speed residual's weight, in units of T √(N/3) (module docstring)


@dataclass(frozen=True)
class CaseRun:
    """A replayed recording: poses (N×3), their sensitivities (N×3×(4+3)), residual r and ∂r/∂(c, v₀)."""

    poses: np.ndarray
    sensitivity: np.ndarray
    r: np.ndarray
    J: np.ndarray


def run_case(
    replay: Replay, case: ReplayCase, c: np.ndarray, with_jacobian: bool = True, v0: np.ndarray | None = None
) -> CaseRun:
    """Replay ``case`` with coefficients ``c`` (and start velocities ``v0``, default the case's).

    ``J`` has one column per coefficient, then one per start velocity (Ẋ, Ẏ, ψ̇).
    """
    p = replay.layout.params(case.gait.params(replay.order), c)
    nc = replay.n_coefficients + N_START
    x = case.x0.copy()
    if v0 is not None:
        x[4:7] = v0
    S = np.zeros((x.size, nc))
    S[4:7, replay.n_coefficients :] = np.eye(N_START)
    n = case.recording.n_frames
    poses, sens = np.empty((n, 3)), np.empty((n, 3, nc))
    poses[0], sens[0] = x[1:4], S[1:4]
    # frames 1 … n−1 in one call, through a buffer: CasADi reads x, S, p and writes every state and
    # sensitivity into these arrays (column-major: X as (n−1)×n_x, S as (n−1)×nc×n_x), no DM round trip
    Xs, Ss = np.empty((n - 1, x.size)), np.empty((n - 1, nc, x.size))
    rollout = replay.rollout(n)
    with replay.lock:
        buf, call = rollout.buffer()
    # the buffer keeps pointers, not references: every array it reads must outlive call() (a temporary
    # freed after set_arg was reused by another thread's allocation: the threaded fits' wrong sensitivities)
    args = (x, S.ravel(order="F"), np.ascontiguousarray(p, dtype=float))
    for i, a in enumerate(args):
        buf.set_arg(i, memoryview(a))
    for i, a in enumerate((Xs, Ss)):
        buf.set_res(i, memoryview(a))
    call()
    del args
    poses[1:], sens[1:] = Xs[:, 1:4], Ss[:, :, 1:4].transpose(0, 2, 1)
    if not (np.isfinite(poses).all() and np.isfinite(sens).all()):
        raise SimulationError(f"{case.recording.file}: the replay diverged at coefficients {list(np.round(c, 6))}")
    r, J = _residual(replay, case, poses, sens if with_jacobian else None)
    return CaseRun(poses, sens, r, J)


T = TypeVar("T")
#: at most this many recordings replay at once by default (None: one per core of the process); 1 (the
#: default) replays them in turn on the calling thread; a caller may ask for more (``side_by_side``'s
#: ``workers``: ``symfish identify`` does when a core is free, :func:`symfish.identify.run.run_identify`).
#: Side by side gives the fit in turn bit for bit (each call has its own buffer, work vectors and memory,
#: and its inputs live until it returns: the threaded fits' race was an input freed before the call,
#: tests/identify/test_replay_buffer.py), but it is not the library's default: on busy shared cores it
#: is not reliably faster (benchmarks/README.md, bench_cli)
MAX_WORKERS: int | None = 1
_POOL: dict[int, ThreadPoolExecutor] = {}  #: workers → pool, made on first use
if hasattr(os, "register_at_fork"):  # a forked worker (LocalExecutor) has none of the parent's threads
    os.register_at_fork(after_in_child=_POOL.clear)


def _workers() -> int:
    return usable_cores()


def side_by_side(calls: Sequence[Callable[[], T]], workers: int | None = None) -> list[T]:
    """Each call's result, in order, the calls run on up to ``workers`` (1 or more; None:
    :data:`MAX_WORKERS`) of this process's cores at once (threads: a replay's compiled rollout runs
    without the GIL, through its call buffer); the first call's exception, in order, if any raised.
    One worker, one core or one call: in turn, here (the default)."""
    cap = MAX_WORKERS if workers is None else workers
    n = min(len(calls), _workers(), cap or len(calls))
    if n <= 1:
        return [call() for call in calls]
    pool = _POOL.get(n) or _POOL.setdefault(n, ThreadPoolExecutor(n, "symfish-replay"))
    return [future.result() for future in [pool.submit(call) for call in calls]]


def close_pools() -> None:
    """Shut down the pools :func:`side_by_side` made, their threads joined: a process that forks
    afterwards (identify.png's page, :class:`~symfish.infra.executor.LocalExecutor`'s workers) has
    none of them. The next side-by-side call makes its pool again."""
    while _POOL:
        _, pool = _POOL.popitem()
        pool.shutdown(wait=True)


def _detrend(x: np.ndarray) -> np.ndarray:
    """x minus its least-squares straight line over the frame index (along axis 0)."""
    t = np.arange(x.shape[0], dtype=float)
    A = np.stack([np.ones_like(t), t], 1)
    coef = np.linalg.lstsq(A, x.reshape(x.shape[0], -1), rcond=None)[0]
    return x - (A @ coef).reshape(x.shape)


def _residual(
    replay: Replay, case: ReplayCase, poses: np.ndarray, sens: np.ndarray | None
) -> tuple[np.ndarray, np.ndarray]:
    """Residual (2N + 1) and, with ``sens`` (N×3×m), its exact Jacobian ((2N + 1)×m), by the chain rule."""
    a = replay.model.links[0].length_m - case.head_distance_m / 2
    psi = poses[:, 2]
    e = np.stack([np.cos(psi), np.sin(psi)], 1)
    mid = poses[:, :2] + a * e
    ybar = (psi[1:] + psi[:-1]) / 2
    eb = np.stack([np.cos(ybar), np.sin(ybar)], 1)
    step = np.diff(mid, axis=0)
    s_sim = np.concatenate([[0.0], np.cumsum(np.einsum("ij,ij->i", step, eb))])
    s_meas = measured_along(case.track)
    t = np.arange(psi.size) / replay.fps  # the frame times (the recording's, from its first frame)
    slope = _slope_weights(t)
    r = np.concatenate(
        [s_sim - s_meas, YAW_WEIGHT_M * _detrend(psi - case.track.yaw), [_speed_weight(t) * slope @ (s_sim - s_meas)]]
    )
    if sens is None:
        return r, np.zeros((r.size, 0))
    eperp = np.stack([-e[:, 1], e[:, 0]], 1)
    dmid = sens[:, :2, :] + a * eperp[:, :, None] * sens[:, None, 2, :]  # N×2×m
    dstep = np.diff(dmid, axis=0)
    dybar = (sens[1:, 2, :] + sens[:-1, 2, :]) / 2  # (N−1)×m
    ebperp = np.stack([-eb[:, 1], eb[:, 0]], 1)
    dinc = np.einsum("ijk,ij->ik", dstep, eb) + np.einsum("ij,ij->i", step, ebperp)[:, None] * dybar
    ds = np.concatenate([np.zeros((1, sens.shape[2])), np.cumsum(dinc, axis=0)])
    return r, np.concatenate([ds, YAW_WEIGHT_M * _detrend(sens[:, 2, :]), _speed_weight(t) * (slope @ ds)[None, :]])


def _slope_weights(t: np.ndarray) -> np.ndarray:
    """``a`` with ``a · s`` the least-squares slope of ``s`` over ``t`` (``np.polyfit(t, s, 1)[0]``)."""
    dt = t - t.mean()
    return dt / (dt @ dt)


def _speed_weight(t: np.ndarray) -> float:
    """``w_U = SPEED_WEIGHT · T √(N/3)`` (s)."""
    return SPEED_WEIGHT * float(t[-1] - t[0]) * float(np.sqrt(t.size / 3.0))


def measured_along(track: HeadTrack) -> np.ndarray:
    """Measured along-axis distance (N, m) by the same increments as the simulated one."""
    step = np.diff(track.xy, axis=0)
    ybar = (track.yaw[1:] + track.yaw[:-1]) / 2
    inc = step[:, 0] * np.cos(ybar) + step[:, 1] * np.sin(ybar)
    return np.concatenate([[0.0], np.cumsum(inc)])


def simulated_track(replay: Replay, case: ReplayCase, poses: np.ndarray) -> HeadTrack:
    """The simulated head track (midpoint, axis, yaw) at the recording's frame times."""
    a = replay.model.links[0].length_m - case.head_distance_m / 2
    e = np.stack([np.cos(poses[:, 2]), np.sin(poses[:, 2])], 1)
    return HeadTrack(case.recording.t, poses[:, :2] + a * e, e, poses[:, 2])


def residual(replay: Replay, case: ReplayCase, c: np.ndarray) -> np.ndarray:
    """The residual vector of one recording at coefficients c (no Jacobian)."""
    return run_case(replay, case, c, with_jacobian=False).r


def predicted_speed(replay: Replay, case: ReplayCase, poses: np.ndarray) -> float:
    """Cruising speed of the simulated head by the measured protocol (m/s)."""
    return track_speed(simulated_track(replay, case, poses))
