"""A compiled RK4 swim computes a sample's time terms in one SIMD call (``integrator.sample_lanes``).

The swim with its terms from the lanes must be the swim whose steps compute their own (the build
without lanes: no GCC) to rounding, over the ramp and after it, planar and 6-DOF, prescribed and
servo-driven; every bundled RK4 swim gets the lanes where GCC is installed, and where they cannot
be built the swim is built without them. Past the smooth start the samples take a second lanes
call, of the steady terms: the swim is the one with the plain lanes throughout over the ramp and
the same to rounding after it. The lanes divide by a shared value once (``shared_reciprocals``).
"""

from __future__ import annotations

import dataclasses
import shutil

import casadi as ca
import numpy as np
import pytest

from symfish.compile.build import build_dynamics
from symfish.infra.errors import CompileError
from symfish.model import load_model
from symfish.swim import integrator
from symfish.swim.compose import compose_swim
from symfish.swim.fish import SwimWave, build_fish, wave_params
from symfish.swim.integrator import build_integrator, sample_lanes
from symfish.swim.motion import ramped, wave_joint_motion
from symfish.swim.spec import SwimSpec
from symfish.swim.step import shared_reciprocals
from symfish.waves import DEFAULT_WAVE, wave_for

pytestmark = pytest.mark.skipif(shutil.which("gcc") is None, reason="the lanes build with GCC")


def _swims(model: str, mode: str, monkeypatch) -> tuple[np.ndarray, np.ndarray, object]:  # noqa: ANN001
    """2 s of ``model`` (the ramp and 1.5 s after), with the lanes and without: both outputs."""
    fish = build_fish(model, mode=mode)
    p = fish.system.params(wave_params(fish.model, SwimWave(DEFAULT_WAVE.family, f_hz=1.1, tail_amplitude_L=0.1)))
    x0 = np.asarray(fish.system.functions["initial"](np.zeros(fish.system.n_base), p)).ravel()
    with_lanes = np.asarray(build_integrator(fish.system, 2.0, 1e-3, 0.01)(x0, p)[0])
    own = dataclasses.replace(fish.system, integrators={})  # the same system, nothing built shared
    with monkeypatch.context() as m:
        m.setattr(integrator, "time_lanes", _no_gcc)
        without = np.asarray(build_integrator(own, 2.0, 1e-3, 0.01)(x0, p)[0])
        assert sample_lanes(own, 1e-3, 10) is None
    return with_lanes, without, fish.system


def _no_gcc(*args, **kwargs):  # noqa: ANN002, ANN003
    raise CompileError("no GCC here")


@pytest.mark.parametrize("model", ["paper_fish", "paper_fish_3d"])
@pytest.mark.parametrize("mode", ["prescribed", "torque"])
def test_the_swim_with_lanes_is_the_swim_without_to_rounding(model, mode, monkeypatch):
    with_lanes, without, system = _swims(model, mode, monkeypatch)
    assert sample_lanes(system, 1e-3, 10) is not None  # built, and what the first swim took
    assert np.all(np.isfinite(with_lanes))
    scale = np.maximum(np.ptp(without, axis=1, keepdims=True), 1e-9)
    assert np.max(np.abs(with_lanes - without) / scale) <= 1e-10
    assert not np.array_equal(with_lanes, without)  # two builds, not one swim twice


@pytest.mark.parametrize("steady", [False, True])
def test_the_lanes_hold_every_time_of_a_sample(steady):
    fish = build_fish("paper_fish_3d", mode="prescribed", family="helical")
    settled = integrator._steady(fish.system) if steady else None
    assert settled is not None or not steady  # the helical wave's terms have a steady rebuild
    lanes = sample_lanes(fish.system, 1e-3, 10, settled)
    assert lanes is not None
    p = fish.system.params(wave_params(fish.model, SwimWave("helical", f_hz=1.1, tail_amplitude_L=0.1)))
    half, full = (np.asarray(T) for T in lanes.function(3.0, p))
    terms = integrator.time_split(fish.system).terms  # the steady rebuild's values are the same to rounding
    for i in range(10):
        for got, t in ((half[:, i], 3.0 + (i + 0.5) * 1e-3), (full[:, i], 3.0 + (i + 1) * 1e-3)):
            want = np.asarray(terms(t, p)).ravel()
            np.testing.assert_allclose(got, want, rtol=1e-13, atol=1e-13 * np.max(np.abs(want)))


def _divisions(fn: ca.Function) -> int:
    return sum(fn.instruction_id(k) == ca.OP_DIV for k in range(fn.n_instructions()))


def test_a_shared_denominator_is_divided_once():
    t, p = ca.SX.sym("t"), ca.SX.sym("p", 2)
    d, e = 1 + p[0] * ca.sin(t) ** 2, 2 + p[1] * t
    fn = ca.Function("f", [t, p], [ca.vertcat(ca.cos(t) / d, p[1] / d, (p[0] - t) / d, t / e, p[0] / 3.0)])
    shared = shared_reciprocals(fn)
    assert _divisions(fn) == 5 and _divisions(shared) == 3  # 1/d once; t/e (one use) and p/3 (a constant) stay
    rng = np.random.default_rng(11)
    for _ in range(20):
        a = (rng.uniform(0, 10), rng.uniform(-0.9, 0.9, size=2))
        np.testing.assert_allclose(np.asarray(shared(*a)), np.asarray(fn(*a)), rtol=1e-15, atol=0)
    alone = ca.Function("g", [t, p], [ca.vertcat(ca.cos(t) / d, t / e)])
    assert shared_reciprocals(alone) is alone  # nothing shared: the Function as it was


def test_the_helical_terms_divide_once_per_denominator():
    fish = build_fish("paper_fish_3d", mode="prescribed", family="helical")
    p = fish.system.params(wave_params(fish.model, SwimWave("helical", f_hz=1.1, tail_amplitude_L=0.1)))
    for terms in (integrator.time_split(fish.system).terms, integrator._steady(fish.system).terms):
        shared = shared_reciprocals(terms)
        assert _divisions(shared) < _divisions(terms) / 2  # the aims' norms and D's pivots divide many entries
        for t in np.linspace(0.6, 4.0, 7):
            want = np.asarray(terms(t, p)).ravel()
            got = np.asarray(shared(t, p)).ravel()
            assert np.max(np.abs(got - want)) <= 1e-14 * np.max(np.abs(want))


def test_past_the_smooth_start_the_samples_take_the_steady_lanes():
    """A ramped helical swim, compiled: with the steady lanes past the ramp and with the plain lanes
    throughout (no steady terms), the same to 1e-12; the steady ones built and taken (not equal)."""
    model = load_model("paper_fish_3d")
    dyn = build_dynamics(model)
    motion = ramped(wave_joint_motion(model, "helical"), 0.5)
    system, plain = (compose_swim(SwimSpec(model, dyn, motion, mode="prescribed")) for _ in range(2))
    plain.integrators[("steady terms",)] = None  # the integrator's memo: no steady terms
    p = system.params(wave_for(model.body_length_m, "helical", {"handedness": 1.0}).p)
    x0 = np.asarray(system.functions["initial"](np.zeros(system.n_base), p)).ravel()
    a, b = (np.asarray(build_integrator(s, 1.5, 1e-3, 0.01)(x0, p)[0]) for s in (system, plain))
    assert sample_lanes(system, 1e-3, 10, integrator._steady(system)) is not None
    scale = np.maximum(np.ptp(b, axis=1, keepdims=True), 1e-9)
    assert np.max(np.abs(a - b) / scale) <= 1e-12
    after = slice(51, None)  # samples 0.51 s on: each the end of steps past t_from_s
    assert not np.array_equal(a[:, after], b[:, after])
