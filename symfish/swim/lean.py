"""The lean right-hand side of a planar prescribed swim: base rows by Newton–Euler.

A :class:`symfish.swim.spec.SwimSpec` with ``lean=True``
(:class:`symfish.swim.equations.LeanPlanarEquations`). The free base obeys
``D_bb q̈_b = Q_b − (D_bj q̈_j + bias_b)``; the bracket is one recursive
Newton–Euler pass at ``q̈ = (0, q̈_j)`` instead of D's base rows and the
symbolic bias, and with runtime coefficients the added mass enters as
``X₀ + Cm (X₁ − X₀)`` (:meth:`symfish.swim.coefficients.CoefficientLoads.base_rows`:
two dynamics, not three). srl_tendon_fish with coefficients: 3 024 operations
in ``rhs`` instead of 9 548; the same ODE to rounding (~1e-15), not bit for
bit with the default form.
"""

from __future__ import annotations

import casadi as ca

from symfish.compile.functionset import Dynamics
from symfish.swim.coefficient_loads import CoefficientLoads
from symfish.swim.ldl import spd_solve

__all__ = ["lean_planar_rhs"]


def lean_planar_rhs(
    dyn: Dynamics, hydro: ca.Function, loads: CoefficientLoads | None, coef: ca.SX, q: ca.SX, dq: ca.SX, ddqw: ca.SX
) -> tuple[ca.SX, ca.SX, ca.SX]:
    """(τ, q̈_b, Q) of a planar prescribed swim from ``D_bb`` and ``D_bj q̈_j + bias`` by Newton–Euler.

    ``D_bb q̈_b = Q_b − rnea(q, q̇, (0, q̈_j))_b``; τ (an output only) by a second pass at the
    solved accelerations, ``τ = rnea(q, q̇, (q̈_b, q̈_j))_j − Q_j``.
    """
    nb = 3
    if loads:
        Dbb, rn = loads.base_rows(q, dq, ddqw, coef, nb)
        Q = loads.hydro(q, dq, coef)
    else:
        Dbb, Q = dyn.mass_matrix(q)[:nb, :nb], hydro(q, dq)
        rn = dyn.inverse_dynamics(q, dq, ca.vertcat(ca.SX.zeros(nb), ddqw))
    ddqb = spd_solve(Dbb, Q[:nb] - rn[:nb])
    acc = ca.vertcat(ddqb, ddqw)
    full = loads.inverse_dynamics(q, dq, acc, coef) if loads else dyn.inverse_dynamics(q, dq, acc)
    return full[nb:] - Q[nb:], ddqb, Q
