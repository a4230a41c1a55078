"""How much the optimum depends on each hydrodynamic coefficient: ``∂J*/∂c`` by AD.

The problem's NLP takes the coefficients ``c`` (added mass, drag, friction,
trailing-edge scale: :data:`symfish.swim.coefficients.COEFFICIENT_NAMES`) as
parameters (:mod:`symfish.optimize.problem`). At a KKT point ``z*(c)`` with
constraint multipliers ``λ*`` (IPOPT's ``lam_g``; CasADi's Lagrangian is
``f + λ_gᵀ g + λ_xᵀ z`` and the bounds on ``z`` do not depend on ``c``), the
envelope theorem gives the derivative of the optimal objective value::

    dJ*/dc = ∂f/∂c (z*, c) + λ*ᵀ ∂g/∂c (z*, c)

— the partial gradient of the Lagrangian, one reverse-mode CasADi sweep
through the rollout; the optimiser's own solution is not differentiated, so
nothing is re-solved. It holds while the active set stays put (a strict
complementarity optimum); tests/optimize/test_opt_sensitivity.py checks it
against central finite differences of re-solved optima.

``effect_pct``: the change of the objective, in % of its value, for a +10 %
change of the coefficient (first order), so coefficients of different units
compare directly: the one with the largest magnitude is the one whose error
moves the optimum most.
"""

from __future__ import annotations

from dataclasses import dataclass

import casadi as ca
import numpy as np

from symfish.infra.caches import Memo
from symfish.infra.errors import SolverError
from symfish.optimize.nlp import Problem
from symfish.optimize.solution import Solution

__all__ = ["Sensitivity", "coefficient_sensitivity", "lagrangian_gradient", "STEP_PCT"]

STEP_PCT = 10.0  #: effect_pct is the first-order change of J* for this change of a coefficient (%)
_FUNCTIONS: Memo[tuple[Problem, ca.Function]] = Memo("sensitivity functions", 4)


@dataclass(frozen=True)
class Sensitivity:
    """∂J*/∂c of one optimum: per coefficient its value, the derivative and the effect of +10 %."""

    names: tuple[str, ...]
    values: tuple[float, ...]
    gradient: tuple[float, ...]  #: dJ*/dc (objective units per coefficient unit; all four are dimensionless)
    objective: float

    @property
    def effect_pct(self) -> tuple[float, ...]:
        """First-order change of J* (% of |J*|) for a +STEP_PCT % change of each coefficient."""
        scale = abs(self.objective) or 1.0
        return tuple(
            100.0 * (STEP_PCT / 100.0) * v * g / scale for v, g in zip(self.values, self.gradient, strict=True)
        )

    def dominant(self) -> str:
        """The coefficient whose relative change moves the optimum most."""
        return self.names[int(np.argmax(np.abs(self.effect_pct)))]

    def to_dict(self) -> dict:
        """JSON-able: per coefficient value, dJ*/dc and effect of +10 % (% of J*)."""
        return {
            n: {"value": v, "dJ_dc": g, f"effect_of_plus_{STEP_PCT:g}_pct": e}
            for n, v, g, e in zip(self.names, self.values, self.gradient, self.effect_pct, strict=True)
        }


def lagrangian_gradient(problem: Problem) -> ca.Function:
    """``(z, p, lam_g) → ∂(f + lam_gᵀ g)/∂c``: the Lagrangian's gradient in the coefficients."""

    def build() -> tuple[Problem, ca.Function]:
        nlp = problem.nlp
        lam = ca.MX.sym("lam_g", nlp["g"].numel())
        lag = nlp["f"] + ca.dot(lam, nlp["g"])
        grad = ca.gradient(lag, nlp["p"])[problem.n_pose :]
        return problem, ca.Function("dL_dc", [nlp["x"], nlp["p"], lam], [grad], ["z", "p", "lam_g"], ["dL_dc"])

    return _FUNCTIONS.get(id(problem), build)[1]


def coefficient_sensitivity(problem: Problem, sol: Solution) -> Sensitivity:
    """dJ*/dc at the optimum ``sol`` (solved by :func:`~symfish.optimize.solve.solve_problem`)."""
    if sol.lam_g is None:
        raise SolverError(f"{problem.scenario.name}: the solution carries no constraint multipliers (lam_g)")
    par = problem.parameters(sol.start.get("heading_rad"), sol.coefficients or None)
    grad = np.asarray(lagrangian_gradient(problem)(sol.z, par, sol.lam_g)).ravel()
    return Sensitivity(
        problem.coefficient_names,
        tuple(float(c) for c in par[problem.n_pose :]),
        tuple(float(g) for g in grad),
        float(sol.objective),
    )
