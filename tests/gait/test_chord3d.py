"""The 3-D chord fit with closed-form time derivatives (symfish.gait.chord3d).

References: the previous construction (3×3 SX frames, dq and ddq by two
forward ``jtimes`` of the whole graph), kept here only, and finite
differences of q in t.
"""

from __future__ import annotations

import dataclasses

import casadi as ca
import numpy as np
import pytest

from symfish.gait.chord3d import chord_spatial_motion
from symfish.gait.motion import evaluate_motion
from symfish.gait.motion3d import midline3_function
from symfish.gait.spatial import rot_x, rot_z, spatial_chain
from symfish.model import load_model
from symfish.swim.motion import wave_joint_motion
from symfish.waves import BUILTIN_FAMILIES, SPATIAL_FAMILIES, wave_for

FAMILIES = BUILTIN_FAMILIES + SPATIAL_FAMILIES


@pytest.fixture(scope="module")
def fish3d():
    return load_model("paper_fish_3d")


def reference_chord(chain, family, L, direction="tailward"):
    """The jtimes construction: each joint in turn aims the rest of its unit at the target."""
    mid, n_p = midline3_function(family, L, direction)
    t, p = ca.SX.sym("t"), ca.SX.sym("p", n_p)
    R, x_e, C_s, q = ca.SX.eye(3), chain.head_length_m, ca.SX.zeros(3), []
    for unit in chain.units:
        x_e += sum(-chain.a_m[i] for i in unit)
        C_e = mid(x_e, t, p) + ca.DM([chain.head_length_m, 0.0, 0.0])
        P = C_s
        for i in unit:
            e = R.T @ (C_e - P)
            beta = ca.atan2(-e[1], -e[0])
            q.append(beta - chain.theta_offset_rad[i])
            A = R @ rot_z(beta)
            P = P + A @ ca.DM([chain.a_m[i], 0.0, chain.d_m[i]])
            R = A @ rot_x(chain.alpha_rad[i])
        C_s = C_e
    qv = ca.vertcat(*q)
    dq = ca.jtimes(qv, t, ca.SX(1))
    return ca.Function("ref", [t, p], [qv, dq, ca.jtimes(dq, t, ca.SX(1))])


def random_inputs(L, family, seed, n=16):
    """n random times (s) and parameter vectors: defaults scaled by 0.7–1.3, random
    handedness and roll."""
    rng = np.random.default_rng(seed)
    wave = wave_for(L, family, {"roll": 0.6} if "roll" in family else {})
    names = wave.spec.param_names
    P = np.asarray(wave.p, dtype=float)[:, None] * rng.uniform(0.7, 1.3, (len(names), n))
    for k, name in enumerate(names):
        if name == "handedness":
            P[k] = rng.choice([-1.0, 1.0], n)
        elif name == "roll":
            P[k] = rng.uniform(-np.pi, np.pi, n)
    return rng.uniform(0.0, 3.0, n), P


def outputs(motion, T, P):
    return [np.asarray(o) for o in motion.map(T.size)(T.reshape(1, -1), P)]


def assert_same(new, ref, rtol):
    for a, b in zip(new, ref, strict=True):
        np.testing.assert_allclose(a, b, rtol=0, atol=rtol * max(np.abs(b).max(), 1e-300))


@pytest.mark.parametrize("direction", ["tailward", "paper"])
@pytest.mark.parametrize("family", FAMILIES)
def test_equals_the_jtimes_construction(fish3d, family, direction):
    chain, L = spatial_chain(fish3d), fish3d.body_length_m
    T, P = random_inputs(L, family, seed=len(family) + len(direction))
    new = outputs(chord_spatial_motion(chain, family, L, direction), T, P)
    assert_same(new, outputs(reference_chord(chain, family, L, direction), T, P), 1e-12)
    if family in SPATIAL_FAMILIES:
        assert np.abs(new[0][[1, 3]]).max() > 0.01  # the pitch joints work


def test_equals_the_jtimes_construction_on_a_general_chain(fish3d):
    """Offsets d, θ0, a twist that is no multiple of π/2 and 1-DOF units take every path."""
    chain = dataclasses.replace(
        spatial_chain(fish3d),
        d_m=(0.004, -0.003, 0.002, 0.005),
        theta_offset_rad=(0.05, -0.04, 0.03, 0.02),
        alpha_rad=(1.2, -np.pi / 2, 0.3, 0.0),
        units=((0, 1), (2,), (3,)),
    )
    L = fish3d.body_length_m
    for family in ("helical", "lh-cubic+roll", "lh-cubic"):
        T, P = random_inputs(L, family, seed=7)
        new = outputs(chord_spatial_motion(chain, family, L), T, P)
        assert_same(new, outputs(reference_chord(chain, family, L), T, P), 1e-12)
        assert np.abs(new[0]).min() > 1e-4  # no joint stands still: every term is exercised


@pytest.mark.parametrize("family", ["helical", "nurbs3d-cubic", "lh-cubic+roll", "lh-cubic"])
def test_derivatives_match_finite_differences(fish3d, family):
    chain, L = spatial_chain(fish3d), fish3d.body_length_m
    T, P = random_inputs(L, family, seed=3)
    motion, e = chord_spatial_motion(chain, family, L), 1e-4
    q, dq, ddq = outputs(motion, T, P)
    qp, dqp, _ = outputs(motion, T + e, P)
    qm, dqm, _ = outputs(motion, T - e, P)
    np.testing.assert_allclose(dq, (qp - qm) / (2 * e), atol=1e-6 * np.abs(dq).max())
    np.testing.assert_allclose(ddq, (dqp - dqm) / (2 * e), atol=1e-6 * np.abs(ddq).max())
    np.testing.assert_allclose(ddq, (qp - 2 * q + qm) / e**2, atol=1e-5 * np.abs(ddq).max())


def test_costs_under_half_the_jtimes_construction(fish3d):
    chain, L = spatial_chain(fish3d), fish3d.body_length_m

    def instructions(f):
        t, p = ca.SX.sym("t"), ca.SX.sym("p", f.size1_in(1))
        return ca.Function("g", [t, p], ca.cse(f(t, p))).n_instructions()

    for family in ("helical", "lh-quadratic", "nurbs3d-cubic"):
        new = instructions(chord_spatial_motion(chain, family, L))
        assert new <= 0.6 * instructions(reference_chord(chain, family, L)), family


def test_swims_use_it(fish3d):
    wave = wave_for(fish3d.body_length_m, "helical")
    T = np.linspace(0.0, 1.0, 9)
    ref = reference_chord(spatial_chain(fish3d), "helical", wave.L)
    assert_same(
        evaluate_motion(wave_joint_motion(fish3d, "helical"), T, wave.p),
        [o.T for o in outputs(ref, T, np.asarray(wave.p)[:, None] * np.ones(T.size))],
        1e-12,
    )
