"""Articulated-body forward dynamics of a 6-DOF chain in the head's own frame, in CasADi SX.

The forward form of :func:`symfish.compile.rnea.rnea_body_chain` (Featherstone's
articulated-body algorithm, floating base): given the joint torques, the
external wrenches on the links (the water's) and generalised forces, it
returns the accelerations ``u̇`` that the head-frame equations
``D(q₀) u̇ + b(q_j, u, up, w) = (0, τ) + f_u`` give, in O(n) and without
forming ``D(q₀)``. The links' constant spatial inertias carry their entrained
water, so added mass is in the articulated inertias exactly as in ``D``.
"""

from __future__ import annotations

from collections.abc import Sequence

import casadi as ca
import numpy as np

from symfish.compile.spatial_algebra import DHRow, LinkBody, _body_force, _dh_joints, _motion_cross, _to_child
from symfish.infra.errors import DerivationError
from symfish.swim.ldl import spd_solve

__all__ = ["aba_body_chain"]


def _skew(p: ca.SX) -> ca.SX:
    return ca.vertcat(ca.horzcat(0, -p[2], p[1]), ca.horzcat(p[2], 0, -p[0]), ca.horzcat(-p[1], p[0], 0))


def _symmetric(entry) -> ca.SX:  # noqa: ANN001 - (i, j) → SX
    """The symmetric 6×6 whose upper triangle is ``entry(i, j)`` (each entry built once)."""
    M = ca.SX(6, 6)
    for i in range(6):
        for j in range(i, 6):
            M[i, j] = M[j, i] = entry(i, j)
    return M


def _twist(x: ca.SX) -> ca.SX:
    """Level-fish speeds (v, ω_z, ω_y, ω_x) → spatial (ω, v), as :func:`rnea_body_chain` orders them."""
    return ca.vertcat(x[5], x[4], x[3], x[0], x[1], x[2])


def aba_body_chain(dh: Sequence[DHRow], bodies: Sequence[LinkBody], name: str = "forward_dynamics_body") -> ca.Function:
    """``name(qj, u, tau, up, w, f_u) → du``: the head-frame chain's accelerations (SI).

    ``qj`` joint angles (rad), ``u`` the level fish's generalised speeds (m/s,
    rad/s; :func:`symfish.compile.rnea.rnea_body_chain`), ``tau`` joint torques
    (N·m), ``up`` world up in the head frame, ``w`` (6×(n+1)) external wrenches
    (n, f) on each link at its frame origin in its frame, ``f_u`` generalised
    forces in ``u``'s order (N, N·m). ``du`` solves
    ``inverse_dynamics_body(qj, u, du, up, w) = (0, tau) + f_u``.
    """
    if len(bodies) != len(dh) + 1:
        raise DerivationError(f"ABA chain: {len(bodies)} bodies for {len(dh)} joints (need joints + 1)")
    nj = len(dh)
    qj, u, tau, up = ca.SX.sym("qj", nj), ca.SX.sym("u", 6 + nj), ca.SX.sym("tau", nj), ca.SX.sym("up", 3)
    w, fu = ca.SX.sym("w", 6, nj + 1), ca.SX.sym("f_u", 6 + nj)
    carried = [
        (b.spatial_inertia, np.array(b.com_m), b.weight_N, np.array(b.buoyancy_offset_m), b.buoyancy_N) for b in bodies
    ]
    joints = _dh_joints(dh, qj)
    v, ups, cs, ps = [_twist(u)], [up], [None], []
    for k, (R, p, S) in enumerate(joints):
        vS = ca.SX(ca.DM(S)) * u[6 + k]
        v.append(_to_child(R, p, v[-1]) + vS)
        cs.append(_motion_cross(v[-1], vS))
        ups.append(R.T @ ups[-1])
    ps = [_body_force(carried[i], v[i], ca.SX.zeros(6), ups[i]) - w[:, i] for i in range(nj + 1)]
    ps[0] = ps[0] - _twist(fu[:6])
    IA = [ca.SX(ca.DM(c[0])) for c in carried]
    U, d, uu = [None] * nj, [None] * nj, [None] * nj
    for k in range(nj - 1, -1, -1):
        R, p, S = joints[k]
        Sx = ca.SX(ca.DM(S))
        I = IA[k + 1]
        U[k] = I @ Sx
        d[k] = ca.dot(Sx, U[k])
        uu[k] = tau[k] + fu[6 + k] - ca.dot(Sx, ps[k + 1])
        Ud = U[k] / d[k]
        Ia = _symmetric(lambda i, j: I[i, j] - U[k][i] * Ud[j])  # noqa: B023
        pa = ps[k + 1] + Ia @ cs[k + 1] + Ud * uu[k]
        Tm = ca.vertcat(ca.horzcat(R.T, ca.SX.zeros(3, 3)), ca.horzcat(-R.T @ _skew(p), R.T))
        B = Ia @ Tm
        IA[k] = IA[k] + _symmetric(lambda i, j: ca.dot(Tm[:, i], B[:, j]))  # noqa: B023
        ps[k] = ps[k] + Tm.T @ pa
    a0 = a = spd_solve(IA[0], -ps[0])
    ddq = []
    for k, (R, p, S) in enumerate(joints):
        a = _to_child(R, p, a) + cs[k + 1]
        ddq.append((uu[k] - ca.dot(U[k], a)) / d[k])
        a = a + ca.SX(ca.DM(S)) * ddq[-1]
    du = ca.vertcat(a0[3], a0[4], a0[5], a0[2], a0[1], a0[0], *ddq)
    return ca.Function(name, [qj, u, tau, up, w, fu], [du], ["qj", "u", "tau", "up", "w", "f_u"], ["du"])
