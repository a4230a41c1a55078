"""The CasADi joint_motion Function: equals the numeric closed form; AD derivatives vs FD."""

from __future__ import annotations

import math

import casadi as ca
import numpy as np
import pytest

from symfish.gait import build_joint_motion, evaluate_motion, fit_closed_form, sample_times
from symfish.infra.errors import GaitError
from symfish.waves import make_wave

FAMILIES = {
    "lh-cubic": {"c1": 0.05, "c2": 0.01736, "c3": 0.346, "k": 2 * math.pi / 0.45},
    "lh-quadratic": {"c1": 0.2, "c2": 0.01736, "k": 2 * math.pi / 0.5},
    "oscillating-sine": {"c1": 0.1, "c2": 0.2},
    "anguilliform": {"c1": 0.1, "c2": 0.3, "k": 2 * math.pi / 0.4},
    "nurb-norm-cubic": {"c1": 0.001, "c2": 0.01, "c3": 1.0, "k": 2 * math.pi / 0.45},
    "nurbs-cubic": {"k": 2 * math.pi / 0.45},
    "dirichlet": {"c1": 0.1, "c2": 0.1, "k": 2 * math.pi / 0.45, "N": 3},
    "sinc": {"c1": 0.1, "c2": 0.2, "k": 2 * math.pi / 0.45},
}
T = sample_times(1 / 1.1, 97.0)


@pytest.mark.parametrize("family", sorted(FAMILIES))
def test_motion_equals_closed_form(model, family):
    wave = make_wave(family, L=model.body_length_m, f=1.1, **FAMILIES[family])
    q, dq, ddq = evaluate_motion(build_joint_motion(model, wave), T, wave.p)
    assert np.isfinite(np.hstack([q, dq, ddq])).all()
    assert np.abs(q - fit_closed_form(model, wave, T)).max() <= 1e-6


@pytest.mark.parametrize("family", ["lh-cubic", "anguilliform", "nurbs-cubic"])
def test_time_derivatives_match_finite_differences(model, family):
    wave = make_wave(family, L=model.body_length_m, f=1.1, **FAMILIES[family])
    motion = build_joint_motion(model, wave)
    h = 1e-5
    for t in (0.0, 0.137, 0.5, 0.8):
        q0, dq0, ddq0 = (np.asarray(o).ravel() for o in motion(t, wave.p))
        qp, dqp, _ = (np.asarray(o).ravel() for o in motion(t + h, wave.p))
        qm, dqm, _ = (np.asarray(o).ravel() for o in motion(t - h, wave.p))
        assert np.allclose((qp - qm) / (2 * h), dq0, rtol=1e-6, atol=1e-6)
        assert np.allclose((dqp - dqm) / (2 * h), ddq0, rtol=1e-5, atol=1e-4)


def test_parameter_derivatives_match_finite_differences(model):
    wave = make_wave("lh-cubic", L=model.body_length_m, f=1.1, **FAMILIES["lh-cubic"])
    motion = build_joint_motion(model, wave)
    t, p = ca.MX.sym("t"), ca.MX.sym("p", wave.p.size)
    q = motion(t, p)[0]
    jac = ca.Function("dq_dp", [t, p], [ca.jacobian(q, p)])
    p0 = wave.p
    for tk in (0.1, 0.6):
        J = np.asarray(jac(tk, p0))
        for j in range(p0.size):
            step = 1e-6 * max(1.0, abs(p0[j]))
            e = np.zeros(p0.size)
            e[j] = step
            up, down = motion(tk, p0 + e)[0], motion(tk, p0 - e)[0]
            fd = (np.asarray(up) - np.asarray(down)) / (2 * step)
            assert np.allclose(fd.ravel(), J[:, j], rtol=1e-5, atol=1e-7)


@pytest.mark.parametrize("family", ["lh-cubic", "anguilliform"])
def test_chord_head_motion_equals_closed_form(model, family):
    wave = make_wave(family, L=model.body_length_m, f=1.1, **FAMILIES[family])
    motion = build_joint_motion(model, wave, head="chord")
    q, dq, _ = evaluate_motion(motion, T, wave.p)
    assert np.abs(q - fit_closed_form(model, wave, T, head="chord")).max() <= 1e-6
    h = 1e-6
    qp = evaluate_motion(motion, T + h, wave.p)[0]
    qm = evaluate_motion(motion, T - h, wave.p)[0]
    assert np.allclose((qp - qm) / (2 * h), dq, rtol=1e-5, atol=1e-5)


def test_motion_rejects_bad_input(model):
    wave = make_wave("lh-cubic", L=model.body_length_m, f=1.1, **FAMILIES["lh-cubic"])
    with pytest.raises(GaitError, match="newton_steps"):
        build_joint_motion(model, wave, newton_steps=0)
    with pytest.raises(GaitError, match="head"):
        build_joint_motion(model, wave, head="tail")
    motion = build_joint_motion(model, "lh-cubic")  # family name: the model's length
    with pytest.raises(GaitError, match="finite"):
        evaluate_motion(motion, [0.0, math.nan], wave.p)
    q = evaluate_motion(motion, T, wave.p)[0]
    assert np.abs(q - fit_closed_form(model, wave, T)).max() <= 1e-6
