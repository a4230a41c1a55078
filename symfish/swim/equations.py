"""The water of a swim and the planar base's equations of motion, eq 3 in generalised coordinates.

``D q̈ + bias = Q + (0, τ)`` with ``Q`` the water (:mod:`symfish.water.hydro`).
Each form answers two questions: the free base's accelerations and the joint
torques when the joints are prescribed (:meth:`PlanarEquations.prescribed`), and
every acceleration when servos drive the joints (:meth:`PlanarEquations.driven`).

In still water (the model's own, ``level=True``) the planar fish's dynamics and water do not
depend on where it is or which way it heads: with ``G = diag(Rᵀ(ψ), 1, I)`` (orthogonal)
``D(q) = Gᵀ D(q₀) G`` and ``Q(q, q̇) = Gᵀ Q(q₀, G q̇)`` at ``q₀ = (0, 0, 0, q_j)``, and the
equations at ``q`` are those at ``q₀`` with the speeds ``u = G q̇`` and accelerations ``G q̈``
(the rotation is frozen at the instant, so no ``Ġ`` term). Evaluated there, ``D``, the bias
and the water have no heading trigonometry and ``D(q₀)`` is a function of the joint angles
alone (which a prescribed swim's step computes once per time point, :mod:`symfish.swim.step`);
the same ODE to rounding.
:class:`LeanPlanarEquations` answers the first by Newton–Euler
(:mod:`symfish.swim.lean`). In the model's own still water a servo-driven swim answers the second
by the chain's articulated-body pass in its plane (``PlanarEquations._articulated``: O(n), no
``D`` to assemble and factorise; paper fish 771 → 563, the 4-joint test fish 1674 → 984
instructions of the right-hand side) where that pass gives ``D``'s accelerations, which
:mod:`symfish.swim.compose` checks per model; the 6-DOF base's form is
:class:`symfish.swim.level_frame.LevelFrameEquations`.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass
from typing import ClassVar

import casadi as ca

from symfish.compile.aba import articulated_body
from symfish.compile.functionset import Dynamics
from symfish.compile.spatial_algebra import DHRow, LinkBody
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
    #: still water: evaluate at the level fish at the origin (module docstring), D's solves through
    #: the reciprocals of its LDLᵀ diagonal (:mod:`symfish.swim.ldl`)
    level: bool = False
    #: the chain's head-frame Newton–Euler pass (:func:`symfish.compile.rnea.rnea_body_chain`) for a
    #: swim in the model's own water (``water.links``): a prescribed swim's τ, a driven one's bias − Q
    #: (where ``articulated`` is None); or None (``D``, bias and ``Q``)
    body: ca.Function | None = None
    #: the model's chain (DH rows, link bodies) whose articulated-body pass, the chain moving in its
    #: plane (``_articulated``), gives a driven swim's accelerations in the model's own water; or
    #: None: ``D`` factorised
    articulated: tuple[Sequence[DHRow], Sequence[LinkBody]] | None = None
    #: whether a prescribed swim's terms of the joint angles alone can be cached between steps
    time_terms: ClassVar[bool] = False

    def loads(self, q: ca.SX, dq: ca.SX) -> tuple[ca.SX, ca.SX, ca.SX]:
        """``(D, bias, Q)`` at ``(q, q̇)``."""
        if self.water.loads:
            return self.water.loads(q, dq, self.coef)
        return self.dyn.mass_matrix(q), self.dyn.bias(q, dq), self.water.hydro(q, dq)

    def _frame(self, q: ca.SX, dq: ca.SX) -> tuple[_Heading, ca.SX, ca.SX]:
        """(the heading's ``G``, the configuration and speeds the loads are evaluated at)."""
        if not self.level:
            return _Heading(None), q, dq
        g = _Heading((ca.cos(q[2]), ca.sin(q[2])))
        return g, ca.vertcat(0, 0, 0, q[3:]), g.apply(dq)

    def prescribed(self, q: ca.SX, dq: ca.SX, ddq_j: ca.SX) -> tuple[ca.SX, ca.SX, ca.SX]:
        """(τ, q̈_b, Q): ``D_bb q̈_b = Q_b − D_bj q̈_j − bias_b``, ``τ = D_jb q̈_b + D_jj q̈_j + bias_j − Q_j``."""
        nb = self.dyn.n_base
        g, q0, u = self._frame(q, dq)
        if self.body is not None and self.level and self.water.links is not None and not self.water.loads:
            D, r = self.mass_matrix(q0), self._body_residual(q0[nb:], u, ddq_j)
            ab = spd_solve(D[:nb, :nb], -r[:nb], self.level)
            return D[nb:, :nb] @ ab + r[nb:], g.transpose(ab), g.transpose(self.water.hydro(q0, u))
        D, bias, Q = self.loads(q0, u)
        ab = spd_solve(D[:nb, :nb], Q[:nb] - D[:nb, nb:] @ ddq_j - bias[:nb], self.level)
        tau = D[nb:, :nb] @ ab + D[nb:, nb:] @ ddq_j + bias[nb:] - Q[nb:]
        return tau, g.transpose(ab), g.transpose(Q)

    def _body_residual(self, qj: ca.SX, u: ca.SX, ddq_j: ca.SX) -> ca.SX:
        """``D(q₀) (0, q̈_j) + bias − Q`` at the level fish's speeds ``u`` by the head-frame pass, the
        water entering link by link in the links' frames (:func:`symfish.water.hydro.build_link_water`):
        the chain's geometry is then of the joint angles alone, the water's stations without Jacobians.
        The planar fish is that chain moving in its plane: ``u = (v_x, v_y, 0, ω_z, 0, 0, q̇_j)``;
        rows ``f_x, f_y, n_z`` and the joints'. The pass takes the head's acceleration in its own
        (turning) frame, ``d/dt(Rᵀ ṗ) = Rᵀ p̈ − ω × v``: zero ``Rᵀ p̈`` is ``(ω v_y, −ω v_x)``."""
        u6, du6 = _in_space(u), ca.vertcat(u[2] * u[1], -u[2] * u[0], ca.SX.zeros(4), ddq_j)
        twists = self.body(qj, u6, du6, _UP, ca.SX.zeros(6, qj.numel() + 1))[1]
        r = self.body(qj, u6, du6, _UP, self.water.links(twists))[0]
        return ca.vertcat(r[0], r[1], r[3], r[6:])

    @property
    def in_own_still_water(self) -> bool:
        """Whether this is the level fish in the model's own still water (``water.links``, no
        coefficient loads), where ``driven`` can take the chain's passes."""
        return self.level and self.water.links is not None and not self.water.loads

    def driven(self, q: ca.SX, dq: ca.SX, tau: ca.SX) -> tuple[ca.SX, ca.SX]:
        """(q̈, Q): ``D q̈ = Q + (0, τ) − bias``. In the model's own still water the articulated-body
        pass in the plane (``_articulated``, no ``D``) where ``articulated`` is set; else ``bias − Q``
        by the head-frame pass at zero accelerations (``_body_residual``, linear in the links)
        instead of the derived bias (cubic) and the generalised water, where ``body`` is set."""
        g, q0, u = self._frame(q, dq)
        nb = self.dyn.n_base
        own = self.in_own_still_water
        if own and self.articulated is not None:
            return g.transpose(self._articulated(q0[nb:], u, tau)), g.transpose(self.water.hydro(q0, u))
        if own and self.body is not None:
            r = self._body_residual(q0[nb:], u, ca.SX.zeros(q0.numel() - nb))
            a = spd_solve(self.mass_matrix(q0), ca.vertcat(ca.SX.zeros(nb), tau) - r, self.level)
            return g.transpose(a), g.transpose(self.water.hydro(q0, u))
        D, bias, Q = self.loads(q0, u)
        a = spd_solve(D, Q + ca.vertcat(ca.SX.zeros(self.dyn.n_base), tau) - bias, self.level)
        return g.transpose(a), g.transpose(Q)

    def _articulated(self, qj: ca.SX, u: ca.SX, tau: ca.SX) -> ca.SX:
        """The level fish's ``u̇`` (``G q̈``) by the articulated-body pass of the chain moving in its
        plane (:func:`symfish.compile.aba.articulated_body`, O(n), no ``D``): ``u = (v_x, v_y, 0, ω_z,
        0, 0, q̇_j)`` in the pass's order, the links' water from its twists. The pass gives the head's
        acceleration in its own turning frame, ``d/dt(Rᵀ ṗ) = Rᵀ p̈ + (ω v_y, −ω v_x)``; the
        generalised one is the difference. The chain's motion out of its plane is not a coordinate:
        the pass stands in for ``D`` where its in-plane rows do not feel it (checked per model,
        :func:`symfish.swim.compose.compose_swim`)."""
        u6 = _in_space(u)
        a = articulated_body(*self.articulated, qj, u6, tau, _UP, self.water.links, ca.SX.zeros(6 + qj.numel()))
        return ca.vertcat(a[0] - u[2] * u[1], a[1] + u[2] * u[0], a[3], a[6:])

    def mass_matrix(self, q: ca.SX) -> ca.SX:
        """``D(q)`` (kg, kg·m, kg·m²)."""
        return self.water.loads.mass_matrix(q, self.coef) if self.water.loads else self.dyn.mass_matrix(q)


_UP = ca.DM([0.0, 0.0, 1.0])  # the plane's normal, the chain's up in the passes


def _in_space(u: ca.SX) -> ca.SX:
    """The level planar fish's speeds ``(v_x, v_y, ω_z, q̇_j)`` as its chain's in space, in the
    passes' order: ``(v_x, v_y, 0, ω_z, 0, 0, q̇_j)``."""
    zero = ca.SX.zeros(1)
    return ca.vertcat(u[0], u[1], zero, u[2], zero, zero, u[3:])


@dataclass(frozen=True)
class _Heading:
    """``G = diag(Rᵀ(ψ), 1, I)`` of a planar pose from ``(cos ψ, sin ψ)``; ``None``: the identity."""

    cs: tuple[ca.SX, ca.SX] | None

    def apply(self, v: ca.SX) -> ca.SX:
        """``G v``: the first two entries turned by −ψ."""
        if self.cs is None:
            return v
        c, s = self.cs
        return ca.vertcat(c * v[0] + s * v[1], c * v[1] - s * v[0], v[2:])

    def transpose(self, v: ca.SX) -> ca.SX:
        """``Gᵀ v`` (= ``G⁻¹ v``): the first two entries turned by ψ."""
        if self.cs is None:
            return v
        c, s = self.cs
        return ca.vertcat(c * v[0] - s * v[1], s * v[0] + c * v[1], v[2:])


@dataclass(frozen=True)
class LeanPlanarEquations(PlanarEquations):
    """:class:`PlanarEquations` whose prescribed swim takes the base rows by Newton–Euler
    (:func:`symfish.swim.lean.lean_planar_rhs`): a third of the operations, the same ODE to
    rounding. Servo-driven joints are not its case (:class:`symfish.swim.spec.SwimSpec` refuses them)."""

    def prescribed(self, q: ca.SX, dq: ca.SX, ddq_j: ca.SX) -> tuple[ca.SX, ca.SX, ca.SX]:
        """(τ, q̈_b, Q) by :func:`symfish.swim.lean.lean_planar_rhs`."""
        return lean_planar_rhs(self.dyn, self.water.hydro, self.water.loads, self.coef, q, dq, ddq_j)
