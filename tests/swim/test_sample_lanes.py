"""A compiled RK4 swim computes a sample's time terms in one SIMD call (``integrator.sample_lanes``).

The swim with its terms from the lanes must be the swim whose steps compute their own (the build
without lanes: no GCC) to rounding, over the ramp and after it, planar and 6-DOF, prescribed and
servo-driven; every bundled RK4 swim gets the lanes where GCC is installed, and where they cannot
be built the swim is built without them. Past the smooth start the samples take a second lanes
call, of the steady terms: the swim is the one with the plain lanes throughout to rounding.
"""

from __future__ import annotations

import dataclasses
import shutil

import casadi as ca
import numpy as np
import pytest

from symfish.compile.build import build_dynamics
from symfish.compile.lanes import UnsupportedOperation
from symfish.infra.errors import CompileError
from symfish.model import load_model
from symfish.swim import integrator
from symfish.swim.compose import compose_swim
from symfish.swim.fish import SwimWave, build_fish, wave_params
from symfish.swim.integrator import build_integrator, sample_lanes
from symfish.swim.motion import ramped, wave_joint_motion
from symfish.swim.spec import SwimSpec
from symfish.swim.steady_terms import SteadyTerms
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
    lanes = sample_lanes(fish.system, 1e-3, 10, steady=steady)
    assert lanes is not None  # the helical wave's terms have a steady rebuild, and its lanes build
    if steady:
        assert integrator._steady(fish.system) is not None
        assert lanes.object != sample_lanes(fish.system, 1e-3, 10).object  # its own kernel
    p = fish.system.params(wave_params(fish.model, SwimWave("helical", f_hz=1.1, tail_amplitude_L=0.1)))
    half, full = (np.asarray(T) for T in lanes.function(3.0, p))
    terms = integrator.time_split(fish.system).terms  # the steady rebuild's values are the same to rounding
    for i in range(10):
        for got, t in ((half[:, i], 3.0 + (i + 0.5) * 1e-3), (full[:, i], 3.0 + (i + 1) * 1e-3)):
            want = np.asarray(terms(t, p)).ravel()
            np.testing.assert_allclose(got, want, rtol=1e-13, atol=1e-13 * np.max(np.abs(want)))


def _ramped_helical() -> tuple[list, np.ndarray, np.ndarray]:
    """Three fresh ``paper_fish_3d`` helical prescribed systems (ramp 0.5 s), their ``p`` and ``x0``."""
    model = load_model("paper_fish_3d")
    dyn = build_dynamics(model)
    motion = ramped(wave_joint_motion(model, "helical"), 0.5)
    systems = [compose_swim(SwimSpec(model, dyn, motion, mode="prescribed")) for _ in range(3)]
    p = systems[0].params(wave_for(model.body_length_m, "helical", {"handedness": 1.0}).p)
    return systems, p, np.asarray(systems[0].functions["initial"](np.zeros(systems[0].n_base), p)).ravel()


def _relative(a: np.ndarray, b: np.ndarray) -> float:
    """The largest difference of two swims' outputs, each row relative to ``b``'s range."""
    return float(np.max(np.abs(a - b) / np.maximum(np.ptp(b, axis=1, keepdims=True), 1e-9)))


def test_past_the_smooth_start_the_samples_take_the_steady_lanes(monkeypatch):
    """A ramped helical swim, compiled, with the steady lanes past the ramp (their object linked into
    the swim's library) and with the plain lanes throughout (no steady terms): the same to 1e-12
    (two libraries: the ramp's samples too only to rounding)."""
    (system, plain, _), p, x0 = _ramped_helical()
    plain.integrators[("steady terms",)] = None  # the integrator's memo: no steady terms
    linked, compile_c = [], integrator.compile_c
    monkeypatch.setattr(integrator, "compile_c", lambda fn, objects: linked.append(objects) or compile_c(fn, objects))
    a, b = (np.asarray(build_integrator(s, 1.5, 1e-3, 0.01)(x0, p)[0]) for s in (system, plain))
    steady_lanes = sample_lanes(system, 1e-3, 10, steady=True)
    assert steady_lanes is not None and steady_lanes.object in linked[0] and steady_lanes.object not in linked[1]
    assert len(linked[0]) == len(linked[1]) + 1  # the plain lanes and the angles' in both
    assert _relative(a, b) <= 1e-12


def test_the_samples_switch_to_the_steady_lanes_at_their_time(monkeypatch):
    """Steady terms made wrong on purpose (the plain ones × 1.001, valid "from 1 s"): the swim is the
    plain lanes' one to rounding up to the sample at 1 s and leaves it after, so the switch takes the
    steady lanes exactly from ``t_from_s`` on; where those lanes cannot be built, the plain lanes
    serve throughout."""
    (system, plain, fallback), p, x0 = _ramped_helical()
    t, pp = ca.SX.sym("t"), ca.SX.sym("p", system.n_p)
    wrong = ca.Function("wrong", [t, pp], [1.001 * integrator.time_split(system).terms(t, pp)])
    system.integrators[("steady terms",)] = fallback.integrators[("steady terms",)] = SteadyTerms(wrong, 1.0)
    plain.integrators[("steady terms",)] = None
    a, b = (np.asarray(build_integrator(s, 1.5, 1e-3, 0.01)(x0, p)[0]) for s in (system, plain))
    before = a[0] <= 1.0 + 1e-9  # samples 0.01, …, 1.0 s: each the end of steps that start before 1 s
    assert before.sum() == 100 and _relative(a[:, before], b[:, before]) <= 1e-12
    assert _relative(a[:, ~before], b[:, ~before]) > 1e-6
    time_lanes = integrator.time_lanes

    def refuse_wrong(f, offsets, name):  # noqa: ANN001, ANN202 - time_lanes' arguments
        if f is wrong:
            raise UnsupportedOperation("not in the lanes")
        return time_lanes(f, offsets, name)

    monkeypatch.setattr(integrator, "time_lanes", refuse_wrong)
    c = np.asarray(build_integrator(fallback, 1.5, 1e-3, 0.01)(x0, p)[0])
    assert sample_lanes(fallback, 1e-3, 10, steady=True) is None and sample_lanes(fallback, 1e-3, 10) is not None
    assert _relative(c, b) <= 1e-12  # the plain lanes throughout, not the wrong terms
