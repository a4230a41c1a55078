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
    if steady:
        assert settled is not None  # the helical wave's terms have a steady rebuild
    lanes = sample_lanes(fish.system, 1e-3, 10, settled)
    assert lanes is not None
    p = fish.system.params(wave_params(fish.model, SwimWave("helical", f_hz=1.1, tail_amplitude_L=0.1)))
    half, full = (np.asarray(T) for T in lanes.function(3.0, p))
    terms = integrator.time_split(fish.system).terms  # the steady rebuild's values are the same to rounding
    for i in range(10):
        for got, t in ((half[:, i], 3.0 + (i + 0.5) * 1e-3), (full[:, i], 3.0 + (i + 1) * 1e-3)):
            want = np.asarray(terms(t, p)).ravel()
            np.testing.assert_allclose(got, want, rtol=1e-13, atol=1e-13 * np.max(np.abs(want)))


def test_past_the_smooth_start_the_samples_take_the_steady_lanes(monkeypatch):
    """A ramped helical swim, compiled: with the steady lanes past the ramp (their object linked
    into the swim's library) and with the plain lanes throughout (no steady terms), the same to
    1e-12 (two libraries: the ramp's samples too only to rounding)."""
    model = load_model("paper_fish_3d")
    dyn = build_dynamics(model)
    motion = ramped(wave_joint_motion(model, "helical"), 0.5)
    system, plain = (compose_swim(SwimSpec(model, dyn, motion, mode="prescribed")) for _ in range(2))
    plain.integrators[("steady terms",)] = None  # the integrator's memo: no steady terms
    p = system.params(wave_for(model.body_length_m, "helical", {"handedness": 1.0}).p)
    x0 = np.asarray(system.functions["initial"](np.zeros(system.n_base), p)).ravel()
    linked, compile_c = [], integrator.compile_c
    monkeypatch.setattr(integrator, "compile_c", lambda fn, objects: linked.append(objects) or compile_c(fn, objects))
    a, b = (np.asarray(build_integrator(s, 1.5, 1e-3, 0.01)(x0, p)[0]) for s in (system, plain))
    later = sample_lanes(system, 1e-3, 10, integrator._steady(system))
    assert later is not None and later.object in linked[0] and later.object not in linked[1]
    assert len(linked[0]) == len(linked[1]) + 1  # the plain lanes and the angles' in both
    scale = np.maximum(np.ptp(b, axis=1, keepdims=True), 1e-9)
    assert np.max(np.abs(a - b) / scale) <= 1e-12
