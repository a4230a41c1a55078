"""The water of a swim and the planar base's equations of motion, eq 3 in generalised coordinates.

``D q̈ + bias = Q + (0, τ)`` with ``Q`` the water (:mod:`symfish.water.hydro`).
Each form answers two questions: the free base's accelerations and the joint
torques when the joints are prescribed (:meth:`PlanarEquations.prescribed`), and
every acceleration when servos drive the joints (:meth:`PlanarEquations.driven`).
:class:`LeanPlanarEquations` answers the first by Newton–Euler
(:mod:`symfish.swim.lean`); the 6-DOF base's form is
:class:`symfish.swim.level_frame.LevelFrameEquations`.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import ClassVar

import casadi as ca

from symfish.compile.functionset import Dynamics
from symfish.swim.ldl import spd_solve
from symfish.swim.lean import lean_planar_rhs
from symfish.swim.loads import Water

__all__ = ["LeanPlanarEquations", "PlanarEquations"]


@dataclass(frozen=True)
class PlanarEquations:
    """Eq 3 of a planar base from ``D``, ``bias`` and ``Q`` (blended by the runtime coefficients ``coef``)."""

    dyn: Dynamics
    water: Water
    coef: ca.SX
    #: whether a prescribed swim's terms of the joint angles alone can be cached between steps
    time_terms: ClassVar[bool] = False

    def loads(self, q: ca.SX, dq: ca.SX) -> tuple[ca.SX, ca.SX, ca.SX]:
        """``(D, bias, Q)`` at ``(q, q̇)``."""
        if self.water.loads:
            return self.water.loads(q, dq, self.coef)
        return self.dyn.mass_matrix(q), self.dyn.bias(q, dq), self.water.hydro(q, dq)

    def prescribed(self, q: ca.SX, dq: ca.SX, ddq_j: ca.SX) -> tuple[ca.SX, ca.SX, ca.SX]:
        """(τ, q̈_b, Q): ``D_bb q̈_b = Q_b − D_bj q̈_j − bias_b``, ``τ = D_jb q̈_b + D_jj q̈_j + bias_j − Q_j``."""
        nb = self.dyn.n_base
        D, bias, Q = self.loads(q, dq)
        ddqb = spd_solve(D[:nb, :nb], Q[:nb] - D[:nb, nb:] @ ddq_j - bias[:nb])
        return D[nb:, :nb] @ ddqb + D[nb:, nb:] @ ddq_j + bias[nb:] - Q[nb:], ddqb, Q

    def driven(self, q: ca.SX, dq: ca.SX, tau: ca.SX) -> tuple[ca.SX, ca.SX]:
        """(q̈, Q): ``D q̈ = Q + (0, τ) − bias``."""
        D, bias, Q = self.loads(q, dq)
        return spd_solve(D, Q + ca.vertcat(ca.SX.zeros(self.dyn.n_base), tau) - bias), Q

    def mass_matrix(self, q: ca.SX) -> ca.SX:
        """``D(q)`` (kg, kg·m, kg·m²)."""
        return self.water.loads.mass_matrix(q, self.coef) if self.water.loads else self.dyn.mass_matrix(q)


@dataclass(frozen=True)
class LeanPlanarEquations(PlanarEquations):
    """:class:`PlanarEquations` whose prescribed swim takes the base rows by Newton–Euler
    (:func:`symfish.swim.lean.lean_planar_rhs`): a third of the operations, the same ODE to
    rounding. Servo-driven joints are not its case (:class:`symfish.swim.spec.SwimSpec` refuses them)."""

    def prescribed(self, q: ca.SX, dq: ca.SX, ddq_j: ca.SX) -> tuple[ca.SX, ca.SX, ca.SX]:
        """(τ, q̈_b, Q) by :func:`symfish.swim.lean.lean_planar_rhs`."""
        return lean_planar_rhs(self.dyn, self.water.hydro, self.water.loads, self.coef, q, dq, ddq_j)
