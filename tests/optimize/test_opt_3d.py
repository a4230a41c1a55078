"""The 3-D scenario ocp/paper_p2p_3d.toml: loads, builds, solves near its optimum, passes the 1 ms check.

The full solve from the paper's coefficients (one start, interpreted) took 86
IPOPT iterations and 64 s on 2 shared cores: too long for the suite, so the test
starts from a point near that optimum (a coarse copy of the scenario) and
proves convergence, feasibility and the independent 1 ms re-simulation.
"""

from __future__ import annotations

import re

import numpy as np
import pytest

from symfish.infra.errors import ScenarioError
from symfish.optimize import build_problem, build_solver, load_scenario, solve_problem
from symfish.optimize.check import check_solution
from tests.helpers.optimize import OCP, scenario_text

SCENARIO = OCP / "paper_p2p_3d.toml"
#: the optimum of the full solve, rounded, as the test's initial guess (SI)
NEAR = {"c1": 0.007, "c2": 0.099, "c3": 0.99, "k": 5.1, "f": 1.3, "gain": 1.9, "tail_beats": 4.0}


def _near_copy(folder):
    text = scenario_text(('name = "paper_p2p_3d"', 'name = "paper_p2p_3d_near"'), source=SCENARIO)
    for name, value in NEAR.items():
        text, n = re.subn(rf"(?m)^({name} = {{.*initial = )[^,]+,", rf"\g<1>{value},", text)
        assert n == 1, name
    path = folder / "paper_p2p_3d_near.toml"
    path.write_text(text, encoding="utf-8")
    return path


def test_the_3d_scenario_has_3d_points():
    sc = load_scenario(SCENARIO)
    assert sc.model.base == "6dof" and len(sc.start_m) == 3 and sc.target_m == (0.9, 0.3, -0.05)
    problem = build_problem(sc)
    assert problem.n_pose == 7 and problem.parameters()[:7].tolist() == [0.5, 0.0297, 0.0, 0.0, 0.9, 0.3, -0.05]


def test_solves_near_its_optimum_and_passes_the_1ms_check(tmp_path):
    problem = build_problem(load_scenario(_near_copy(tmp_path)))
    sol = solve_problem(problem, solver=build_solver(problem))
    assert sol.success and sol.is_feasible(1e-5)
    straight = float(np.linalg.norm(np.subtract((0.9, 0.3, -0.05), (0.5, 0.0297, 0.0))))
    assert straight < sol.metrics["path_length"] < 1.2 * straight
    check = check_solution(problem, sol)  # the plain simulator at 1 ms (interpreted on a 6-DOF base)
    assert check.passed, check.notes
    assert check.end_error_m <= problem.scenario.target_tolerance_m + 0.01
    assert max(check.envelope_use) <= 1.0


def test_a_3d_point_on_a_planar_fish_is_refused(tmp_path):
    path = tmp_path / "flat.toml"
    path.write_text(scenario_text(("position_m = [0.9, 0.3]", "position_m = [0.9, 0.3, -0.1]")), encoding="utf-8")
    with pytest.raises(ScenarioError, match=r"target\.position_m.*planar fish swims in the plane"):
        load_scenario(path)
