"""The paper scenario's optimum: feasible, verified at 1 ms, shorter than the paper's path, never below the line."""

from __future__ import annotations

import numpy as np
import pytest
from opt_helpers import PAPER, STRAIGHT_M, write_scenario

from symfish.errors import SolverError
from symfish.optimize import (
    build_problem,
    check_solution,
    load_scenario,
    resimulate,
    solve_multistart,
    solve_problem,
    start_points,
)
from symfish.optimize.run import heading_check, run_optimize
from symfish.optimize.solution import ACTIVE_MARGIN


def test_optimum_is_feasible_and_converged(problem, optimum):
    assert optimum.success and optimum.status in ("Solve_Succeeded", "Solved_To_Acceptable_Level")
    assert optimum.is_feasible() and optimum.violations() == {}
    lo, hi = problem.bounds()
    z = np.array([optimum.values[n] for n in problem.names]) / problem.scale
    assert np.all(z >= lo - 1e-7) and np.all(z <= hi + 1e-7)  # IPOPT relaxes bounds by 1e-8 (relative)
    assert optimum.values["gain"] >= problem.scenario.variable("gain").lower * (1 - 1e-7)  # the steering stays on
    sc = problem.scenario
    assert optimum.objective == pytest.approx(optimum.metrics["path_length"]
                                              + sc.time_weight * optimum.metrics["duration"], rel=1e-9)


def test_optimum_passes_its_1ms_check(problem, optimum):
    report = check_solution(problem, optimum)
    assert report.passed, report.notes
    assert report.dt_s == 1e-3
    assert max(report.envelope_use) <= 1.0
    assert report.end_error_m <= problem.scenario.target_tolerance_m + 0.01


def test_limits_hold_at_1ms_recomputed_here(problem, optimum):
    """The servo limits from the 1 ms re-simulation, computed independently of check_solution."""
    sc, res = problem.scenario, resimulate(problem, optimum, 1e-3)
    nb = problem.system.n_base
    for j, joint in enumerate(sc.model.joints):
        tau_max = sc.torque_scale * joint.servo.stall_torque_N_m
        w_max = sc.speed_scale * joint.servo.no_load_speed_rad_s
        use = np.abs(res.tau[:, j]) / tau_max + np.abs(res.dq[:, nb + j]) / w_max
        assert use.max() <= 1.0, (joint.name, use.max())
        assert np.abs(res.dq[:, nb + j]).max() <= w_max
        q = res.q[:, nb + j]
        assert joint.angle_min_rad <= q.min() and q.max() <= joint.angle_max_rad


def test_optimum_beats_the_paper_coefficients_and_not_the_straight_line(problem, optimum, baseline):
    base_m, _ = baseline
    fine = check_solution(problem, optimum).path_length_m
    assert STRAIGHT_M <= optimum.metrics["path_length"] < base_m
    assert STRAIGHT_M <= fine < base_m
    start, target = np.array(problem.scenario.start_m), np.array(problem.scenario.target_m)
    assert np.hypot(*(target - start)) == pytest.approx(STRAIGHT_M, abs=1e-9)


def test_path_starts_at_the_start_point(problem, optimum):
    """The path is measured from the start point itself (COM there at t = 0), so it cannot beat the line."""
    com = np.array(problem.functions["trajectory"](optimum.z, problem.parameters())[0])
    assert np.allclose(com[:, 0], problem.scenario.start_m, atol=1e-9)


def test_margins_and_active_groups_agree_with_g(problem, optimum):
    g = np.array(problem.functions["constraints"](optimum.z, problem.parameters())).ravel()
    assert len(optimum.margins) == len(problem.groups)
    for m, grp in zip(optimum.margins, problem.groups, strict=True):
        assert m.name == grp.name
        lo, hi, val = problem.lbg[grp.start:grp.stop], problem.ubg[grp.start:grp.stop], g[grp.start:grp.stop]
        two_sided = np.isfinite(lo).all() and np.isfinite(hi).all()
        span = (hi - lo) if two_sided else np.ones_like(val)
        left = np.minimum(np.where(np.isfinite(lo), val - lo, np.inf), np.where(np.isfinite(hi), hi - val, np.inf))
        assert m.margin == pytest.approx(float((left / span).min()), abs=1e-9)
        assert m.margin == pytest.approx(float((left / span)[m.worst_node]), abs=1e-9)
        assert m.active == (abs(m.margin) < ACTIVE_MARGIN)
    active = {m.name for m in optimum.active}
    assert active == {m.name for m in optimum.margins if abs(m.margin) < ACTIVE_MARGIN}
    assert "reach target" in active  # a shortest path stops as soon as it may
    assert active - {"reach target"}, "some servo or angle limit should bind at the optimum"


def test_resolve_for_another_start_heading(problem, solver):
    sol = solve_problem(problem, heading_rad=0.3, solver=solver)
    assert sol.is_feasible() and sol.start == {"heading_rad": 0.3}
    assert check_solution(problem, sol).passed
    assert STRAIGHT_M <= sol.metrics["path_length"]


@pytest.mark.parametrize("heading", [0.3, -0.3])
def test_steering_reaches_the_target_from_other_headings(problem, optimum, heading):
    assert heading_check(problem, optimum, heading) <= 0.05


@pytest.fixture(scope="module")
def local_multistart(problem, solver):
    return solve_multistart(problem, 2, seed=problem.scenario.seed)


def test_multistart_sorted_and_feasible(problem, optimum, local_multistart):
    solutions, failures = local_multistart
    assert len(solutions) + len(failures) == 2
    assert solutions, failures
    objectives = [s.objective for s in solutions]
    assert objectives == sorted(objectives)
    assert all(s.is_feasible() for s in solutions)
    assert all(s.metrics["path_length"] >= STRAIGHT_M for s in solutions)  # real swims only (NaN fails)
    # start 0 is the scenario's initial guess: the same optimum as the single solve
    assert min(objectives) <= optimum.objective + 1e-9
    first = start_points(problem, 2, problem.scenario.seed)[0]
    assert np.array_equal(first, problem.initial())


def test_dask_cluster_gives_the_same_best(problem, local_multistart):
    distributed = pytest.importorskip("distributed")
    from symfish.executor import DaskExecutor

    with distributed.LocalCluster(n_workers=2, threads_per_worker=1, processes=True,
                                  dashboard_address=None) as cluster:
        executor = DaskExecutor(cluster.scheduler_address)
        try:
            solutions, failures = solve_multistart(problem, 2, seed=problem.scenario.seed, executor=executor)
        finally:
            executor.close()
    local, _ = local_multistart
    assert solutions, failures
    assert abs(solutions[0].objective - local[0].objective) <= 1e-6
    assert len(solutions) == len(local)


def test_run_optimize_exports_the_tables(tmp_path):
    report = run_optimize(PAPER, tmp_path, starts=1, export=True)
    assert report.check.passed and report.best.is_feasible()
    assert report.baseline_path_m is not None and report.check.path_length_m < report.baseline_path_m
    tables = sorted(p.name for p in tmp_path.iterdir() if p.name.startswith("paper_p2p_table."))
    assert tables, sorted(p.name for p in tmp_path.iterdir())
    assert (tmp_path / "result.json").is_file()
    assert set(report.heading_checks) == {0.3, -0.3}


def test_check_fails_when_the_limits_are_tighter_than_the_optimum_used(problem, optimum, tmp_path):
    """Negative control: the same gait checked against servos 10 % slower must not pass."""
    path = write_scenario(tmp_path, "slower", ("speed_scale = 1.0", "speed_scale = 0.9"))
    slower = build_problem(load_scenario(path))
    report = check_solution(slower, optimum)
    assert not report.passed
    assert max(report.envelope_use) > 1.0
    assert any("servo limit use" in note for note in report.notes)


@pytest.fixture(scope="module")
def diverging_start(problem):
    """A start where the coarse RK4 rollout itself is non-finite (parts of the box blow up)."""
    p = problem.parameters()
    for z in start_points(problem, 64, seed=0):
        if not np.isfinite(float(problem.functions["objective"](z, p)[0])):
            return z
    pytest.skip("no start among 64 makes the rollout diverge")


# Regression: on Invalid_Number_Detected (non-finite rollout) CasADi returns f = g = 0; solve_problem
# re-evaluates at the returned point, so such a start is a failure, never an objective-0 "optimum".


def test_a_diverging_start_is_a_failure(problem, solver, diverging_start):
    with pytest.raises(SolverError):
        solve_problem(problem, diverging_start, solver=solver)


def test_a_diverged_solve_is_not_feasible(problem, solver, diverging_start):
    sol = solve_problem(problem, diverging_start, solver=solver, raise_on_failure=False)
    assert not sol.is_feasible(), (sol.status, sol.objective, sol.metrics)


def test_diverging_start_is_what_the_xfails_think(problem, solver, diverging_start):
    """The premise of the two tests above: the diverged start really is non-finite."""
    sol = solve_problem(problem, diverging_start, solver=solver, raise_on_failure=False)
    assert sol.status == "Invalid_Number_Detected" and not sol.success
    assert not np.isfinite(sol.metrics["path_length"])
