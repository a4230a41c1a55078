"""An RK4 step's time terms at t + h/2 and t + h, the second's angles from the first's
(symfish.swim.paired_terms): the small-angle series against libm, the paired terms against the
terms at both times (across atan2's cut too), and the step against the step without them."""

from __future__ import annotations

import math
from unittest import mock

import casadi as ca
import numpy as np
import pytest

from symfish.swim import step as step_module
from symfish.swim.fish import SwimWave, build_fish, wave_params
from symfish.swim.paired_terms import paired_terms, small_atan
from symfish.swim.step import build_step, time_split
from symfish.waves import DEFAULT_WAVE


def _calls(fn: ca.Function) -> int:
    return sum(fn.instruction_id(k) in (ca.OP_ATAN2, ca.OP_ATAN) for k in range(fn.n_instructions()))


def test_the_small_angle_series_is_libm_to_rounding_and_within_its_bound_beyond():
    w = ca.SX.sym("w")
    f = ca.Function("a", [w], [small_atan(w)])
    near = np.linspace(-0.2, 0.2, 4001)
    assert np.max(np.abs(np.array(f.map(len(near))(near)).ravel() - np.arctan(near))) <= 2.3e-16
    for far in (0.5, -0.7):
        assert abs(float(f(far)) - math.atan(far)) <= abs(far) ** 23 / 23 + 4e-16
    assert float(f(0.0)) == 0.0


@pytest.mark.parametrize("model", ["paper_fish", "fish_4link", "paper_fish_3d", "srl_tendon_fish"])
def test_the_paired_terms_are_the_terms_at_both_times(model):
    """At t + h/2 bit for bit, at t + h to rounding, with half the inverse-trigonometric calls."""
    fish = build_fish(model, mode="torque")
    system, h = fish.system, 1e-3
    terms = time_split(system).terms
    pair = paired_terms(terms, h)
    assert pair is not None and _calls(pair) == _calls(terms) > 0
    p = system.params(wave_params(fish.model, SwimWave(DEFAULT_WAVE.family, f_hz=1.1, tail_amplitude_L=0.1)))
    for t in np.linspace(0.0, 12.0, 61):
        T2, T4 = (np.asarray(v).ravel() for v in pair(t, p))
        assert np.array_equal(T2, np.asarray(terms(t + h / 2, p)).ravel())
        want = np.asarray(terms(t + h, p)).ravel()
        assert np.abs(T4 - want).max() <= 2e-15 * max(1.0, np.abs(want).max())


def test_an_angle_that_crosses_the_cut_comes_back_into_range():
    """An aim turning through π between t + h/2 and t + h: atan2 jumps to −π, and so does the sum."""
    t, p = ca.SX.sym("t"), ca.SX.sym("p")
    terms = ca.Function("terms", [t, p], [ca.vertcat(ca.atan2(ca.sin(p * t), ca.cos(p * t)), ca.atan(0.1 * t))])
    h, omega = 1e-2, 2.0
    pair = paired_terms(terms, h)
    for t0 in (
        math.pi / omega - 0.75 * h,
        math.pi / omega - 0.25 * h,
        1.0,
    ):  # the cut in the second half step, the first, none
        T2, T4 = (np.asarray(v).ravel() for v in pair(t0, omega))
        want = np.asarray(terms(t0 + h, omega)).ravel()
        assert np.abs(T4 - want).max() <= 1e-15 and -math.pi <= T4[0] < math.pi
        assert np.array_equal(T2, np.asarray(terms(t0 + h / 2, omega)).ravel())


def test_terms_without_an_angle_are_not_paired():
    t, p = ca.SX.sym("t"), ca.SX.sym("p")
    assert paired_terms(ca.Function("terms", [t, p], [ca.sin(p * t)]), 1e-3) is None


@pytest.mark.parametrize(
    ("model", "mode"), [("paper_fish", "torque"), ("paper_fish_3d", "torque"), ("fish_4link", "prescribed")]
)
def test_the_step_is_the_step_with_both_times_evaluated(model, mode):
    fish = build_fish(model, mode=mode)
    system, h = fish.system, 1e-3
    new = build_step(system, h)
    with mock.patch.object(step_module, "_paired_terms", lambda system, h: None):
        old = build_step(system, h)
    assert _calls(new) < _calls(old)
    split, rng = time_split(system), np.random.default_rng(3)
    p = system.params(wave_params(fish.model, SwimWave(DEFAULT_WAVE.family, f_hz=1.1, tail_amplitude_L=0.1)))
    for k in range(4):
        x = np.asarray(system.functions["probe"](1.0 + 0.3 * k, np.zeros(system.n_base), 0.1, p)).ravel()
        x = x + 0.02 * rng.normal(size=x.size)
        xa = np.r_[x, np.asarray(split.terms(x[0], p)).ravel()]
        want, got = np.asarray(old(xa, p)).ravel(), np.asarray(new(xa, p)).ravel()
        assert np.abs(got - want).max() <= 1e-13 * np.abs(want).max()
