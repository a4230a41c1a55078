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
  mean offsets are removed), so no coefficient can produce it.

Everything is a CasADi expression of the pose samples, so the residual's
Jacobian ``∂r/∂c = (∂r/∂pose) · (∂pose/∂c)`` is exact.
"""

from __future__ import annotations

from dataclasses import dataclass

import casadi as ca
import numpy as np

from symfish.errors import SimulationError
from symfish.identify.replay import N_START, Replay, ReplayCase
from symfish.markers.summary import HeadTrack, track_speed

__all__ = ["CaseRun", "run_case", "residual", "simulated_track", "measured_along", "predicted_speed",
           "YAW_WEIGHT_M"]

YAW_WEIGHT_M = 0.05
_TRACK_FNS: dict[tuple[int, float], ca.Function] = {}


@dataclass(frozen=True)
class CaseRun:
    """A replayed recording: poses (N×3), their sensitivities (N×3×(4+3)), residual r and ∂r/∂(c, v₀)."""

    poses: np.ndarray
    sensitivity: np.ndarray
    r: np.ndarray
    J: np.ndarray


def run_case(replay: Replay, case: ReplayCase, c: np.ndarray, with_jacobian: bool = True,
             v0: np.ndarray | None = None) -> CaseRun:
    """Replay ``case`` with coefficients ``c`` (and start velocities ``v0``, default the case's).

    ``J`` has one column per coefficient, then one per start velocity (Ẋ, Ẏ, ψ̇).
    """
    p = replay.system.params(case.gait.params(replay.order), c)
    nc = replay.n_coefficients + N_START
    x = case.x0.copy()
    if v0 is not None:
        x[4:7] = v0
    S = np.zeros((x.size, nc))
    S[4:7, replay.n_coefficients:] = np.eye(N_START)
    n = case.recording.n_frames
    poses, sens = np.empty((n, 3)), np.empty((n, 3, nc))
    poses[0], sens[0] = x[1:4], S[1:4]
    for k in range(1, n):
        xn, Sn = replay.frame(x, S, p)
        x, S = np.asarray(xn).ravel(), np.asarray(Sn)
        poses[k], sens[k] = x[1:4], S[1:4]
    if not (np.isfinite(poses).all() and np.isfinite(sens).all()):
        raise SimulationError(f"{case.recording.file}: the replay diverged at coefficients {list(np.round(c, 6))}")
    fn = _track_function(n, case, replay)
    r, Jp = (np.asarray(v) for v in fn(poses.ravel(), measured_along(case.track), case.track.yaw))
    r = r.ravel()
    J = Jp @ sens.reshape(n * 3, nc) if with_jacobian else np.zeros((r.size, nc))
    return CaseRun(poses, sens, r, J)


def _detrend_matrix(n: int) -> np.ndarray:
    t = np.arange(n, dtype=float)
    A = np.stack([np.ones(n), t], 1)
    return np.eye(n) - A @ np.linalg.pinv(A)


def _track_function(n: int, case: ReplayCase, replay: Replay) -> ca.Function:
    """Function ``(poses (3N), s_meas (N), yaw_meas (N)) → (r, ∂r/∂poses)``."""
    a = replay.model.links[0].length_m - case.head_distance_m / 2
    key = (n, round(a, 12))
    if key in _TRACK_FNS:
        return _TRACK_FNS[key]
    pv, sm, ym = ca.SX.sym("poses", 3 * n), ca.SX.sym("s_meas", n), ca.SX.sym("yaw_meas", n)
    P = ca.reshape(pv, 3, n)
    mid = P[:2, :] + a * ca.vertcat(ca.cos(P[2, :]), ca.sin(P[2, :]))
    s_sim = _cum_along(mid, P[2, :]).T
    D = ca.DM(_detrend_matrix(n))
    r = ca.vertcat(s_sim - sm, YAW_WEIGHT_M * (D @ (P[2, :].T - ym)))
    fn = ca.Function("track_residual", [pv, sm, ym], [r, ca.jacobian(r, pv)])
    _TRACK_FNS[key] = fn
    return fn


def measured_along(track: HeadTrack) -> np.ndarray:
    """Measured along-axis distance (N, m) by the same increments as the simulated one."""
    step = np.diff(track.xy, axis=0)
    ybar = (track.yaw[1:] + track.yaw[:-1]) / 2
    inc = step[:, 0] * np.cos(ybar) + step[:, 1] * np.sin(ybar)
    return np.concatenate([[0.0], np.cumsum(inc)])


def _cum_along(mid: ca.SX, yaw: ca.SX) -> ca.SX:
    """Along-axis distance (1×N, m) from the first sample: Σ Δm · e(ψ̄)."""
    step = mid[:, 1:] - mid[:, :-1]
    ybar = (yaw[1:] + yaw[:-1]) / 2
    inc = step[0, :] * ca.cos(ybar) + step[1, :] * ca.sin(ybar)
    out, acc = [ca.SX(0)], ca.SX(0)
    for k in range(inc.numel()):
        acc = acc + inc[k]
        out.append(acc)
    return ca.horzcat(*out)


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
