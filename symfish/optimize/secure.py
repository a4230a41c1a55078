"""Choose an optimum that passes its 1 ms re-simulation check.

The NLP bounds every servo-limit row at ``1 − limits.margin`` over the coarse
RK4 nodes; between the nodes the fine swim can peak higher (taper5_p2p's best
start: 0.944 on the nodes, 1.005 in the 1 ms re-simulation at t = 0.370 s).
:func:`secure_optimum` checks the multistart's feasible optima best first and
returns the best one that passes. When the best fails on servo limits only,
it first lowers the bound of each violated row by the excess the fine swim
measured (plus :data:`PAD`) and re-solves from that optimum, up to
:data:`ROUNDS` times: the tightened optimum stays near the best one, where
another start may be far worse. Every attempt is recorded
(:class:`Attempt`), so the report says what was tried and what passed.

The re-solve itself is the caller's (:data:`Resolve`; the optimiser passes
:func:`symfish.optimize.solve.bound_resolver`), so this policy is apart from the
solver it drives.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass

import numpy as np

from symfish.optimize.check import CheckReport, check_solution, limit_use, resimulate
from symfish.optimize.nlp import Problem
from symfish.optimize.solution import Solution

__all__ = ["Attempt", "Secured", "Resolve", "secure_optimum", "fine_row_peaks", "tightened_bounds", "ROUNDS", "PAD"]

ROUNDS = 3  #: at most this many tightened re-solves of the best optimum
PAD = 0.01  #: a violated row's bound is lowered by the fine swim's excess plus this (fraction of the limit)
FEAS_TOL = 1e-5  #: a re-solve counts when every row holds within this

#: re-solve from a solution with new constraint upper bounds ``ubg`` (scaled rows), warm-started there
Resolve = Callable[[Solution, np.ndarray], Solution]


@dataclass(frozen=True)
class Attempt:
    """One optimum checked: where it came from, its objective and the check's verdict."""

    label: str
    objective: float
    passed: bool
    peak_use: float  #: the fine swim's largest servo limit use (1 = the limit)
    notes: tuple[str, ...]  #: the check's failures (empty when it passed)

    def line(self) -> str:
        """One readable line: label, objective, verdict."""
        verdict = "passed" if self.passed else "failed: " + "; ".join(self.notes)
        return f"{self.label}: objective {self.objective:.5f}, peak limit use {self.peak_use:.3f}, {verdict}"


@dataclass(frozen=True)
class Secured:
    """The optimum chosen (the best that passed, else the best found), its check, every attempt."""

    solution: Solution
    check: CheckReport
    attempts: tuple[Attempt, ...]


def fine_row_peaks(problem: Problem, res) -> dict[str, float]:
    """Each servo-limit row's value in the fine swim ``res``, in the row's units (1 = the limit).

    ``envelope J``: the peak of ``|τ|/τ_max + |q̇|/ω_max``; ``torque J`` and
    ``speed J`` (``envelope = "flat"``): the peaks of each ratio alone.
    """
    sc, out = problem.scenario, {}
    use = limit_use(problem, res)
    tau, dq = np.abs(res.tau), np.abs(res.dq[:, problem.system.n_base :])
    for j, joint in enumerate(sc.model.joints):
        s = joint.servo
        if sc.envelope == "torque-speed":
            out[f"envelope {joint.name}"] = float(use[:, j].max())
        else:
            out[f"torque {joint.name}"] = float(
                tau[:, j].max() / (sc.torque_scale * s.torque_limit_fraction * s.stall_torque_N_m)
            )
            out[f"speed {joint.name}"] = float(dq[:, j].max() / (sc.speed_scale * s.no_load_speed_rad_s))
    return out


def tightened_bounds(problem: Problem, ubg: np.ndarray, fine: dict[str, float], pad: float = PAD) -> np.ndarray:
    """``ubg`` with every row whose fine peak exceeds 1 lowered by that excess plus ``pad``."""
    new = np.array(ubg, dtype=float)
    for grp in problem.groups:
        excess = fine.get(grp.name, 0.0) - 1.0
        if excess > 0:
            new[grp.start : grp.stop] -= excess + pad
    return new


def _attempt(label: str, sol: Solution, check: CheckReport) -> Attempt:
    return Attempt(label, sol.objective, check.passed, max(check.envelope_use, default=0.0), check.notes)


def _servo_only(problem: Problem, sol: Solution, check: CheckReport) -> bool:
    """True when the check failed on servo limits alone (tightening a row can fix it)."""
    return not check.passed and all(n.startswith("servo limit") for n in check.notes)


def _tighten(
    problem: Problem,
    best: Solution,
    label: str,
    rounds: int,
    attempts: list[Attempt],
    resolve: Resolve,
) -> tuple[Solution, CheckReport] | None:
    """Re-solve ``best`` with its violated rows tightened until the check passes (or ``rounds`` run out)."""
    sol, ubg = best, best.ubg if best.ubg is not None else problem.ubg
    for k in range(1, rounds + 1):
        ubg = tightened_bounds(problem, ubg, fine_row_peaks(problem, resimulate(problem, sol)))
        sol = resolve(sol, ubg)
        if not sol.is_feasible(FEAS_TOL):
            attempts.append(
                Attempt(
                    f"{label}, tightened round {k}",
                    sol.objective,
                    False,
                    np.nan,
                    (f"re-solve infeasible ({sol.status})",),
                )
            )
            return None
        check = check_solution(problem, sol)
        attempts.append(_attempt(f"{label}, tightened round {k}", sol, check))
        if check.passed:
            return sol, check
        if not _servo_only(problem, sol, check):
            return None
    return None


def secure_optimum(
    problem: Problem,
    solutions: list[Solution],
    labels: list[str] | None = None,
    rounds: int = ROUNDS,
    resolve: Resolve | None = None,
) -> Secured:
    """The best of ``solutions`` (feasible, best first) whose 1 ms re-simulation passes its check.

    The best is checked first; if it fails on servo limits only it is
    re-solved by ``resolve`` with the violated rows tightened (:func:`tightened_bounds`) up
    to ``rounds`` times (none without ``resolve``). Then the other optima are checked best first, only
    those better than what already passed. The result is the passing optimum
    of least objective; if none passes, the best optimum with its failed check.
    """
    labels = labels or [f"start {i}" for i in range(len(solutions))]
    attempts: list[Attempt] = []
    passing: list[tuple[Solution, CheckReport]] = []
    first = check_solution(problem, solutions[0])
    attempts.append(_attempt(labels[0], solutions[0], first))
    if first.passed:
        return Secured(solutions[0], first, tuple(attempts))
    if rounds and resolve is not None and _servo_only(problem, solutions[0], first):
        found = _tighten(problem, solutions[0], labels[0], rounds, attempts, resolve)
        passing += [found] if found else []
    for sol, label in zip(solutions[1:], labels[1:], strict=False):
        if passing and sol.objective >= passing[0][0].objective:
            break
        check = check_solution(problem, sol)
        attempts.append(_attempt(label, sol, check))
        if check.passed:
            passing.append((sol, check))
            break
    if passing:
        sol, check = min(passing, key=lambda sc: sc[0].objective)
        return Secured(sol, check, tuple(attempts))
    return Secured(solutions[0], first, tuple(attempts))
