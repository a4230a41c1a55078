"""Solver chatter stays off the terminal and is counted; the report says what its numbers are;
scenario model paths resolve from the scenario's folder."""

from __future__ import annotations

import dataclasses
import io
import os
import shutil
import subprocess
import sys
from pathlib import Path

import pytest
from rich.console import Console

from symfish.cli.show import objective_line, print_report
from symfish.infra.errors import ScenarioError
from symfish.optimize import load_scenario, solve_problem, start_points
from symfish.optimize.check import check_solution
from symfish.optimize.run import OptimizeReport
from symfish.optimize.scenario import scenario_with_model
from symfish.optimize.solve import diverged_starts
from tests.helpers.optimize import PAPER, scenario_text, write_scenario

ROOT = Path(__file__).resolve().parents[2]
MODELS = ROOT / "symfish" / "models"
CHATTER = ("NaN detected", "CasADi", "WARNING", "Traceback", "KeyboardInterruptException")


def test_diverging_rollouts_are_counted_not_printed(problem, solver, capfd):
    """Start 4 of the paper scenario's multistart steps into non-finite rollouts (8 of them
    measured); CasADi's warnings for them stay off the terminal."""
    z0 = start_points(problem, 4, problem.scenario.seed)[3]
    sol = solve_problem(problem, z0, solver=solver, raise_on_failure=False)
    err, out = capfd.readouterr().err, capfd.readouterr().out
    assert sol.nan_evaluations > 0
    assert diverged_starts([sol], []) == 1
    for word in CHATTER:
        assert word not in err and word not in out


def _report(problem, optimum, **changes) -> str:
    check = check_solution(problem, optimum)
    report = OptimizeReport(
        problem,
        optimum,
        [optimum],
        ["x: no feasible optimum found from this start (hit a diverging rollout)"],
        check,
        {0.3: 0.002, -0.3: 0.05},
        0.51,
        diverged_starts=1,
    )
    report = dataclasses.replace(report, **changes)
    if report.sensitivity is None:
        from symfish.optimize.sensitivity import coefficient_sensitivity

        report = dataclasses.replace(report, sensitivity=coefficient_sensitivity(problem, optimum))
    console = Console(file=io.StringIO(), width=400)
    print_report(console, report)
    return console.file.getvalue()


def test_report_names_the_objective_the_head_room_and_a_heading_miss(problem, optimum):
    line = objective_line(OptimizeReport(problem, optimum, [optimum], [], None, {}, None))
    T = optimum.metrics["duration"]
    assert line.startswith(f"objective {optimum.objective:.6g} = path length ")
    assert f"+ time term 0.01 × T ({T:.4g} s)" in line
    text = _report(problem, optimum)
    assert "1 of 2 starts hit a diverging rollout" in text
    assert "bounded at 0.95 of the limit (5 % head-room" in text
    assert "from the target" in text
    assert "heading -0.30 rad the optimal gait passes 5.00 cm from the target, outside its 1 cm" in text
    assert "heading +0.30 rad the optimal gait" not in text  # 0.2 cm is within the tolerance
    assert "sensitivity of the optimum to the water model" in text
    assert "the optimum depends most on added_mass" in text  # measured: −0.36 % of J* per +10 %


def test_cruise_report_has_no_distance_to_a_target(problem, optimum):
    cruise = dataclasses.replace(problem.scenario, kind="periodic", target_m=None)
    text = _report(dataclasses.replace(problem, scenario=cruise), optimum, heading_checks={}, baseline_path_m=None)
    assert "from the target" not in text and "closest approach" not in text
    assert "1 ms re-simulation: " in text


def test_scenario_model_path_is_read_from_the_scenario_folder(tmp_path, monkeypatch):
    folder, elsewhere = tmp_path / "scenarios", tmp_path / "cwd"
    folder.mkdir()
    elsewhere.mkdir()
    shutil.copy(MODELS / "fish_4link.toml", folder / "fish.toml")
    shutil.copy(MODELS / "paper_fish.toml", elsewhere / "fish.toml")  # a different fish, same name
    path = folder / "s.toml"
    path.write_text(scenario_text(('model = "paper_fish"', 'model = "fish.toml"')))
    monkeypatch.chdir(elsewhere)
    assert load_scenario(path).model.name == "fish_4link"
    (folder / "fish.toml").unlink()  # only the current folder has one now: not used
    with pytest.raises(ScenarioError, match="scenario.model"):
        load_scenario(path)


def test_scenario_with_model_rewrites_model_and_name(tmp_path):
    out = scenario_with_model(PAPER, MODELS / "fish_4link.toml", tmp_path / "s.toml")
    sc = load_scenario(out)
    assert sc.model.name == "fish_4link" and sc.model.n_joints == 3
    assert sc.name == "fish_4link_paper_p2p"
    same = load_scenario(scenario_with_model(PAPER, "paper_fish", tmp_path / "p.toml"))
    assert same.name == "paper_p2p"


def test_scenario_with_model_replaces_settings_by_name(tmp_path):
    """The demo's quick settings: values replaced, comments and every other line kept."""
    out = scenario_with_model(PAPER, "paper_fish_3d", tmp_path / "q.toml", {"steps_per_period": 4, "margin": 0.1})
    sc, base = load_scenario(out), load_scenario(PAPER)
    assert (sc.steps_per_period, sc.limit_margin) == (4, 0.1)
    assert (sc.periods, sc.max_iter, sc.target_m[:2]) == (base.periods, base.max_iter, base.target_m)
    text = out.read_text(encoding="utf-8")
    assert "steps_per_period = 4                 # RK4 steps per nominal period" in text
    assert len(text.splitlines()) == len(PAPER.read_text(encoding="utf-8").splitlines())
    with pytest.raises(ScenarioError, match="no_such_key"):
        scenario_with_model(PAPER, "paper_fish", tmp_path / "bad.toml", {"no_such_key": 1})


def test_failed_optimize_is_one_message_and_leaves_no_folder(tmp_path):
    """Subprocess: what a user's terminal shows (worker processes included)."""
    path = write_scenario(tmp_path, "paper_p2p_slow_servos", ("speed_scale = 1.0", "speed_scale = 0.05"))
    out = tmp_path / "out"
    env = {**os.environ, "PYTHONPATH": str(ROOT)}
    run = subprocess.run(
        [sys.executable, "-m", "symfish.cli", "optimize", str(path), "--starts", "1", "--out", str(out)],
        capture_output=True,
        text=True,
        env=env,
        timeout=600,
    )
    assert run.returncode == 2
    message = " ".join(run.stderr.split())  # the start may also be counted as one that hit a diverging rollout
    assert "none of the 1 starts reached a feasible optimum;" in message and "; nothing exported" in message
    for word in CHATTER:
        assert word not in run.stderr and word not in run.stdout
    assert not out.exists()
