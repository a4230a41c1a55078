"""How a swim's joints move: prescribed (exactly the wave) or driven by servos tracking it.

A drive says which coordinates are states (the base alone, or all of ``q``),
how the configuration follows from the states and the joint wave, how the
equations of motion (:mod:`symfish.swim.equations`,
:mod:`symfish.swim.level_frame`) give the state's accelerations and the joint
torques, and how a state is laid out (:meth:`symfish.swim.drive.PrescribedDrive.state`).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import ClassVar, Protocol

import casadi as ca

from symfish.compile.functionset import Dynamics
from symfish.swim.coefficient_loads import CoefficientLoads
from symfish.swim.servo import ServoModel
from symfish.swim.servo_loop import servo_loop

__all__ = ["Equations", "JointWave", "PrescribedDrive", "ServoDrive"]


@dataclass(frozen=True)
class JointWave:
    """The joints' commanded angles, speeds and accelerations (rad, rad/s, rad/s²)."""

    q: ca.SX
    dq: ca.SX
    ddq: ca.SX

    def offset(self, by: tuple[ca.SX, ca.SX, ca.SX]) -> JointWave:
        """The wave less a controller's offsets (angle, rate, acceleration)."""
        return JointWave(self.q - by[0], self.dq - by[1], self.ddq - by[2])


class Equations(Protocol):
    """Eq 3 for one base: :class:`symfish.swim.equations.PlanarEquations` and its kin."""

    def prescribed(self, q: ca.SX, dq: ca.SX, ddq_j: ca.SX) -> tuple[ca.SX, ca.SX, ca.SX]: ...

    def driven(self, q: ca.SX, dq: ca.SX, tau: ca.SX) -> tuple[ca.SX, ca.SX]: ...


@dataclass(frozen=True)
class PrescribedDrive:
    """The joints follow the wave exactly; the states are the base's; τ is an output."""

    #: whether the joints are states (a servo-driven swim) or functions of time
    joints_are_states: ClassVar[bool] = False

    def n_states(self, dyn: Dynamics) -> int:
        """Coordinates in the state (the base's)."""
        return dyn.n_base

    def configuration(self, qs: ca.SX, dqs: ca.SX, wave: JointWave) -> tuple[ca.SX, ca.SX]:
        """``(q, q̇)``: the base's from the state, the joints' from the wave."""
        return ca.vertcat(qs, wave.q), ca.vertcat(dqs, wave.dq)

    def accelerations(self, eqs: Equations, q: ca.SX, dq: ca.SX, wave: JointWave) -> tuple[ca.SX, ca.SX, ca.SX]:
        """(τ, the states' accelerations, Q)."""
        return eqs.prescribed(q, dq, wave.ddq)

    def state(self, t: ca.SX, pose: ca.SX, qj: ca.SX, dqb: ca.SX, dqj: ca.SX, ctrl: ca.SX) -> ca.SX:
        """The state ``(t, q_b, q̇_b, c)``."""
        return ca.vertcat(t, pose, dqb, ctrl)

    def servo_loop(self, *_: object) -> None:
        """No servo loop: the joints are not driven."""
        return None


@dataclass(frozen=True)
class ServoDrive:
    """Every joint driven by a servo tracking the wave; all of ``q`` is the state."""

    servo: ServoModel
    joints_are_states: ClassVar[bool] = True

    def n_states(self, dyn: Dynamics) -> int:
        """Coordinates in the state (all of them)."""
        return dyn.n_q

    def configuration(self, qs: ca.SX, dqs: ca.SX, wave: JointWave) -> tuple[ca.SX, ca.SX]:
        """``(q, q̇)`` = the state's."""
        return qs, dqs

    def accelerations(self, eqs: Equations, q: ca.SX, dq: ca.SX, wave: JointWave) -> tuple[ca.SX, ca.SX, ca.SX]:
        """(τ the servos', q̈, Q)."""
        nb = q.numel() - wave.q.numel()
        tau = self.servo.torque(wave.q - q[nb:], wave.dq - dq[nb:], dq[nb:])
        ddq, Q = eqs.driven(q, dq, tau)
        return tau, ddq, Q

    def state(self, t: ca.SX, pose: ca.SX, qj: ca.SX, dqb: ca.SX, dqj: ca.SX, ctrl: ca.SX) -> ca.SX:
        """The state ``(t, q, q̇, c)``."""
        return ca.vertcat(t, pose, qj, dqb, dqj, ctrl)

    def servo_loop(
        self,
        dyn: Dynamics,
        loads: CoefficientLoads | None,
        coef: ca.SX,
        t: ca.SX,
        q: ca.SX,
        dq: ca.SX,
        tau: ca.SX,
    ) -> tuple[ca.SX, ...]:
        """The servo loop's terms for the Rosenbrock-W step (:func:`symfish.swim.servo_loop.servo_loop`)."""
        return servo_loop(dyn, loads, coef, t, q, dq, tau, dyn.n_base, self.servo.kp_N_m_rad, self.servo.kd_N_m_s_rad)
