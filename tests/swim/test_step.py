"""The step chosen from the model: every bundled fish and a user's fish swim without diverging.

Regression tests for issue 10 item 1 (each failed before the step was chosen
from the model): fish_4link at the sweep's 10 ms step, the 4-joint user fish
in p2p at 2 ms, a degenerate or non-finite p2p target, an unbounded p2p
``max_time`` and the 0 W servo power of a 50 Hz gait sampled at 100 Hz.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from symfish.infra.errors import SimulationError
from symfish.model import load_model
from symfish.studies.free_swim import run_swim
from symfish.studies.ore import SweepSpec, run_sweep
from symfish.studies.p2p import MAX_TIME_S, run_p2p
from symfish.swim.fish import SwimWave, build_fish, wave_params
from symfish.swim.pilot import pilot_error
from symfish.swim.simulate import MAX_SAMPLES, simulate
from symfish.swim.step_choice import RK4_PILOT_HL, choose_step
from tests.helpers.fishgen import random_fish

USER_FISH = Path(__file__).parent.parent / "data" / "four_joint_fish.toml"


class _Inline:
    def imap(self, fn, tasks):
        return map(fn, tasks)


def test_user_fixture_is_the_4_joint_paper_fish_variant():
    m = load_model(USER_FISH)
    assert m.n_joints == 4
    assert m.body_length_m == pytest.approx(0.50) and m.total_mass_kg == pytest.approx(1.0)


@pytest.mark.parametrize(("model", "stiffness", "edge"), [("paper_fish", 281, 1 / 110), ("fish_4link", 951, 1 / 360)])
def test_rk4_step_is_stable_and_accurate(model, stiffness, edge):
    """RK4's real stability limit is |hλ| ≤ 2.785: the step keeps 5 % head-room under it. At that
    edge (the largest stable step dividing 0.1 s) neither fish's pilot passes on this gait (the
    paper fish's cells do 12 % too little servo work there), and the step is shortened until it does."""
    fish = build_fish(model, "lh-quadratic", mode="torque")
    p = fish.system.params(wave_params(fish.model, SwimWave("lh-quadratic", tail_amplitude_L=0.1)))
    c = choose_step(fish.system, p, 0.01, 0.1, rosw=False)
    assert c.method == "rk4" and c.stiffness_per_s == pytest.approx(stiffness, rel=0.01)
    assert 1.05 * c.stiffness_per_s * edge < 2.785 < 1.05 * c.stiffness_per_s * 0.1 / (round(0.1 / edge) - 1)
    assert c.dt_s < edge and c.stiffness_per_s * c.dt_s > RK4_PILOT_HL
    assert pilot_error(fish.system, p, edge, 0.1, "rk4") > 1 >= pilot_error(fish.system, p, c.dt_s, 0.1, "rk4")


def test_an_rk4_step_that_resolves_the_stiffest_mode_runs_no_pilot(monkeypatch):
    """|hλ| ≤ RK4_PILOT_HL: the step is the bound's, and the pilot is never run (the 1 ms default)."""
    from symfish.swim import step_choice

    fish = build_fish("fish_4link", "lh-quadratic", mode="torque")
    p = fish.system.params(wave_params(fish.model, SwimWave("lh-quadratic", tail_amplitude_L=0.1)))
    monkeypatch.setattr(step_choice, "pilot_error", lambda *a: pytest.fail("pilot run"))
    c = choose_step(fish.system, p, 1e-3, 0.1, rosw=False)
    assert c.method == "rk4" and c.dt_s == pytest.approx(1e-3) and c.stiffness_per_s * c.dt_s <= RK4_PILOT_HL


def test_dt_is_a_bound_not_a_requirement(model, dyn, motion, gait):
    """A 0.2 s bound on the paper fish swims at its stable step and matches a 1 ms swim."""
    from symfish.swim.compose import compose_swim
    from symfish.swim.spec import SwimSpec

    sysm = compose_swim(SwimSpec(model, dyn, motion, mode="torque"))
    coarse = simulate(sysm, gait, 3.0, dt_s=0.2, output_dt_s=0.2, compiled=False)
    fine = simulate(sysm, gait, 3.0, dt_s=1e-3, output_dt_s=0.2, compiled=False)
    assert coarse.meta["method"] == "rosw" and coarse.meta["dt_s"] < 0.05  # the pilot's step; RK4 < 0.01
    moved = np.hypot(*(fine.com[-1] - fine.com[0]))
    assert np.abs(coarse.com - fine.com).max() < 0.01 * moved


def test_fish_4link_sweeps_at_the_default_bound():
    """Was "swim diverged at t = 0.1 s … reduce dt_s" at the fixed 10 ms step.

    The wave is named (lh-quadratic at 0.1 L, the sweep's old default): the
    default wave's small amplitude swims slower than the 1 cm/s checked here.
    """
    spec = SweepSpec(model="fish_4link", family="lh-quadratic", tail_amplitude_L=0.1, duration_s=3.0, measure_s=1.5)
    s = run_sweep([0.5, 1.5, 2.5], [1.2, 1.7, 2.2], spec=spec, executor=_Inline())
    assert np.isfinite(s.speed).all() and (s.speed > 0.01).all() and s.speed.max() < 1.0
    assert s.meta["method"] == "rosw" and s.meta["dt_s"] > 0.005  # RK4 would need 2.8 ms


def test_user_fish_point_to_point_at_the_default_bound():
    """Was a divergence at the default 2 ms step, naming no family."""
    study = run_p2p(["lh-cubic"], model=str(USER_FISH), max_time_s=3.0, compiled=False)
    row = study.row("lh-cubic")
    assert np.isfinite(row.path_length_m) and row.energy_J > 0
    assert row.closest_m < study.straight_m


def test_stiff_light_fish_swims_with_cvodes():
    """2 cm, 10 g links on a stock servo: stiffness ~10⁶ 1/s, no stable RK4 step worth taking."""
    m = random_fish([0.01] * 3, [0.02] * 3, [0.01] * 3)
    fish = build_fish(m, "lh-quadratic", mode="torque")
    p = wave_params(fish.model, SwimWave("lh-quadratic", tail_amplitude_L=0.1))
    a = simulate(fish.system, p, 3.0, compiled=False)
    b = simulate(fish.system, p, 3.0, dt_s=5e-4, compiled=False)
    assert a.meta["method"] == "cvodes" and a.meta["stiffness_per_s"] > 1e6
    da, db = (np.hypot(*(r.com[-1] - r.com[0])) for r in (a, b))
    assert da > 1e-3 and abs(da - db) < 0.01 * db


@pytest.mark.parametrize(
    ("kw", "field"),
    [
        ({"target": (0.5, 0.0297)}, "target"),
        ({"target": (float("nan"), 0.0)}, "target"),
        ({"start": (0.0, float("inf"))}, "start"),
        ({"max_time_s": 1e6}, "max_time"),
        ({"heading0_rad": float("nan")}, "heading"),
    ],
)
def test_p2p_inputs_are_refused_before_any_swim(kw, field):
    """Were a ZeroDivisionError, silently accepted NaN, and unbounded memory (11.7 GB at 2e4 s)."""
    with pytest.raises(SimulationError) as e:
        run_p2p(["lh-cubic"], **kw)
    assert any(p.field == field for p in e.value.problems)
    assert f"≤ {MAX_TIME_S:g} s" in str(e.value) or field != "max_time"


def test_a_swim_longer_than_the_sample_limit_is_refused(model, dyn, motion, gait):
    from symfish.swim.compose import compose_swim
    from symfish.swim.spec import SwimSpec

    with pytest.raises(SimulationError, match=str(MAX_SAMPLES)):
        simulate(compose_swim(SwimSpec(model, dyn, motion)), gait, 1e6)


def test_fast_gait_power_is_not_aliased():
    """``swim --f 50`` reported 0 W and 0 cost of transport (power sampled at 100 Hz)."""
    rep = run_swim(model="paper_fish", f_hz=50.0, duration_s=2.0)
    r = rep.result
    sel = r.t >= r.t[-1] - 1.0
    sampled = float(np.mean(np.maximum(r.servo_power[sel], 0.0)))  # samples at 40 per beat
    assert rep.metrics.mean_servo_power_W > 0.05
    assert rep.metrics.mean_servo_power_W == pytest.approx(sampled, rel=0.1)
    assert rep.metrics.cost_of_transport > 0


def test_atan2_of_a_positive_constant_is_evaluated_as_atan():
    import casadi as ca

    from symfish.swim.step import _atan_of_ratio, time_split

    t, p = ca.SX.sym("t"), ca.SX.sym("p", 2)
    y = p[0] * ca.sin(t) - p[1]
    inf = ca.SX(np.inf)
    atans = ca.vertcat(ca.atan2(y, 0.15), ca.atan2(y, -0.15), ca.atan2(y, p[1]) * t, ca.atan2(y * inf, inf))
    fn = ca.Function("f", [t, p], [atans])
    cheap = _atan_of_ratio(fn)
    ids = [cheap.instruction_id(k) for k in range(cheap.n_instructions())]
    assert ids.count(ca.OP_ATAN) == 1 and ids.count(ca.OP_ATAN2) == 3  # only the finite positive constant's
    assert float(cheap(1.0, [1.0, 0.0])[3]) == pytest.approx(np.pi / 4)  # atan2(inf, inf), not atan(inf/inf)
    rng = np.random.default_rng(5)
    for _ in range(20):
        a = (rng.uniform(0, 10), rng.normal(size=2))
        np.testing.assert_allclose(np.asarray(cheap(*a)), np.asarray(fn(*a)), rtol=4e-16, atol=0)
    fish = build_fish("paper_fish", "lh-quadratic", mode="prescribed")
    split, system = time_split(fish.system), fish.system
    ids = [split.terms.instruction_id(k) for k in range(split.terms.n_instructions())]
    assert ca.OP_ATAN2 not in ids and ids.count(ca.OP_ATAN) == 2  # the chord fit's two aims
    pv = system.params(wave_params(fish.model, SwimWave("lh-quadratic", f_hz=1.1, tail_amplitude_L=0.1)))
    for tk in np.linspace(0.0, 3.0, 13):
        x = np.r_[tk, rng.normal(size=system.n_x - 1)]
        got = np.asarray(split.rhs(x, pv, split.terms(tk, pv))[0]).ravel()
        want = np.asarray(system.functions["rhs"](x, pv)).ravel()
        np.testing.assert_allclose(got, want, rtol=0, atol=1e-12 * np.abs(want).max())
