"""The bundled model of the fishsim robot: README geometry, and a swim replaying a recording's body motion."""

from __future__ import annotations

import numpy as np
import pytest

from symfish.compile import compile_dynamics
from symfish.derive import derive_dynamics
from symfish.gait.chain import planar_chain
from symfish.markers import summarise
from symfish.markers.gait import fourier_motion, measured_gait
from symfish.model import load_model
from symfish.swim.compose import compose_swim
from symfish.swim.simulate import build_integrator
from symfish.swim.spec import SwimSpec

MODEL = load_model("srl_tendon_fish")


def test_geometry_follows_the_data_readme():
    chain = planar_chain(MODEL)
    hinges = chain.head_length_m + np.concatenate([[0.0], np.cumsum(chain.lengths_m[:-1])])
    assert np.allclose(hinges, [0.362, 0.391, 0.422, 0.453, 0.478], atol=1e-12)
    assert chain.length_m == pytest.approx(0.551)  # the fin tip, marker 8
    assert MODEL.links[0].mass_kg == pytest.approx(1.45)  # rigid front part
    assert MODEL.links[-1].span_m == pytest.approx(0.20)  # caudal fin span
    assert all(0.005 <= link.mass_kg <= 0.02 for link in MODEL.links[1:])


def test_swim_replays_the_measured_body_motion(fishsim):
    rec = fishsim["markers_f1_00.csv"]
    gait = measured_gait(rec, MODEL)
    system = compose_swim(SwimSpec(MODEL, compile_dynamics(derive_dynamics(MODEL)), fourier_motion(5, gait.order)))
    p = gait.params()
    x0 = np.asarray(system.functions["initial"](np.zeros(3), p)).ravel()
    x0[4] = summarise(rec).speed_m_s
    fn = build_integrator(system, 1.0, 1 / 120, 1 / 60, compiled=False)
    y = np.asarray(fn(x0, p)[0])
    q = y[system.output_slices["q"]]
    assert np.allclose(q[3:].T, gait.angles(np.arange(1, 61) / 60), atol=1e-12)  # the joints replay the series
    assert np.isfinite(y).all() and q[0, -1] > 0.05  # and the fish swims forward
