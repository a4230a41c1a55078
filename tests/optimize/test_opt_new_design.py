"""A new design (issue 21 item 4): the NLP sees the start, and a failed check says where, when and what to change."""

from __future__ import annotations

from pathlib import Path
from types import SimpleNamespace

import casadi as ca
import numpy as np

from symfish.optimize import load_scenario
from symfish.optimize.check import limit_use, limit_violations
from symfish.optimize.nlpcode import KERNEL, mark_kernels

TAPER5_P2P = Path(__file__).resolve().parents[1] / "data" / "user-fish" / "taper5_p2p.toml"


def test_scenario_model_resolves_next_to_the_scenario_file(monkeypatch, tmp_path):
    monkeypatch.chdir(tmp_path)  # nothing relative to the working folder
    sc = load_scenario(TAPER5_P2P)
    assert sc.model.name == "taper5" and sc.model.n_joints == 5


def test_nodes_include_the_start_of_the_swim(problem):
    """Regression: taper5's servo peaked at t = 0 (1.077 at 1 ms), which no node saw: the limit rows
    now take the node at t = 0 (the servo load of the very first instant) as well as one per step."""
    z, p = problem.initial(), problem.parameters()
    com, tau, dq, q, _ = (np.array(v) for v in problem.functions["trajectory"](z, p))
    assert tau.shape == dq.shape == q.shape == (problem.scenario.model.n_joints, problem.n_steps + 1)
    system = problem.system
    swim_p = np.array(problem.functions["swim_params"](z, p)).ravel()
    x0 = np.array(system.functions["initial"](np.array(problem.functions["start_pose"](p)).ravel(), swim_p)).ravel()
    y0 = np.array(system.functions["output"](x0, swim_p)).ravel()
    sl = system.output_slices
    assert np.array_equal(tau[:, 0], y0[sl["tau"]])
    assert np.array_equal(dq[:, 0], y0[sl["dq"]][system.n_base :])
    assert np.array_equal(com[:, 0], y0[sl["com"]])
    peaks = np.array(problem.functions["peaks"](z, p)).ravel()
    joint = problem.scenario.model.joints[0]
    use0 = abs(tau[0, 0]) / joint.servo.stall_torque_N_m + abs(dq[0, 0]) / joint.servo.no_load_speed_rad_s
    assert peaks[0] >= use0  # the envelope row's node maximum covers t = 0


def test_limit_violations_say_which_joint_when_and_how_long(problem):
    sc = problem.scenario
    t = np.arange(0.0, 1.0, 0.01)
    n = sc.model.n_joints
    tau, dq = np.zeros((t.size, n)), np.zeros((t.size, problem.system.n_base + n))
    stall = sc.model.joints[1].servo.stall_torque_N_m
    tau[10:13, 1] = [1.05, 1.2, 1.01]  # over the limit from 0.10 to 0.12 s, peak at 0.11 s
    tau[:, 1] *= stall * sc.torque_scale
    res = SimpleNamespace(t=t, tau=tau, dq=dq)
    assert abs(limit_use(problem, res)[11, 1] - 1.2) < 1e-12
    (line,) = limit_violations(problem, res)
    name = sc.model.joints[1].name
    assert line.startswith(f"{name} (")
    assert "limit use 1.200 at t = 0.110 s" in line and "from 0.100 to 0.120 s" in line and "(3 of 100" in line
    tau[:, 1] = 0.5 * stall
    assert limit_violations(problem, res) == ()


def test_only_the_kernels_are_optimised():
    """The generated C: every function but the swim kernel's sits inside an optimize-off region."""
    x = ca.SX.sym("x")
    k = ca.Function(f"a_{KERNEL}", [x], [ca.sin(x)])
    m = ca.MX.sym("m")
    glue = ca.Function("glue", [m], [k(m) * 2])
    cg = ca.CodeGenerator("t.c", {"with_header": False})
    cg.add(glue)
    text = mark_kernels(cg.dump())
    off, on = text.index("#pragma clang optimize off"), text.rindex("#pragma clang optimize on")
    glue_at, kernel_at = text.index("/* glue:("), text.index(f"/* a_{KERNEL}:(")
    assert kernel_at < off < glue_at < on
    assert text.count("#pragma clang optimize off") == text.count("#pragma clang optimize on") == 1


def test_a_new_target_or_bound_gives_the_same_c(problem):
    """The C (hence the cached library) does not depend on the target, the start or a bound."""
    import dataclasses

    from symfish.optimize import build_problem
    from symfish.optimize.nlpcode import nlp_source, oracle
    from symfish.optimize.solve import _options

    def source(pr):
        nlp = oracle(pr)
        return nlp_source(ca.nlpsol("s", "ipopt", nlp, _options(pr, False)), nlp)

    sc = problem.scenario
    moved = dataclasses.replace(
        sc,
        target_m=(sc.target_m[0] + 0.1, sc.target_m[1] - 0.05),
        start_m=(0.4, 0.0),
        limit_margin=0.1,
        variables=tuple(
            dataclasses.replace(v, upper=v.upper * 0.9, initial=min(v.initial, v.upper * 0.9)) for v in sc.variables
        ),
    )
    other = build_problem(moved)
    assert not np.array_equal(other.ubg, problem.ubg) and not np.array_equal(other.bounds()[1], problem.bounds()[1])
    assert source(other) == source(problem)
    finer = build_problem(dataclasses.replace(sc, steps_per_period=sc.steps_per_period + 1))
    assert source(finer) != source(problem)  # the structure is in the C
