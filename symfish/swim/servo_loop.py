"""The servo loop of a torque-mode swim, for the Rosenbrock-W step (:mod:`symfish.swim.rosw`).

Built by :func:`symfish.swim.compose.compose_swim` into ``functions["stiff"]`` (:class:`symfish.swim.drive.ServoDrive`).
"""

from __future__ import annotations

import casadi as ca

from symfish.compile.functionset import Dynamics
from symfish.swim.base6 import euler_map
from symfish.swim.coefficient_loads import CoefficientLoads

__all__ = ["servo_loop"]


def servo_loop(
    dyn: Dynamics,
    loads: CoefficientLoads | None,
    coef: ca.SX,
    t: ca.SX,
    q: ca.SX,
    dq: ca.SX,
    tau: ca.SX,
    nb: int,
    kp: float,
    kd: float,
) -> tuple[ca.SX, ...]:
    """The servo loop of a torque-mode swim (:mod:`symfish.swim.rosw`): the mass matrix in the
    state's velocity coordinates (kg, kg·m, kg·m²) and each joint's ``−∂τ/∂q`` (N·m/rad),
    ``−∂τ/∂q̇`` (N·m·s/rad) and ``∂τ/∂t`` (N·m/s, the gait's pull); then ``−∂τ/∂q``, ``−∂τ/∂q̇``
    had each drive the other way about its saturation (``k_p``, ``k_d`` off when tracking, on when
    saturated)."""
    kq = -ca.diag(ca.jacobian(tau, q[nb:]))
    kv = -ca.diag(ca.jacobian(tau, dq[nb:]))
    tt = ca.jacobian(tau, t)
    alt = (kp - kq, kv + kd * (1 - 2 * kq / kp))
    if nb == 3:
        return (loads.mass_matrix(q, coef) if loads else dyn.mass_matrix(q)), kq, kv, tt, *alt
    q0 = ca.vertcat(ca.SX.zeros(nb), q[nb:])
    G = euler_map(q[:nb], q.numel() - nb).matrix()
    D0 = loads.mass_matrix(q0, coef) if loads else dyn.mass_matrix(q0)
    return G.T @ D0 @ G, kq, kv, tt, *alt
