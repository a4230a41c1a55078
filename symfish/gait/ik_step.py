"""The pieces of the QP IK that are pure data: its options and its compiled step Function."""

from __future__ import annotations

import math
from dataclasses import dataclass

import casadi as ca
import numpy as np

from symfish.gait.chain import HEADS, PlanarChain, chain_points
from symfish.gait.motion import head_pose_expr, midline_function
from symfish.gait.spatial import SpatialChain, forward_points
from symfish.infra.caches import Memo
from symfish.infra.errors import BadValue, GaitError
from symfish.waves import Wave, family_key

__all__ = ["IKOptions", "step_function", "BACKENDS", "CORNER_PERIODS", "CORNER_S"]

BACKENDS = ("osqp", "qpsolvers")
CORNER_PERIODS = 0.1  #: default rounding time of a limited fit's corners, in wave periods
CORNER_S = 0.05  #: the same for a wave without a frequency (s)


@dataclass(frozen=True)
class IKOptions:
    """Settings of the QP fit.

    ``stations``: interior fit points per segment; ``angle_limits`` /
    ``speed_limits``: enforce the model's joint limits / the servo no-load
    speed (or ``max_speed_rad_s``, one value or one per joint, rad/s);
    ``iterations``/``tol_rad``: Gauss–Newton steps per sample and the
    accuracy to stop at (see :meth:`~symfish.gait.ik.QPIK.solve_sample`);
    ``damping``: μ; ``backend``: "osqp" (persistent) or "qpsolvers";
    ``fast_path``: skip the solver when no bound is active; ``head``: the
    head reference, "axis" or "chord" (:mod:`symfish.gait.chain`), which the
    closed-form method of :func:`~symfish.gait.solve_gait` uses too.
    ``corner_s``: when a limit was active, :func:`~symfish.gait.solve_gait`
    rounds the fit's corners over this time (s; a Hann window that keeps
    every limit, :func:`~symfish.gait.gait.round_corners`), so the
    accelerations and torques do not depend on the sample rate; ``None``:
    :data:`CORNER_PERIODS` of the wave's period (:data:`CORNER_S` without a
    frequency); 0: no rounding.
    """

    stations: int = 0
    angle_limits: bool = True
    speed_limits: bool = True
    max_speed_rad_s: float | tuple[float, ...] | None = None
    iterations: int = 10
    tol_rad: float = 1e-8
    damping: float = 1e-10
    backend: str = "osqp"
    fast_path: bool = True
    head: str = "axis"
    corner_s: float | None = None

    def corner_time(self, f_hz: float | None) -> float:
        """The rounding time (s) for a wave of frequency ``f_hz`` (None: no frequency)."""
        if self.corner_s is not None:
            return float(self.corner_s)
        return CORNER_PERIODS / f_hz if f_hz else CORNER_S

    def check(self, n_joints: int) -> None:
        """Raise GaitError listing every invalid setting."""
        probs = []
        if not (isinstance(self.stations, int) and 0 <= self.stations <= 20):
            probs.append(BadValue("stations", self.stations, "integer in 0..20"))
        if not (isinstance(self.iterations, int) and 1 <= self.iterations <= 100):
            probs.append(BadValue("iterations", self.iterations, "integer in 1..100"))
        if self.backend not in BACKENDS:
            probs.append(BadValue("backend", self.backend, f"one of {BACKENDS}"))
        speeds = self.max_speed_rad_s
        if speeds is not None:
            vals = (speeds,) * n_joints if isinstance(speeds, (int, float)) else tuple(speeds)
            if len(vals) != n_joints or not all(math.isfinite(v) and v > 0 for v in vals):
                probs.append(BadValue("max_speed_rad_s", speeds, f"finite number(s) > 0 (rad/s), one or {n_joints}"))
        if self.head not in HEADS:
            probs.append(BadValue("head", self.head, f"one of {HEADS}"))
        if not (math.isfinite(self.damping) and self.damping >= 0):
            probs.append(BadValue("damping", self.damping, "finite number >= 0"))
        if self.corner_s is not None and not (math.isfinite(self.corner_s) and self.corner_s >= 0):
            probs.append(BadValue("corner_s", self.corner_s, "finite number >= 0 (s)"))
        if probs:
            raise GaitError("invalid IK options", probs)


_STEPS: Memo[ca.Function] = Memo("IK step functions", 32)  #: per (chain, family, L, ...)


def step_function(
    chain: PlanarChain | SpatialChain, wave: Wave, stations: int, damping: float, head: str = "axis"
) -> ca.Function:
    """Named "ik_step" ``(q, t, p) → (r, J, Px, c, d)`` (cached per chain and wave family).

    ``r`` (m) lateral residuals ``y − h(x, t)`` of the movable fit points
    (for a :class:`~symfish.gait.spatial.SpatialChain`: lateral and vertical
    residuals ``(y − h_y(x), z − h_z(x))`` of the units' far ends, or, with
    ``stations``, of every joint, the tail tip and the interior stations),
    ``J = ∂r/∂q`` (m/rad, dense), ``Px`` the upper triangle of ``P = JᵀJ +
    μI`` column by column (OSQP's CSC order), ``c = Jᵀr``, ``d = −P⁻¹c`` the
    unconstrained Gauss–Newton step (rad).
    """
    key = (chain, family_key(wave.family), wave.L, wave.direction, stations, damping, head)
    if isinstance(chain, SpatialChain):
        return _STEPS.get(key, lambda: _build_step_3d(chain, wave, stations, damping))
    return _STEPS.get(key, lambda: _build_step(chain, wave, stations, damping, head))


def _residual_3d(chain: SpatialChain, wave: Wave, q: ca.SX, t: ca.SX, p: ca.SX, stations: int) -> ca.SX:
    pts = forward_points(chain, q, stations)
    if stations == 0:
        pts = ca.horzcat(*[pts[:, u[-1]] for u in chain.units])
    r = []
    for k in range(pts.size2()):
        h_y, h_z = wave.spec.expr_yz(pts[0, k], t, p, wave.L, wave.direction)
        r += [pts[1, k] - h_y, pts[2, k] - h_z]
    return ca.densify(ca.vertcat(*r))


def _build_step_3d(chain: SpatialChain, wave: Wave, stations: int, damping: float) -> ca.Function:
    n = chain.n_joints
    q, t = ca.SX.sym("q", n), ca.SX.sym("t")
    p = ca.SX.sym("p", len(wave.spec.param_names))
    return _step_outputs(q, t, p, _residual_3d(chain, wave, q, t, p, stations), damping)


def _step_outputs(q: ca.SX, t: ca.SX, p: ca.SX, r: ca.SX, damping: float) -> ca.Function:
    n = q.numel()
    J = ca.densify(ca.jacobian(r, q))
    P = J.T @ J + damping * ca.SX.eye(n)
    c = J.T @ r
    cols, rows = np.tril_indices(n)
    Px = ca.vertcat(*[P[int(i), int(j)] for i, j in zip(rows, cols, strict=True)])
    return ca.Function(
        "ik_step", [q, t, p], [r, J, Px, c, -ca.solve(P, c)], ["q", "t", "p"], ["r", "J", "Px", "c", "d"]
    )


def _build_step(chain: PlanarChain, wave: Wave, stations: int, damping: float, head: str) -> ca.Function:
    n = chain.n_joints
    q, t = ca.SX.sym("q", n), ca.SX.sym("t")
    p = ca.SX.sym("p", len(wave.spec.param_names))
    mid, _ = midline_function(wave.family, wave.L, wave.direction)
    pose = head_pose_expr(mid, t, p, chain.head_length_m, head)
    xs, ys = chain_points(chain, q, stations, pose=pose)
    fam = wave.spec
    h = ca.vertcat(*[fam.expr(xs[k], t, p, wave.L, wave.direction) for k in range(xs.numel())])
    return _step_outputs(q, t, p, ca.densify(ys - h), damping)
