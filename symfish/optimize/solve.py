"""Solve a built problem with IPOPT (exact CasADi derivatives), once or from many starts.

:func:`build_solver` creates the IPOPT ``nlpsol`` of a :class:`Problem`,
generates its C (objective, constraints, their exact gradient and Jacobian,
and the Lagrangian's Hessian when the scenario asks for ``hessian = "exact"``),
compiles it once into the symfish cache (keyed by the SHA-256 of the source)
and loads it: later runs, and every worker of a multistart, skip the build.
:func:`solve_problem` runs one start; :func:`solve_multistart` runs several through
an executor (local processes by default; Dask when given a client).
"""

from __future__ import annotations

import contextlib
import io
import threading
import time
from collections.abc import Callable, Iterator

import casadi as ca
import numpy as np

from symfish.infra.caches import Memo
from symfish.infra.errors import SolverError, SymfishError
from symfish.infra.executor import get_executor
from symfish.optimize.nlp import Problem
from symfish.optimize.nlpcode import nlp_library, oracle
from symfish.optimize.problem import build_problem
from symfish.optimize.scenario import load_scenario
from symfish.optimize.solution import GroupMargin, Solution

__all__ = [
    "bound_resolver",
    "build_solver",
    "solve_problem",
    "solve_multistart",
    "solve_starts",
    "split_starts",
    "start_points",
    "margins",
    "diverged_starts",
    "DIVERGED",
]

#: the words a failed start's message carries when its rollout diverged (counted by the report)
DIVERGED = "hit a diverging rollout"
_LOCK = threading.Lock()
#: per (problem, verbose, compiled); the entry keeps its problem, so the id is not reused
_SOLVERS: Memo[tuple[Problem, ca.Function]] = Memo("IPOPT solvers", 4)
LBFGS_HISTORY = 20  #: L-BFGS pairs kept: 20 halves the iterations of IPOPT's default 6 here


@contextlib.contextmanager
def _quiet(verbose: bool) -> Iterator[io.StringIO | None]:
    """Keep CasADi's evaluation warnings ("NaN detected ...") off the terminal, for counting.

    CasADi prints them through Python's ``sys.stdout``/``sys.stderr``; IPOPT's
    own output is already off (``print_level`` 0, ``sb``). ``verbose`` leaves
    everything on the terminal.
    """
    if verbose:
        yield None
        return
    log = io.StringIO()
    with contextlib.redirect_stdout(log), contextlib.redirect_stderr(log):
        yield log


#: IPOPT options of a warm start from a converged primal–dual point (the same local optimum is tracked)
WARM_OPTIONS = {
    "ipopt.warm_start_init_point": "yes",
    "ipopt.mu_init": 1e-8,
    "ipopt.warm_start_bound_push": 1e-9,
    "ipopt.warm_start_slack_bound_push": 1e-9,
    "ipopt.warm_start_mult_bound_push": 1e-9,
}


def _options(problem: Problem, verbose: bool, warm: bool = False) -> dict:
    sc = problem.scenario
    return (WARM_OPTIONS if warm else {}) | {
        "ipopt.print_level": 5 if verbose else 0,
        "print_time": verbose,
        "ipopt.sb": "yes",
        "ipopt.max_iter": sc.max_iter,
        "ipopt.tol": sc.tol,
        "ipopt.acceptable_tol": max(sc.tol * 100, 1e-4),
        "ipopt.hessian_approximation": sc.hessian,
        "ipopt.limited_memory_max_history": LBFGS_HISTORY,
        "error_on_fail": False,
    }


def build_solver(
    problem: Problem, verbose: bool = False, compiled: bool | None = None, warm: bool = False
) -> ca.Function:
    """The IPOPT solver of ``problem``, from compiled C (cached on disk) unless ``compiled=False``.

    ``warm``: the same compiled functions with IPOPT's warm-start options
    (:data:`WARM_OPTIONS`), for :func:`solve_problem`'s ``warm_from``.
    The default ``compiled`` compiles a planar fish's NLP and interprets a 6-DOF
    fish's (CasADi's VM): one start of ``paper_p2p_3d`` solved interpreted in 64 s
    (86 iterations, 2 shared cores at load ≈ 6), while the C of one 6-DOF swim
    alone takes ~15–40 s to build (the NLP's C, with its derivatives, was not timed).
    """
    compiled = problem.system.n_base == 3 if compiled is None else compiled
    return _SOLVERS.get(
        (id(problem), verbose, compiled, warm), lambda: (problem, _build_solver(problem, verbose, compiled, warm))
    )[1]


def _build_solver(problem: Problem, verbose: bool, compiled: bool, warm: bool = False) -> ca.Function:
    opts = _options(problem, verbose, warm)
    nlp = oracle(problem)
    solver = ca.nlpsol("symfish_nlp", "ipopt", nlp, opts)
    if compiled:
        with _LOCK:
            library = nlp_library(problem, solver, nlp)
        solver = ca.nlpsol("symfish_nlp", "ipopt", str(library), opts)
    return solver


def margins(
    problem: Problem, g: np.ndarray, peaks: np.ndarray, ubg: np.ndarray | None = None
) -> tuple[GroupMargin, ...]:
    """What is left of every limit: ``ubg − g`` of its row (``ubg`` default the problem's), and the
    exact peak over its nodes."""
    ubg = problem.ubg if ubg is None else ubg
    return tuple(
        GroupMargin(grp.name, float(ubg[grp.start] - g[grp.start]), float(peaks[i]))
        for i, grp in enumerate(problem.groups)
    )


def start_points(problem: Problem, count: int, seed: int = 0) -> np.ndarray:
    """``count`` scaled start points: the scenario's guess, then a seeded Latin hypercube."""
    lo, hi = problem.bounds()
    rng = np.random.default_rng(seed)
    pts = [problem.initial()]
    m = count - 1
    if m > 0:
        strata = (rng.permuted(np.tile(np.arange(m), (len(lo), 1)), axis=1).T + rng.random((m, len(lo)))) / m
        inner_lo, inner_hi = lo + 0.05 * (hi - lo), hi - 0.05 * (hi - lo)
        pts.extend(inner_lo + strata * (inner_hi - inner_lo))
    return np.array(pts[:count])


def solve_problem(
    problem: Problem,
    z0: np.ndarray | None = None,
    *,
    heading_rad: float | None = None,
    verbose: bool = False,
    solver: ca.Function | None = None,
    raise_on_failure: bool = True,
    coefficients: np.ndarray | list[float] | None = None,
    warm_from: Solution | None = None,
    ubg: np.ndarray | None = None,
) -> Solution:
    """Solve from ``z0`` (scaled; default the scenario's guess); SolverError if infeasible.

    ``coefficients``: the hydrodynamic coefficients (``problem.coefficient_names``
    order; default the model file's) — the same compiled solver serves every value.
    ``warm_from``: start from that optimum's primal–dual point with IPOPT's warm
    start (``z0`` and ``solver`` are then ignored), so a small change of the
    coefficients or the start heading follows the same local optimum instead of
    searching afresh.
    ``ubg``: upper bounds of the constraint rows (default ``problem.ubg``), e.g. a servo-limit
    row tightened after a failed re-simulation (:mod:`symfish.optimize.secure`); the same
    compiled solver serves every bound.
    """
    ubg = problem.ubg if ubg is None else np.asarray(ubg, dtype=float)
    warm = {}
    if warm_from is not None:
        solver, z0 = build_solver(problem, verbose, warm=True), warm_from.z
        warm = {"lam_x0": warm_from.lam_x, "lam_g0": warm_from.lam_g}
    solver = solver or build_solver(problem, verbose)
    lo, hi = problem.bounds()
    z0 = problem.initial() if z0 is None else np.clip(np.asarray(z0, dtype=float), lo, hi)
    par = problem.parameters(heading_rad, coefficients)
    t0 = time.perf_counter()
    with _quiet(verbose) as log:
        res = solver(
            x0=z0, lbx=lo, ubx=hi, lbg=problem.lbg, ubg=ubg, p=par, **{k: v for k, v in warm.items() if v is not None}
        )
    wall = time.perf_counter() - t0
    nan_evaluations = log.getvalue().count("NaN detected") if log is not None else 0
    stats = solver.stats()
    z = np.array(res["x"]).ravel()
    # Re-evaluate at the returned point: after a non-finite rollout IPOPT stops
    # (Invalid_Number_Detected) and CasADi hands back f = g = 0, which must not
    # look like a feasible optimum.
    g = np.array(problem.functions["constraints"](z, par)).ravel()
    peaks = np.array(problem.functions["peaks"](z, par)).ravel()
    obj = problem.functions["objective"](z, par)
    names = problem.functions["objective"].name_out()
    metrics = {n: float(v) for n, v in zip(names[1:], obj[1:], strict=True)}
    sol = Solution(
        scenario=problem.scenario.name,
        values=problem.values(z),
        wave_params=tuple(float(w) for w in np.array(problem.functions["wave_params"](z)).ravel()),
        objective=float(obj[0]),
        metrics=metrics,
        status=str(stats["return_status"]),
        success=bool(stats["success"]),
        iterations=int(stats["iter_count"]),
        wall_s=wall,
        margins=margins(problem, g, peaks, ubg),
        ubg=ubg,
        start={"heading_rad": float(par[problem.dims])},
        z=z,
        nan_evaluations=nan_evaluations,
        lam_g=np.array(res["lam_g"]).ravel(),
        lam_x=np.array(res["lam_x"]).ravel(),
        coefficients=tuple(float(c) for c in par[problem.n_pose :]),
    )
    if raise_on_failure and not sol.is_feasible(1e-5):
        hit = f" ({DIVERGED})" if nan_evaluations else ""
        raise SolverError(
            f"{problem.scenario.name}: no feasible optimum found from this start{hit}",
            status=sol.status,
            violations=sol.violations(1e-5),
        )
    return sol


_ACTIVE: Memo[tuple[Problem, ca.Function]] = Memo("multistart problems", 4)  #: per scenario path


def _solve_item(item: tuple[str, np.ndarray, float]) -> Solution | str:
    """Worker: solve one start of the scenario at ``path`` (reuses a forked parent's solver)."""
    path, z0, heading = item

    def build() -> tuple[Problem, ca.Function]:
        problem = build_problem(load_scenario(path))
        return problem, build_solver(problem)

    t0 = time.perf_counter()
    try:  # one start's failure is its own row: it never loses the other starts
        problem, solver = _ACTIVE.get(path, build)
        return solve_problem(problem, z0, heading_rad=heading, solver=solver, raise_on_failure=False)
    except SolverError as exc:
        return f"{exc} (after {time.perf_counter() - t0:.1f} s)"
    except (SymfishError, RuntimeError, ArithmeticError, ValueError) as exc:
        return f"{type(exc).__name__}: {exc} (after {time.perf_counter() - t0:.1f} s)"


def solve_starts(
    problem: Problem,
    count: int | None = None,
    *,
    seed: int | None = None,
    executor=None,
    headings: list[float] | None = None,
) -> list[tuple[np.ndarray, float, Solution | str]]:
    """Every start in order: (scaled start point, heading rad, its Solution — feasible or not — or an error).

    ``executor`` is any :mod:`symfish.infra.executor` executor (local processes by
    default, forked so they reuse the compiled solver; Dask with a scheduler).
    """
    sc = problem.scenario
    starts = start_points(problem, count or sc.multistart, sc.seed if seed is None else seed)
    headings = list(headings) if headings is not None else [sc.start_heading_rad]
    _ACTIVE.put(sc.path, (problem, build_solver(problem)))
    items = [(sc.path, z0, h) for h in headings for z0 in starts]
    results = (executor or get_executor(None)).map(_solve_item, items)
    return [(z0, h, r) for (_, z0, h), r in zip(items, results, strict=True)]


def split_starts(
    problem: Problem, runs: list[tuple[np.ndarray, float, Solution | str]], tol: float = 1e-5
) -> tuple[list[Solution], list[str]]:
    """(feasible solutions best first, one message per start without a feasible optimum)."""
    good, failures = [], []
    for _z0, _h, r in runs:
        if isinstance(r, Solution) and r.is_feasible(tol):
            good.append(r)
        elif isinstance(r, Solution):
            hit = f" ({DIVERGED})" if r.nan_evaluations else ""
            failures.append(
                str(
                    SolverError(
                        f"{problem.scenario.name}: no feasible optimum found from this start{hit}",
                        status=r.status,
                        violations=r.violations(tol),
                    )
                )
            )
        else:
            failures.append(r)
    return sorted(good, key=lambda s: s.objective), failures


def solve_multistart(
    problem: Problem,
    count: int | None = None,
    *,
    seed: int | None = None,
    executor=None,
    headings: list[float] | None = None,
) -> tuple[list[Solution], list[str]]:
    """Solve from ``count`` starts (× each start heading); return (feasible solutions best first, failures)."""
    return split_starts(problem, solve_starts(problem, count, seed=seed, executor=executor, headings=headings))


def diverged_starts(solutions: list[Solution], failures: list[str]) -> int:
    """How many starts met a non-finite (diverging) rollout on the way, solved or not."""
    return sum(s.nan_evaluations > 0 for s in solutions) + sum(DIVERGED in f for f in failures)


def bound_resolver(problem: Problem) -> Callable[[Solution, np.ndarray], Solution]:
    """A re-solve of ``problem`` from a solution with new constraint upper bounds (scaled rows),
    warm-started at it, on the problem's solver (built on the first call); failures are returned, not raised."""
    solver: list = []

    def resolve(sol: Solution, ubg: np.ndarray) -> Solution:
        solver[:] = solver or [build_solver(problem)]
        return solve_problem(
            problem,
            sol.z,
            heading_rad=sol.start.get("heading_rad"),
            solver=solver[0],
            coefficients=sol.coefficients or None,
            ubg=ubg,
            raise_on_failure=False,
        )

    return resolve
