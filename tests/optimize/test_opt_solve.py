"""The paper scenario's optimum: feasible, verified at 1 ms, shorter than the paper's path, never below the line."""

from __future__ import annotations

import numpy as np
import pytest

from symfish.infra.errors import SolverError
from symfish.optimize import (
    build_problem,
    build_solver,
    check_solution,
    load_scenario,
    resimulate,
    solve_multistart,
    solve_problem,
    start_points,
)
from symfish.optimize.run import heading_check, run_optimize
from symfish.optimize.solution import ACTIVE_MARGIN
from tests.helpers.clusters import local_cluster
from tests.helpers.optimize import PAPER, STRAIGHT_M, write_scenario


def test_optimum_is_feasible_and_converged(problem, optimum):
    assert optimum.success and optimum.status in ("Solve_Succeeded", "Solved_To_Acceptable_Level")
    assert optimum.is_feasible() and optimum.violations() == {}
    lo, hi = problem.bounds()
    z = np.array([optimum.values[n] for n in problem.names]) / problem.scale
    assert np.all(z >= lo - 1e-7) and np.all(z <= hi + 1e-7)  # IPOPT relaxes bounds by 1e-8 (relative)
    assert optimum.values["gain"] >= problem.scenario.variable("gain").lower * (1 - 1e-7)  # the steering stays on
    sc = problem.scenario
    assert optimum.objective == pytest.approx(
        optimum.metrics["path_length"] + sc.time_weight * optimum.metrics["duration"], rel=1e-9
    )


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
    """One smooth-max row per limit: margin = its upper limit − g; peak = the exact node maximum below it."""
    p = problem.parameters()
    g = np.array(problem.functions["constraints"](optimum.z, p)).ravel()
    assert len(optimum.margins) == len(problem.groups) == g.size
    com, tau, dq, q, _ = (np.array(v) for v in problem.functions["trajectory"](optimum.z, p))
    sc = problem.scenario
    for m, grp in zip(optimum.margins, problem.groups, strict=True):
        assert m.name == grp.name and grp.stop == grp.start + 1
        assert m.margin == pytest.approx(problem.ubg[grp.start] - g[grp.start], abs=1e-12)
        assert m.peak <= g[grp.start] + 1e-12  # the smooth max never under-estimates the peak
        assert m.active == (abs(m.margin) < ACTIVE_MARGIN)
    by_name = {m.name: m for m in optimum.margins}
    for j, joint in enumerate(sc.model.joints):  # the envelope's peak recomputed from the nodes
        use = np.abs(tau[j]) / (sc.torque_scale * joint.servo.stall_torque_N_m) + np.abs(dq[j]) / (
            sc.speed_scale * joint.servo.no_load_speed_rad_s
        )
        assert by_name[f"envelope {joint.name}"].peak == pytest.approx(use.max(), rel=1e-12)
    end = np.sum((com[:, -1] - np.array(sc.target_m)) ** 2) / sc.target_tolerance_m**2
    assert by_name["reach target"].peak == pytest.approx(end, rel=1e-12)
    active = {m.name for m in optimum.active}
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
    from symfish.infra.executor import DaskExecutor

    with local_cluster(distributed, n_workers=2, threads_per_worker=1, processes=True) as cluster:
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
    report = run_optimize(PAPER, tmp_path, starts=1, export=True, formats=("nc",), command="symfish optimize t")
    assert report.check.passed and report.best.is_feasible()
    assert report.baseline_path_m is not None and report.check.path_length_m < report.baseline_path_m
    tables = sorted(p.name for p in tmp_path.iterdir() if p.name.startswith("paper_p2p_table."))
    assert tables, sorted(p.name for p in tmp_path.iterdir())
    assert (tmp_path / "result.json").is_file()
    assert set(report.heading_checks) == {0.3, -0.3}
    import json

    from symfish.optimize.sensitivity import coefficient_sensitivity

    sens = json.loads((tmp_path / "result.json").read_text())["coefficient_sensitivity"]
    direct = coefficient_sensitivity(report.problem, report.best)  # the best start's multipliers, here
    assert list(sens) == list(report.problem.coefficient_names)
    assert [sens[n]["dJ_dc"] for n in sens] == list(direct.gradient)
    assert [sens[n]["value"] for n in sens] == list(report.problem.parameters()[5:])
    import xarray as xr

    with xr.open_dataset(tmp_path / "multistart.nc", engine="scipy") as ds:
        ds = ds.load()
    names = list(report.problem.names)
    assert ds["value"].dims == ("start", "parameter") and list(ds["parameter"].values) == names
    assert ds.sizes["start"] == 1 and ds.attrs["command"] == "symfish optimize t"
    assert ds.attrs["model_sha256"] == report.problem.scenario.model.sha256
    assert [float(ds["value"].sel(start=0, parameter=n)) for n in names] == [report.best.values[n] for n in names]
    assert np.allclose(
        ds["start_value"].values[0], report.problem.initial() * report.problem.scale, rtol=0, atol=1e-15
    )  # start 0 is the scenario's guess
    assert float(ds["objective"][0]) == report.best.objective and str(ds["status"].values[0]) == report.best.status
    assert bool(ds["feasible"][0]) and int(ds["iterations"][0]) == report.best.iterations
    units = dict(zip(names, ds["parameter_units"].values, strict=True))
    assert units["f"] == "Hz" and units["gain"] == "1" and ds["objective"].attrs["units"] == "m"


def test_check_fails_when_the_limits_are_tighter_than_the_optimum_used(problem, optimum, tmp_path):
    """Negative control: the same gait checked against servos 10 % slower must not pass."""
    path = write_scenario(tmp_path, "slower", ("speed_scale = 1.0", "speed_scale = 0.9"))
    slower = build_problem(load_scenario(path))
    report = check_solution(slower, optimum)
    assert not report.passed
    assert max(report.envelope_use) > 1.0
    assert any("servo limit use" in note for note in report.notes)


@pytest.fixture(scope="module")
def diverging(tmp_path_factory):
    """(problem, solver, start) where the coarse RK4 rollout itself is non-finite.

    The shipped scenario bounds the swim by tail_beats ≤ periods, so every beat
    keeps 8 RK4 steps and no start in its box blows up. This copy frees the
    duration instead (up to 15 s at up to 2 Hz: 30 beats on 64 steps), as the
    scenario once did, where parts of the box diverge.
    """
    path = write_scenario(
        tmp_path_factory.mktemp("diverging"),
        "free_duration",
        (
            "tail_beats = { lower = 2.0, upper = 8.0, initial = 6.0, scale = 8.0 }",
            "duration_s = { lower = 2.0, upper = 15.0, initial = 8.0, scale = 15.0 }",
        ),
    )
    problem = build_problem(load_scenario(path))
    p = problem.parameters()
    for z in start_points(problem, 64, seed=0):
        if not np.isfinite(float(problem.functions["objective"](z, p)[0])):
            return problem, build_solver(problem, compiled=False), z
    raise AssertionError("no start among 64 makes the free-duration rollout diverge")


# Regression: on Invalid_Number_Detected (non-finite rollout) CasADi returns f = g = 0; solve_problem
# re-evaluates at the returned point, so such a start is a failure, never an objective-0 "optimum".


def test_a_diverging_start_is_a_failure(diverging):
    problem, solver, z = diverging
    with pytest.raises(SolverError):
        solve_problem(problem, z, solver=solver)


def test_a_diverged_solve_is_not_feasible(diverging):
    problem, solver, z = diverging
    sol = solve_problem(problem, z, solver=solver, raise_on_failure=False)
    assert not sol.is_feasible(), (sol.status, sol.objective, sol.metrics)


def test_diverging_start_is_what_the_tests_above_think(diverging):
    """The premise of the two tests above: the diverged start really is non-finite."""
    problem, solver, z = diverging
    sol = solve_problem(problem, z, solver=solver, raise_on_failure=False)
    assert sol.status == "Invalid_Number_Detected" and not sol.success
    assert not np.isfinite(sol.metrics["path_length"])


def test_no_start_of_the_shipped_box_diverges(problem):
    """tail_beats ≤ periods keeps ≥ 8 RK4 steps per beat: 64 Latin-hypercube starts all give finite swims."""
    p = problem.parameters()
    for z in start_points(problem, 64, seed=0):
        assert np.isfinite(float(problem.functions["objective"](z, p)[0]))
        assert np.isfinite(np.array(problem.functions["constraints"](z, p))).all()
