"""Waveform-parameter optimisation: scenarios → problems (build) → IPOPT (solve) → checked solutions.

::

    from symfish.optimize import load_scenario, build_problem, solve_problem, check_solution
    problem = build_problem(load_scenario("ocp/paper_p2p.toml"))
    sol = solve_problem(problem)                # SolverError if no feasible optimum
    print(sol.values, sol.active, check_solution(problem, sol).passed)
"""

from symfish.optimize.check import CheckReport, check_solution, resimulate
from symfish.optimize.problem import Problem, build_problem
from symfish.optimize.run import OptimizeReport, run_optimize
from symfish.optimize.scenario import Scenario, Variable, load_scenario
from symfish.optimize.solution import GroupMargin, Solution
from symfish.optimize.solve import build_solver, solve_multistart, solve_problem, start_points

__all__ = [
    "CheckReport", "GroupMargin", "OptimizeReport", "Problem", "Scenario", "Solution", "Variable",
    "build_problem", "build_solver", "check_solution", "load_scenario", "resimulate", "run_optimize",
    "solve_multistart", "solve_problem", "start_points",
]
