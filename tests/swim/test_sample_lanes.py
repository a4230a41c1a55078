"""A compiled RK4 swim computes a sample's time terms in one SIMD call (``integrator.sample_lanes``).

The swim with its terms from the lanes must be the swim whose steps compute their own (the build
without lanes: no GCC) to rounding, over the ramp and after it, planar and 6-DOF, prescribed and
servo-driven; every bundled RK4 swim gets the lanes where GCC is installed, and where they cannot
be built the swim is built without them.
"""

from __future__ import annotations

import dataclasses
import shutil

import numpy as np
import pytest

from symfish.infra.errors import CompileError
from symfish.swim import integrator
from symfish.swim.fish import SwimWave, build_fish, wave_params
from symfish.swim.integrator import build_integrator, sample_lanes
from symfish.waves import DEFAULT_WAVE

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


def test_the_lanes_hold_every_time_of_a_sample():
    fish = build_fish("paper_fish_3d", mode="prescribed")
    lanes = sample_lanes(fish.system, 1e-3, 10)
    assert lanes is not None
    p = fish.system.params(wave_params(fish.model, SwimWave(DEFAULT_WAVE.family, f_hz=1.1, tail_amplitude_L=0.1)))
    half, full = (np.asarray(T) for T in lanes.function(3.0, p))
    terms = integrator.time_split(fish.system).terms
    for i in range(10):
        for got, t in ((half[:, i], 3.0 + (i + 0.5) * 1e-3), (full[:, i], 3.0 + (i + 1) * 1e-3)):
            want = np.asarray(terms(t, p)).ravel()
            np.testing.assert_allclose(got, want, rtol=1e-13, atol=1e-13 * np.max(np.abs(want)))
