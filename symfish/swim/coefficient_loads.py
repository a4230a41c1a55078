"""The runtime hydrodynamic coefficients' loads as data: :class:`CoefficientLoads` (D, bias and Q
as functions of the coefficients), built by :func:`symfish.swim.coefficients.coefficient_loads`."""

from __future__ import annotations

import dataclasses

import casadi as ca

from symfish.compile.functionset import Dynamics

__all__ = ["CoefficientLoads"]


@dataclasses.dataclass(frozen=True)
class CoefficientLoads:
    """``D``, ``bias`` and hydrodynamic ``Q`` of a model as functions of the runtime coefficients."""

    dyn: Dynamics
    unit: Dynamics
    zero: Dynamics
    hydro: ca.Function
    cm0: float

    def _blend(self, name: str, c: ca.SX, *args: ca.SX) -> tuple[ca.SX, ca.SX | tuple]:
        """Function ``name`` of the model's dynamics at Cm = c[0], its first output
        ``X + (Cm − Cm0)(X₁ − X₀)``; and the model's own outputs as they are."""
        x, x1, x0 = (getattr(d, name)(*args) for d in (self.dyn, self.unit, self.zero))
        first = (lambda v: v[0]) if isinstance(x, tuple | list) else (lambda v: v)
        return first(x) + (c[0] - self.cm0) * (first(x1) - first(x0)), x

    def __call__(self, q: ca.SX, dq: ca.SX, c: ca.SX) -> tuple[ca.SX, ca.SX, ca.SX]:
        """(D, bias, Q) at (q, q̇) for coefficients c (module docstring)."""
        return self.mass_matrix(q, c), self._blend("bias", c, q, dq)[0], self.hydro(q, dq, c)

    def inverse_dynamics(self, q: ca.SX, dq: ca.SX, ddq: ca.SX, c: ca.SX) -> ca.SX:
        """``D(q; Cm) q̈ + bias(q, q̇; Cm)`` by the recursive Newton–Euler functions (linear in Cm too)."""
        return self._blend("inverse_dynamics", c, q, dq, ddq)[0]

    def body_dynamics(self, qj: ca.SX, u: ca.SX, du: ca.SX, up: ca.SX, w: ca.SX, c: ca.SX) -> tuple[ca.SX, ca.SX]:
        """The head-frame RNEA ``inverse_dynamics_body`` of a 6-DOF model (tau, twists), linear in Cm
        likewise (the external wrenches ``w`` cancel in the difference; the twists do not depend on Cm)."""
        tau, own = self._blend("inverse_dynamics_body", c, qj, u, du, up, w)
        return tau, own[1]

    def mass_matrix(self, q: ca.SX, c: ca.SX) -> ca.SX:
        """D(q; Cm) alone."""
        return self._blend("mass_matrix", c, q)[0]

    def base_rows(self, q: ca.SX, dq: ca.SX, ddq_j: ca.SX, c: ca.SX, nb: int) -> tuple[ca.SX, ca.SX]:
        """``(D_bb, D_bj q̈_j + bias)`` at Cm = c[0]: the base block of D and the Newton–Euler
        inverse dynamics at ``q̈ = (0, q̈_j)`` (all rows), each as ``X₀ + Cm (X₁ − X₀)``."""
        acc = ca.vertcat(ca.SX.zeros(nb), ddq_j)
        D0, D1 = self.zero.mass_matrix(q)[:nb, :nb], self.unit.mass_matrix(q)[:nb, :nb]
        r0, r1 = self.zero.inverse_dynamics(q, dq, acc), self.unit.inverse_dynamics(q, dq, acc)
        return D0 + c[0] * (D1 - D0), r0 + c[0] * (r1 - r0)
