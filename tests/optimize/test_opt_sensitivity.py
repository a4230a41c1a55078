"""∂J*/∂c of an optimum (envelope theorem, CasADi AD) against finite differences of re-solved optima.

The paper scenario at a tight tolerance (1e-9) so the optimum's multipliers are
accurate; each coefficient is moved by ±0.2 % and the problem re-solved by a warm
start from the optimum's primal–dual point (the same compiled solver: the
coefficients are NLP parameters). Measured agreement ≈ 1e-5 relative. Since the
limit rows include the node at t = 0, the added-mass and trailing-edge re-solves
already jump to another local optimum at ±0.5 % (Δz 0.12–0.45 scaled; ±0.2 %
moves z by 0.002–0.003), so the step is kept small and the re-solve must stay near.
"""

from __future__ import annotations

import numpy as np
import pytest

from symfish.optimize import build_problem, build_solver, load_scenario, solve_problem
from symfish.optimize.problem import N_POSE_PARAMS
from symfish.optimize.sensitivity import coefficient_sensitivity
from symfish.swim.coefficients import COEFFICIENT_NAMES, default_coefficients
from tests.helpers.optimize import write_scenario

STEP = 0.002  #: relative step of each coefficient


@pytest.fixture(scope="module")
def tight(tmp_path_factory):
    path = write_scenario(tmp_path_factory.mktemp("sens"), "paper_p2p", ("tol = 1e-5", "tol = 1e-9"))
    problem = build_problem(load_scenario(path))
    sol = solve_problem(problem, solver=build_solver(problem))
    return problem, sol


def test_coefficients_are_parameters_with_the_model_defaults(problem):
    par = problem.parameters()
    assert problem.coefficient_names == COEFFICIENT_NAMES
    np.testing.assert_array_equal(par[N_POSE_PARAMS:], default_coefficients(problem.scenario.model))
    f = problem.functions["objective"]
    z = problem.initial()
    changed = par.copy()
    changed[N_POSE_PARAMS + 1] *= 1.5  # drag +50 %: the same function, another water
    assert float(f(z, changed)[0]) != pytest.approx(float(f(z, par)[0]), rel=1e-6)


def test_sensitivity_matches_finite_differences_of_reoptimised_objective(tight):
    problem, sol = tight
    sens = coefficient_sensitivity(problem, sol)
    assert sens.names == COEFFICIENT_NAMES
    c0 = np.array(sens.values)
    for i, name in enumerate(sens.names):
        h = STEP * c0[i]
        moved = []
        for sign in (1, -1):
            c = c0.copy()
            c[i] += sign * h
            r = solve_problem(problem, coefficients=c, warm_from=sol)
            assert np.abs(r.z - sol.z).max() < 0.05, f"{name}: the re-solve left the optimum's basin"
            moved.append(r.objective)
        fd = (moved[0] - moved[1]) / (2 * h)
        assert sens.gradient[i] != 0.0
        assert sens.gradient[i] == pytest.approx(fd, rel=2e-3, abs=1e-6), name


def test_solution_records_the_coefficients_it_was_solved_with(tight):
    problem, sol = tight
    c = np.array(sol.coefficients) * np.array([1.0, 1.01, 1.0, 1.0])
    r = solve_problem(problem, coefficients=c, warm_from=sol)
    assert r.coefficients == pytest.approx(tuple(c), rel=0, abs=0)
    assert coefficient_sensitivity(problem, r).values == pytest.approx(tuple(c), rel=0, abs=0)
