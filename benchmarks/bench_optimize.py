"""Benchmark: IPOPT with exact AD against SLSQP with finite differences and differential evolution.

Issue 5's optimisation Targets on ``ocp/paper_p2p.toml``. All three methods
solve the *same* NLP on the *same* simulator: the single-shooting RK4 rollout
of ``symfish.optimize.build_problem`` (scaled variables, NLP parameters of the
scenario's start). The peers call one compiled function ``fg(z, p) → (f, g)``
generated from ``problem.nlp`` and compiled with the NLP's own flags
(``symfish.optimize.solve.NLP_FLAGS``), so a rollout costs them what it costs
IPOPT; a small cache lets the objective and the constraints at the same ``z``
share one rollout, and a wrapper counts the rollouts.

Start set: ``start_points(problem, 4, seed)`` (the scenario's initial guess —
the paper's coefficients — then a seeded Latin hypercube); every method
starts from each of them.

* ``ipopt`` — the compiled IPOPT solver (L-BFGS, as the scenario says), exact
  AD gradients and constraint Jacobians; evaluations from ``solver.stats()``;
* ``slsqp_fd`` — ``scipy.optimize.minimize(method="SLSQP")``, 2-point finite
  differences for the gradient and the Jacobian (scipy's default step), the
  same bounds, ``lbg ≤ g ≤ ubg`` as one vector inequality (infinite sides
  skipped), ``maxiter = 300``, ``ftol = 1e-10``;
* ``differential_evolution`` — ``scipy.optimize.differential_evolution`` with
  ``constraints=NonlinearConstraint(g, lbg, ubg)`` (scipy's feasibility
  rules), the start as ``x0`` in the population, ``popsize = 15`` (105
  members), ``maxiter = 250``, ``tol = 0`` (runs the full budget),
  ``mutation = (0.5, 1)``, ``recombination = 0.7``, ``seed = start index``,
  ``polish = False`` (polishing would hand the result to a gradient method).

JSON lines (``bench`` field):

* ``machine`` — ``nproc``, ``usable_cores``, ``load_average_1min``,
  ``cpu_model``, ``python``, ``casadi``, ``scipy``, ``numpy``;
* ``build`` — ``problem_s`` (symbolic build), ``first_solver_s`` (generate C
  + compile into a fresh cache), ``cached_solver_s`` (what a later process
  pays: generate C + load the cached library), ``peer_fg_compile_s``,
  ``fg_eval_us`` (one rollout, f and g);
* ``solve`` — ``method``, ``start``, ``wall_s``, evaluations (peers:
  ``rollouts`` = distinct ``fg`` calls, ``diverged`` = how many were
  non-finite; IPOPT: ``n_f``, ``n_g``, ``n_grad_f``, ``n_jac_g`` from its
  stats), ``objective``, ``path_length_m``, ``duration_s``,
  ``max_violation`` (g's units and scaled bounds, 0 = feasible),
  ``feasible`` (≤ 1e-6), ``status``, ``iterations``, ``values`` (SI);
* ``compare`` — per start, each method's objective and wall time,
  ``ipopt_equal_or_better`` per peer (IPOPT feasible and, if the peer is
  feasible, ≤ its objective + 1e-6), ``ipopt_faster`` per peer;
* ``multistart`` — 8 starts through ``solve_multistart`` on the local
  executor (all cores): ``wall_s``, ``target_s`` = 30, ``returned``
  (solutions it returned), ``failures``; each returned solution's f and g
  re-evaluated at its ``z``: ``returned_but_not_feasible`` (non-finite or
  violated — e.g. IPOPT's ``Invalid_Number_Detected`` comes back as a
  "solution" with objective 0), then over the verified ones ``objectives``
  (best first), ``spread``, ``relative_spread``, ``best`` values;
* ``budget`` — the 8-start multistart (wall, best verified objective)
  against each differential-evolution run (wall, objective): which is better
  for its time (information; the per-start targets are below);
* ``target`` — ``name``, ``value``, ``limit``, ``met``.

Run from the repository root: ``.venv/bin/python benchmarks/bench_optimize.py``
(~1 min on 2 shared cores).
"""

from __future__ import annotations

import json
import os
import tempfile
import time
import warnings
from importlib import metadata
from pathlib import Path

os.environ["SYMFISH_CACHE"] = tempfile.mkdtemp(prefix="symfish-bench-opt-")  # cold: the first build compiles

import casadi as ca  # noqa: E402
import numpy as np  # noqa: E402
import scipy  # noqa: E402
from scipy.optimize import Bounds, NonlinearConstraint, differential_evolution, minimize  # noqa: E402

from symfish.compile.cache import build_library, generate_c  # noqa: E402
from symfish.optimize import build_problem, build_solver, load_scenario, solve_multistart, start_points  # noqa: E402
from symfish.optimize.nlpcode import NLP_FLAGS  # noqa: E402
from symfish.optimize.solve import solve_problem  # noqa: E402

SCENARIO = Path(__file__).resolve().parents[1] / "ocp" / "paper_p2p.toml"
N_STARTS, MULTISTART = 4, 8
FEAS_TOL, OBJ_TOL = 1e-6, 1e-6
DIVERGED_F, DIVERGED_G = 1e3, 1e6
DE_SETTINGS = {
    "popsize": 15,
    "maxiter": 250,
    "tol": 0.0,
    "mutation": (0.5, 1.0),
    "recombination": 0.7,
    "polish": False,
    "init": "latinhypercube",
}
SLSQP_OPTIONS = {"maxiter": 300, "ftol": 1e-10}


def emit(**kw: object) -> None:
    print(json.dumps(kw, default=float), flush=True)


def machine_info() -> dict[str, object]:
    """bench_common's machine line (cores, CPU, load, versions) with SciPy's and symfish's versions."""
    from bench_common import machine_info as common

    info = common()
    info["scipy"] = scipy.__version__
    try:
        info["symfish"] = metadata.version("symfish")
    except metadata.PackageNotFoundError:
        info["symfish"] = None
    return info


class Rollouts:
    """``fg(z) → (f, g)`` of the NLP at fixed ``p``, counted, with a small cache shared by f and g.

    Parts of the box make the coarse RK4 rollout diverge (NaN/inf); the peers
    then see ``f = DIVERGED_F`` and every non-finite row of g at
    ``DIVERGED_G`` (violating its upper limit), so scipy's comparisons stay
    meaningful. IPOPT handles NaN itself (it backtracks).
    """

    def __init__(self, fg: ca.Function, p: np.ndarray) -> None:
        self.fg, self.p = fg, p
        self.count, self.diverged, self._cache = 0, 0, {}

    def __call__(self, z: np.ndarray) -> tuple[float, np.ndarray]:
        key = np.asarray(z, dtype=float).tobytes()
        if key not in self._cache:
            self.count += 1
            f, g = self.fg(z, self.p)
            f, g = float(f), np.array(g).ravel()
            if not (np.isfinite(f) and np.isfinite(g).all()):  # a diverged rollout: infeasible and poor
                self.diverged += 1
                f, g = DIVERGED_F, np.where(np.isfinite(g), g, DIVERGED_G)
            if len(self._cache) > 64:
                self._cache.clear()
            self._cache[key] = (f, g)
        return self._cache[key]

    def f(self, z: np.ndarray) -> float:
        return self(z)[0]

    def g(self, z: np.ndarray) -> np.ndarray:
        return self(z)[1]


def peer_function(problem) -> tuple[ca.Function, float]:
    """The NLP's f and g as one compiled function (the NLP's flags), and its compile time."""
    t0 = time.perf_counter()
    fg = ca.Function(
        "bench_fg", [problem.nlp["x"], problem.nlp["p"]], [problem.nlp["f"], problem.nlp["g"]], ["z", "p"], ["f", "g"]
    )
    lib = build_library(generate_c([fg]), "bench_fg", NLP_FLAGS)
    return ca.external("bench_fg", str(lib)), time.perf_counter() - t0


def max_violation(problem, z: np.ndarray, g: np.ndarray) -> float:
    lo, hi = problem.bounds()
    rows = np.concatenate([problem.lbg - g, g - problem.ubg, lo - z, z - hi])
    return float(max(0.0, np.nanmax(rows[np.isfinite(rows)])))


def record(
    problem, method: str, start: int, z: np.ndarray, wall: float, status: str, iterations: int, evaluations: dict
) -> dict:
    p = problem.parameters()
    out = [float(v) for v in problem.functions["objective"](z, p)]
    g = np.array(problem.functions["constraints"](z, p)).ravel()
    viol = max_violation(problem, z, g)
    row = {
        "method": method,
        "start": start,
        "wall_s": round(wall, 3),
        **evaluations,
        "objective": out[0],
        "path_length_m": out[1],
        "duration_s": out[3],
        "max_violation": viol,
        "feasible": viol <= FEAS_TOL,
        "status": status,
        "iterations": iterations,
        "values": problem.values(z),
    }
    emit(bench="solve", **row)
    return row


def run_ipopt(problem, solver, start: int, z0: np.ndarray) -> dict:
    t0 = time.perf_counter()
    sol = solve_problem(problem, z0, solver=solver, raise_on_failure=False)
    wall = time.perf_counter() - t0
    st = solver.stats()
    evals = {
        "n_f": st["n_call_nlp_f"],
        "n_g": st["n_call_nlp_g"],
        "n_grad_f": st["n_call_nlp_grad_f"],
        "n_jac_g": st["n_call_nlp_jac_g"],
    }
    return record(problem, "ipopt", start, sol.z, wall, sol.status, sol.iterations, evals)


def inequality(problem, ro: Rollouts):
    upper, lower = np.isfinite(problem.ubg), np.isfinite(problem.lbg)
    return lambda z: np.concatenate([problem.ubg[upper] - ro.g(z)[upper], ro.g(z)[lower] - problem.lbg[lower]])


def run_slsqp(problem, fg, start: int, z0: np.ndarray) -> dict:
    ro = Rollouts(fg, problem.parameters())
    lo, hi = problem.bounds()
    t0 = time.perf_counter()
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        res = minimize(
            ro.f,
            z0,
            method="SLSQP",
            bounds=Bounds(lo, hi),
            constraints=[{"type": "ineq", "fun": inequality(problem, ro)}],
            options=SLSQP_OPTIONS,
        )
    wall = time.perf_counter() - t0
    return record(
        problem,
        "slsqp_fd",
        start,
        res.x,
        wall,
        res.message,
        int(res.nit),
        {"rollouts": ro.count, "diverged": ro.diverged},
    )


def run_de(problem, fg, start: int, z0: np.ndarray) -> dict:
    ro = Rollouts(fg, problem.parameters())
    lo, hi = problem.bounds()
    t0 = time.perf_counter()
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        res = differential_evolution(
            ro.f,
            Bounds(lo, hi),
            x0=z0,
            seed=start,
            constraints=NonlinearConstraint(ro.g, problem.lbg, problem.ubg),
            **DE_SETTINGS,
        )
    wall = time.perf_counter() - t0
    return record(
        problem,
        "differential_evolution",
        start,
        res.x,
        wall,
        res.message,
        int(res.nit),
        {"rollouts": ro.count, "diverged": ro.diverged},
    )


def compare(start: int, rows: dict[str, dict]) -> dict:
    ip = rows["ipopt"]
    peers = {m: r for m, r in rows.items() if m != "ipopt"}
    better = {
        m: bool(ip["feasible"] and (not r["feasible"] or ip["objective"] <= r["objective"] + OBJ_TOL))
        for m, r in peers.items()
    }
    faster = {m: ip["wall_s"] < r["wall_s"] for m, r in peers.items()}
    line = {
        "start": start,
        **{f"{m}_objective": r["objective"] for m, r in rows.items()},
        **{f"{m}_wall_s": r["wall_s"] for m, r in rows.items()},
        "ipopt_equal_or_better": better,
        "ipopt_faster": faster,
    }
    emit(bench="compare", **line)
    return line


def budget(lines: list[dict], ms: dict) -> None:
    """One 8-start IPOPT multistart against one differential-evolution run: quality for the wall time."""
    de = [(line["differential_evolution_objective"], line["differential_evolution_wall_s"]) for line in lines]
    emit(
        bench="budget",
        ipopt_multistart_wall_s=ms["wall_s"],
        ipopt_multistart_best=ms["best_objective"],
        de_wall_s=[w for _, w in de],
        de_objectives=[o for o, _ in de],
        multistart_equal_or_better_than_de=[bool(ms["best_objective"] <= o + OBJ_TOL) for o, _ in de],
        multistart_faster_than_de=[bool(ms["wall_s"] < w) for _, w in de],
    )


def bench_multistart(problem) -> dict:
    """8 starts on the local executor; every returned solution re-evaluated (f and g) before the spread."""
    t0 = time.perf_counter()
    solutions, failures = solve_multistart(problem, MULTISTART)
    wall = time.perf_counter() - t0
    p = problem.parameters()
    verified, suspect = [], []
    for s in solutions:
        f = float(problem.functions["objective"](s.z, p)[0])
        g = np.array(problem.functions["constraints"](s.z, p)).ravel()
        ok = np.isfinite(f) and np.isfinite(g).all() and max_violation(problem, s.z, g) <= FEAS_TOL
        (verified if ok else suspect).append((f, s))
    obj = sorted(f for f, _ in verified)
    spread = (obj[-1] - obj[0]) if obj else float("nan")
    emit(
        bench="multistart",
        starts=MULTISTART,
        wall_s=round(wall, 2),
        target_s=30.0,
        returned=len(solutions),
        failures=len(failures),
        failure_messages=[f[:160] for f in failures],
        returned_but_not_feasible=[
            {"status": s.status, "reported_objective": s.objective, "objective": f} for f, s in suspect
        ],
        objectives=obj,
        spread=spread,
        relative_spread=spread / obj[0] if obj else float("nan"),
        statuses=[s.status for s in solutions],
        best=min(verified, key=lambda v: v[0])[1].values if obj else None,
    )
    return {"wall_s": wall, "best_objective": obj[0] if obj else float("inf")}


def main() -> None:
    emit(bench="machine", **machine_info())
    t0 = time.perf_counter()
    problem = build_problem(load_scenario(SCENARIO))
    problem_s = time.perf_counter() - t0
    t0 = time.perf_counter()
    solver = build_solver(problem)
    first_s = time.perf_counter() - t0
    t0 = time.perf_counter()
    build_solver(build_problem(load_scenario(SCENARIO)))  # a new problem: what a later process pays
    cached_s = time.perf_counter() - t0 - problem_s
    fg, fg_s = peer_function(problem)
    z0, p = problem.initial(), problem.parameters()
    t0 = time.perf_counter()
    for _ in range(200):
        fg(z0, p)
    emit(
        bench="build",
        problem_s=round(problem_s, 3),
        first_solver_s=round(first_s, 2),
        cached_solver_s=round(cached_s, 3),
        peer_fg_compile_s=round(fg_s, 2),
        fg_eval_us=round((time.perf_counter() - t0) / 200 * 1e6, 1),
        flags=list(NLP_FLAGS),
    )
    starts = start_points(problem, N_STARTS, problem.scenario.seed)
    lines = []
    for i, z in enumerate(starts):
        rows = {
            "ipopt": run_ipopt(problem, solver, i, z),
            "slsqp_fd": run_slsqp(problem, fg, i, z),
            "differential_evolution": run_de(problem, fg, i, z),
        }
        lines.append(compare(i, rows))
    ms = bench_multistart(problem)
    budget(lines, ms)
    targets(lines, first_s, ms["wall_s"])


def targets(lines: list[dict], first_s: float, ms_wall: float) -> None:
    per_start = max(line["ipopt_wall_s"] for line in lines)
    checks = [
        ("per_start_s (slowest IPOPT start, cached solver)", per_start, 5.0),
        ("first_build_s", first_s, 30.0),
        ("multistart_8_s", ms_wall, 30.0),
    ]
    for name, value, limit in checks:
        emit(bench="target", name=name, value=round(value, 3), limit=limit, met=bool(value <= limit))
    for what in ("ipopt_equal_or_better", "ipopt_faster"):
        ok = all(all(line[what].values()) for line in lines)
        emit(bench="target", name=f"{what} (every start, both peers)", value=ok, limit=True, met=ok)


if __name__ == "__main__":
    main()
