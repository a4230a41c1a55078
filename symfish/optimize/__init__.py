"""Waveform-parameter optimisation: scenarios → problems (build) → IPOPT (solve) → checked solutions.

::

    from symfish.optimize import load_scenario, build_problem, solve_problem, check_solution
    problem = build_problem(load_scenario("ocp/paper_p2p.toml"))
    sol = solve_problem(problem)                # SolverError if no feasible optimum
    print(sol.values, sol.active, check_solution(problem, sol).passed)
"""

from symfish.infra.lazy import lazy_exports

__all__ = [
    "CheckReport",
    "GroupMargin",
    "OptimizeReport",
    "Problem",
    "Scenario",
    "Solution",
    "Variable",
    "build_problem",
    "build_solver",
    "check_solution",
    "load_scenario",
    "resimulate",
    "run_optimize",
    "solve_multistart",
    "solve_problem",
    "start_points",
]

__getattr__, __dir__ = lazy_exports(
    __name__,
    {
        "symfish.optimize.check": ("CheckReport", "check_solution", "resimulate"),
        "symfish.optimize.problem": ("build_problem",),
        "symfish.optimize.nlp": ("Problem",),
        "symfish.optimize.run": ("OptimizeReport", "run_optimize"),
        "symfish.optimize.scenario": ("Scenario", "Variable", "load_scenario"),
        "symfish.optimize.solution": ("GroupMargin", "Solution"),
        "symfish.optimize.solve": ("build_solver", "solve_multistart", "solve_problem", "start_points"),
    },
)
