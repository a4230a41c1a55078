"""An infeasible scenario: SolverError naming each violated group and by how much; nothing is exported.

The scenario is paper_p2p with the servos' no-load speed scaled to 5 %
(0.26 rad/s, envelope and speed rows tightened alike): IPOPT finds no gait
that reaches the target within the 15 s bound (it reports
Infeasible_Problem_Detected with the speed and envelope rows and the target
violated). A tiny torque scale alone (0.02) is not infeasible: the fish
then swims slowly with a small tail beat.
"""

from __future__ import annotations

import pytest

from symfish.infra.errors import SolverError
from symfish.optimize import build_problem, build_solver, load_scenario, solve_problem
from symfish.optimize.run import run_optimize
from tests.helpers.optimize import write_scenario

NAME = "paper_p2p_slow_servos"


@pytest.fixture(scope="module")
def slow(tmp_path_factory):
    path = write_scenario(tmp_path_factory.mktemp("infeasible"), NAME, ("speed_scale = 1.0", "speed_scale = 0.05"))
    problem = build_problem(load_scenario(path))
    return path, problem, build_solver(problem)


@pytest.fixture(scope="module")
def failure(slow):
    _, problem, solver = slow
    with pytest.raises(SolverError) as exc:
        solve_problem(problem, solver=solver)
    return exc.value


def test_solver_error_names_the_violated_groups(slow, failure):
    _, problem, _ = slow
    assert failure.violations, str(failure)
    names = {g.name for g in problem.groups}
    assert set(failure.violations) <= names
    assert all(amount > 1e-5 for amount in failure.violations.values())
    assert any(n.startswith(("speed ", "envelope ")) for n in failure.violations)  # the servo limit that binds
    assert failure.status  # IPOPT's own status
    text = str(failure)
    for name, amount in failure.violations.items():
        assert f"{name} violated by {amount:.6g}" in text
    assert NAME in text


def test_violations_are_the_solutions_own(slow, failure):
    _, problem, solver = slow
    sol = solve_problem(problem, solver=solver, raise_on_failure=False)
    assert not sol.is_feasible()
    assert sol.violations(1e-5) == pytest.approx(failure.violations, rel=1e-9)
    assert sol.status == failure.status
    for m in sol.margins:
        assert (m.name in failure.violations) == (m.margin < -1e-5)


def test_run_optimize_exports_nothing(slow, tmp_path):
    path, _, _ = slow
    out = tmp_path / "out"
    with pytest.raises(SolverError, match="nothing exported"):
        run_optimize(path, out, starts=1, export=True)
    written = sorted(out.rglob("*")) if out.exists() else []
    assert not [p for p in written if "table" in p.name], written
