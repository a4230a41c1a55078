"""An optimum that fails its 1 ms re-simulation is tightened or replaced, and exported (issue 21 item 4).

The cheap stand-in for taper5_p2p (whose best start peaks at 1.005 at 1 ms,
0.944 on the nodes): paper_p2p with no head-room (``limits.margin = 0``). Its
optimum holds its envelope row at 1 on the coarse nodes and peaks at 1.028 in
the 1 ms re-simulation (measured); one tightened re-solve passes at 0.988.
"""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest

from symfish.optimize import build_problem, solve_problem
from symfish.optimize.check import check_solution
from symfish.optimize.run import run_optimize
from symfish.optimize.secure import PAD, fine_row_peaks, secure_optimum, tightened_bounds
from symfish.optimize.solve import bound_resolver
from tests.helpers.optimize import write_scenario


@pytest.fixture(scope="module")
def tight(problem):
    """paper_p2p without head-room (the same C: the margin is a bound), its optimum and its check."""
    pr = build_problem(dataclasses.replace(problem.scenario, limit_margin=0.0))
    sol = solve_problem(pr)
    return pr, sol, check_solution(pr, sol)


def test_without_head_room_the_optimum_fails_at_1_ms(tight):
    """The premise of the tests below: the coarse nodes hide a peak above the servo limit."""
    pr, sol, check = tight
    assert not check.passed and max(check.envelope_use) > 1
    assert all(m.peak <= 1 + 1e-4 for m in sol.margins if m.name.startswith("envelope"))


def test_tightened_bounds_lower_only_the_violated_rows(tight):
    pr, _, _ = tight
    fine = {g.name: 0.5 for g in pr.groups}
    row = next(g for g in pr.groups if g.name.startswith("envelope"))
    fine[row.name] = 1.03
    new = tightened_bounds(pr, pr.ubg, fine)
    assert new[row.start] == pytest.approx(pr.ubg[row.start] - 0.03 - PAD, abs=1e-12)
    others = np.arange(len(pr.ubg)) != row.start
    assert np.array_equal(new[others], pr.ubg[others])


def test_fine_row_peaks_are_the_checks_envelope_use(tight):
    from symfish.optimize.check import resimulate

    pr, sol, check = tight
    fine = fine_row_peaks(pr, resimulate(pr, sol))
    for joint, use in zip(pr.scenario.model.joints, check.envelope_use, strict=True):
        assert fine[f"envelope {joint.name}"] == pytest.approx(use, rel=1e-12)


def test_secure_optimum_tightens_until_the_check_passes(tight):
    pr, sol, check = tight
    sec = secure_optimum(pr, [sol], resolve=bound_resolver(pr))
    assert sec.check.passed and max(sec.check.envelope_use) <= 1
    assert sec.check == check_solution(pr, sec.solution)  # its own check, not a copy of another's
    assert sec.solution.is_feasible(1e-5) and sec.solution.objective >= sol.objective - 1e-9
    assert [a.passed for a in sec.attempts] == [False] * (len(sec.attempts) - 1) + [True]
    assert "tightened round" in sec.attempts[-1].label
    row = next(g for g in pr.groups if g.name.startswith("envelope tail"))
    assert sec.solution.ubg[row.start] < pr.ubg[row.start]  # the violated row was tightened
    assert [m.margin for m in sec.solution.margins] == pytest.approx(
        [
            sec.solution.ubg[g.start] - v
            for g, v in zip(
                pr.groups, np.array(pr.functions["constraints"](sec.solution.z, pr.parameters())).ravel(), strict=True
            )
        ],
        abs=1e-12,
    )


def test_without_rounds_the_next_passing_start_is_chosen(tight):
    pr, sol, _ = tight
    passing = secure_optimum(pr, [sol], resolve=bound_resolver(pr)).solution
    sec = secure_optimum(pr, [sol, passing], ["best", "next"], rounds=0)
    assert sec.solution is passing and sec.check.passed
    assert [(a.label, a.passed) for a in sec.attempts] == [("best", False), ("next", True)]
    none = secure_optimum(pr, [sol], rounds=0)  # nothing passes: the best, with its failed check
    assert none.solution is sol and not none.check.passed


def test_run_optimize_exports_the_secured_optimum(tmp_path):
    """Regression: the best optimum failed its check and nothing was exported; now the tightened
    re-solve passes, is the reported optimum, and its tables are written."""
    path = write_scenario(tmp_path, "paper_p2p_no_headroom", ("margin = 0.05", "margin = 0.0"))
    report = run_optimize(path, tmp_path / "out", starts=1, export=True)
    assert report.export_refused is None and report.check.passed
    assert not report.attempts[0].passed and report.attempts[-1].passed
    assert report.best.ubg is not None
    assert [p for p in report.files if "table" in p.name]
