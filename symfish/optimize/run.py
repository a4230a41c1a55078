"""``symfish optimize``: solve a scenario from many starts, check, report, plot, export.

:func:`run_optimize` is the whole job behind the CLI verb: load and build the
scenario, multistart IPOPT through an executor, pick the best feasible
optimum that passes its 1 ms re-simulation check (:mod:`symfish.optimize.secure`:
the best, re-solved with its violated servo rows tightened, or the next start),
re-simulate it from every extra start heading, compare
with the scenario's initial guess (the paper's coefficients for
``paper_p2p``) on the same objective, write ``result.json`` and plots, and
with ``export=True`` the setpoint tables of the optimal gait. The report
carries the optimum's sensitivity to each hydrodynamic coefficient
(:mod:`symfish.optimize.sensitivity`, ``∂J*/∂c`` by AD), so a user sees which
coefficient of the water model matters — the ones worth calibrating
(``symfish identify``) before trusting the optimum.
"""

from __future__ import annotations

import json
from dataclasses import dataclass, field, replace
from pathlib import Path

import matplotlib.pyplot as plt
import numpy as np

from symfish.export.atomic import atomic_write_text
from symfish.export.gait_tables import FreeSwimCheck, gait_table, playable_formats, write_tables
from symfish.gait.checked import GaitOptions
from symfish.infra.errors import SolverError
from symfish.infra.executor import get_executor
from symfish.infra.labelled import write_netcdf
from symfish.infra.plots import save
from symfish.optimize.check import CheckReport, limit_use, resimulate
from symfish.optimize.nlp import Problem
from symfish.optimize.problem import build_problem
from symfish.optimize.scenario import load_scenario
from symfish.optimize.secure import Attempt, secure_optimum
from symfish.optimize.sensitivity import Sensitivity, coefficient_sensitivity
from symfish.optimize.solution import Solution
from symfish.optimize.solve import bound_resolver, build_solver, diverged_starts, solve_starts, split_starts
from symfish.optimize.starts import multistart_dataset
from symfish.swim.control import target_distance
from symfish.swim.metrics import path_length
from symfish.waves import get_family, make_wave

__all__ = ["OptimizeReport", "run_optimize", "baseline_path", "heading_check"]


@dataclass(frozen=True)
class OptimizeReport:
    """Everything one optimisation run produced (SI units; files written)."""

    problem: Problem
    best: Solution
    solutions: list[Solution]
    failures: list[str]
    check: CheckReport
    heading_checks: dict[float, float]
    baseline_path_m: float | None
    files: list[Path] = field(default_factory=list)
    starts: list = field(default_factory=list, repr=False)  #: every start (z0, heading, Solution | error)

    def to_dataset(self, command: str | None = None):
        """Every start of the multistart as an xarray Dataset (:func:`symfish.optimize.starts.multistart_dataset`)."""
        return multistart_dataset(self.problem, self.starts, command)

    diverged_starts: int = 0  #: starts whose IPOPT iterations met a non-finite (diverging) rollout
    sensitivity: Sensitivity | None = None  #: ∂J*/∂c of the best optimum
    export_refused: str | None = None  #: why ``export=True`` wrote no tables (the check failed), else None
    #: every optimum checked on the way to ``best`` (:func:`symfish.optimize.secure.secure_optimum`)
    attempts: tuple[Attempt, ...] = ()

    @property
    def n_starts(self) -> int:
        """Starts solved (feasible or not)."""
        return len(self.solutions) + len(self.failures)

    def heading_misses(self) -> dict[float, float]:
        """The extra start headings whose closest approach misses the target tolerance (m)."""
        tol = self.problem.scenario.target_tolerance_m
        return {h: d for h, d in self.heading_checks.items() if d > tol}


def baseline_path(problem: Problem, max_s: float = 20.0) -> tuple[float | None, np.ndarray]:
    """Path length (m) of the initial guess swimming to the target: fine re-simulation,
    stopped at the closest approach, closed with the straight segment left."""
    sc = problem.scenario
    z0 = problem.initial()
    guess = Solution(
        sc.name,
        problem.values(z0),
        tuple(float(w) for w in np.array(problem.functions["wave_params"](z0)).ravel()),
        np.nan,
        {"duration": max_s, "path_length": np.nan},
        "initial guess",
        False,
        0,
        0.0,
        (),
        z=z0,
    )
    res = resimulate(problem, guess, 1e-3, duration_s=max_s)
    if sc.target_m is None:
        return None, res.com
    d = target_distance(res.com, sc.target_m)
    i = int(np.argmin(d))
    return path_length(res.com[: i + 1]) + float(d[i]), res.com[: i + 1]


def _plots(report: OptimizeReport, out: Path, before: np.ndarray) -> list[Path]:
    sc, prob = report.problem.scenario, report.problem
    after = resimulate(prob, report.best)
    views = [(1, "y (m)", "top view")] if prob.dims == 3 else [(1, "y (m)", "")]
    views += [(2, "z (m, up)", "side view")] if prob.dims == 3 else []
    fig, axes = plt.subplots(1, len(views), figsize=(6 * len(views), 5), squeeze=False)
    for ax, (j, ylabel, view) in zip(axes[0], views, strict=True):
        ax.plot(before[:, 0], before[:, j], "--", label=f"initial guess ({report.baseline_path_m or 0:.4f} m)")
        ax.plot(after.com[:, 0], after.com[:, j], "-", label=f"optimum ({report.check.path_length_m:.4f} m)")
        if sc.target_m:
            ax.plot(
                [sc.start_m[0], sc.target_m[0]], [sc.start_m[j], sc.target_m[j]], ":k", lw=0.8, label="straight line"
            )
            ax.plot([sc.target_m[0]], [sc.target_m[j]], "r*", ms=10)
        ax.set_aspect("equal")
        ax.set(xlabel="x (m)", ylabel=ylabel, title=f"{sc.name}: centre-of-mass path" + (f", {view}" if view else ""))
        ax.legend(fontsize=8)
    paths = [save(fig, out / "trajectory.png")]
    fig, axes = plt.subplots(sc.model.n_joints, 1, figsize=(7, 2.2 * sc.model.n_joints), sharex=True)
    use = limit_use(prob, after)
    label = "|τ|/τ_stall + |q̇|/ω_noload" if sc.envelope == "torque-speed" else "max(|τ|/τ_limit, |q̇|/ω_noload)"
    for j, (axj, joint) in enumerate(zip(np.atleast_1d(axes), sc.model.joints, strict=True)):
        axj.plot(after.t, use[:, j], label=label)
        axj.axhline(1.0, color="r", lw=1, label="servo limit")
        axj.set(ylabel=joint.name)
        axj.legend(fontsize=7, loc="lower right")
    np.atleast_1d(axes)[-1].set_xlabel("t (s)")
    fig.suptitle(f"servo {sc.envelope} limit use at the optimum (1 ms re-simulation)")
    paths.append(save(fig, out / "envelope.png"))
    return paths


def run_optimize(
    scenario_path: str | Path,
    out_dir: str | Path,
    *,
    starts: int | None = None,
    scheduler: str | None = None,
    export: bool = False,
    verbose: bool = False,
    formats: tuple[str, ...] = (),
    command: str | None = None,
) -> OptimizeReport:
    """Solve ``scenario_path`` (multistart), verify, and write the results into ``out_dir``.

    ``formats`` containing ``"nc"`` also writes ``multistart.nc`` (every start,
    :meth:`OptimizeReport.to_dataset`).

    A run that fails leaves no empty ``out_dir`` behind (a folder that existed stays).
    """
    sc = load_scenario(scenario_path)
    out = Path(out_dir)
    created = not out.exists()
    out.mkdir(parents=True, exist_ok=True)  # an unusable folder fails now, not after the solve
    try:
        return _solve_and_write(sc, out, starts, scheduler, export, verbose, formats, command)
    except BaseException:
        if created and out.is_dir() and not any(out.iterdir()):
            out.rmdir()  # no empty folder left behind by a failed run
        raise


def _solve_and_write(
    sc,
    out: Path,
    starts: int | None,
    scheduler: str | None,
    export: bool,
    verbose: bool,
    formats: tuple[str, ...],
    command: str | None,
) -> OptimizeReport:
    problem = build_problem(sc)
    build_solver(problem, verbose)
    executor = get_executor(scheduler) if scheduler else None
    runs = solve_starts(problem, starts, executor=executor)
    solutions, failures = split_starts(problem, runs)
    diverged = diverged_starts(solutions, failures)
    if not solutions:
        n = len(failures)
        hit = f"; {diverged} of {n} hit a diverging rollout" if diverged else ""
        raise SolverError(
            f"{sc.name}: none of the {n} starts reached a feasible optimum{hit}; nothing exported",
            status="; ".join(sorted({f.removeprefix(f"{sc.name}: ") for f in failures}))[:500],
        )
    index = {id(r): i for i, (_z, _h, r) in enumerate(runs)}
    labels = [f"start {index.get(id(s), '?')}" for s in solutions]
    secured = secure_optimum(problem, solutions, labels, resolve=bound_resolver(problem))
    best, check = secured.solution, secured.check
    headings = (
        {h: heading_check(problem, best, h) for h in sc.start_headings_rad[1:]} if sc.target_m is not None else {}
    )
    base, before = baseline_path(problem) if sc.kind == "point-to-point" else (None, np.zeros((1, 2)))
    report = OptimizeReport(
        problem,
        best,
        solutions,
        failures,
        check,
        headings,
        base,
        starts=runs,
        diverged_starts=diverged,
        sensitivity=coefficient_sensitivity(problem, best),
        attempts=secured.attempts,
    )
    files = _plots(report, out, before)
    doc = {
        "best": best.to_dict(),
        "check": check.__dict__,
        "baseline_path_m": base,
        "spread": [s.objective for s in solutions],
        "failures": failures,
        "diverged_starts": diverged,
        "checked": [a.line() for a in secured.attempts],
        "bounds": {g.name: float((best.ubg if best.ubg is not None else problem.ubg)[g.start]) for g in problem.groups},
        "coefficient_sensitivity": report.sensitivity.to_dict(),
        "heading_closest_approach_m": {str(h): d for h, d in headings.items()},
    }
    files.append(atomic_write_text(out / "result.json", json.dumps(doc, indent=1, sort_keys=True, default=float)))
    if "nc" in formats:
        files.append(write_netcdf(report.to_dataset(command), out / "multistart.nc"))
    report.files.extend(files)
    if export and not check.passed:  # the report, its files and the reason survive; no table is written
        return replace(
            report,
            export_refused=f"{sc.name}: the optimum fails its re-simulation check; "
            "nothing exported: " + "; ".join(check.notes),
        )
    if export:
        report.files.extend(_export(problem, best, check, out))
    return report


def heading_check(problem: Problem, sol: Solution, heading_rad: float) -> float:
    """Closest approach (m) to the target of the optimal gait started at another heading.

    The steering must still bring the fish to the target: the swim runs for
    1.5 × the optimal duration from ``heading_rad`` with the optimum's wave and gain.
    """
    moved = replace(sol, start={"heading_rad": heading_rad})
    res = resimulate(problem, moved, 1e-3, duration_s=1.5 * sol.metrics["duration"])
    return float(np.min(target_distance(res.com, problem.scenario.target_m)))


def _export(problem: Problem, best: Solution, check: CheckReport, out: Path) -> list[Path]:
    """Tables of the optimal gait by :func:`symfish.export.gait_table`, one period at 50 Hz.

    The joint motion is the optimiser's own (the chord fit, ``method="chord"``);
    the governing servo check is the free-swimming 1 ms re-simulation
    (:func:`symfish.optimize.check.check_solution`), the tethered check is recorded beside it, and
    every setpoint is checked against its pulse limits. A failed check exports
    nothing.
    """
    sc = problem.scenario
    if not check.passed:
        raise SolverError(
            f"{sc.name}: the optimum fails its re-simulation check; nothing exported: " + "; ".join(check.notes)
        )
    params = dict(zip(_param_names(sc.wave), best.wave_params, strict=True))
    if get_family(sc.wave).frequency is None:
        raise SolverError(
            f"{sc.name}: wave {sc.wave!r} has no tail-beat frequency (role 'frequency'); a table must loop"
        )
    wave = make_wave(sc.wave, L=sc.model.body_length_m, **params)
    swim = FreeSwimCheck(
        True,
        f"free-swimming 1 ms re-simulation, peak {sc.envelope} limit use "
        + ", ".join(f"{u:.3f}" for u in check.envelope_use),
    )
    gt = gait_table(
        sc.model,
        wave,
        options=GaitOptions(method="chord", envelope=sc.envelope),
        free_swim=swim,
        metadata={"scenario": sc.name},
    )
    return write_tables(gt.table, out, f"{sc.name}_table", playable_formats(gt.table)[0])


def _param_names(family: str) -> tuple[str, ...]:
    return get_family(family).param_names
