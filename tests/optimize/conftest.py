"""Session fixtures: the paper scenario built, compiled and solved once per test session.

The compile cache is private to the session (``tests/conftest.py``), so the
first solver build compiles (~5 s); everything else reuses it.
"""

from __future__ import annotations

import pytest

from symfish.optimize import build_problem, build_solver, load_scenario, solve_problem
from symfish.optimize.run import baseline_path
from tests.helpers.optimize import PAPER


@pytest.fixture(scope="session")
def problem():
    return build_problem(load_scenario(PAPER))


@pytest.fixture(scope="session")
def solver(problem):
    return build_solver(problem)


@pytest.fixture(scope="session")
def optimum(problem, solver):
    """The optimum from the scenario's initial guess (the paper's coefficients)."""
    return solve_problem(problem, solver=solver)


@pytest.fixture(scope="session")
def baseline(problem):
    """(path length m, COM samples) of the paper's coefficients swum to the target at 1 ms."""
    return baseline_path(problem)
