"""Servo-driven 6-DOF swims by articulated bodies (issue 22 item 4): the same dynamics as D.

``forward_dynamics_body`` inverts ``inverse_dynamics_body`` (to rounding) and equals the
factorised head-frame ``D(q₀)``; the torque-mode right-hand side built on it satisfies the
world-frame equations of motion ``D(q) q̈ + bias(q, q̇) = Q(q, q̇) + (0, τ)`` (world-frame
D, bias and ``build_hydro``'s water: an independent form) to 1e-10, with the model's own
link water and with a caller's ``hydro``, and a swim equals the coefficient-input swim
(which still factorises D) to 1e-9.
"""

from __future__ import annotations

import numpy as np
import pytest

from symfish.compile.build import build_dynamics
from symfish.model import load_model
from symfish.swim.compose import compose_swim
from symfish.swim.motion import wave_joint_motion
from symfish.swim.simulate import simulate
from symfish.swim.spec import SwimSpec
from symfish.water.hydro import build_hydro
from symfish.waves import wave_for


@pytest.fixture(scope="module")
def fish3d():
    model = load_model("paper_fish_3d")
    return model, build_dynamics(model)


def test_forward_dynamics_body_inverts_the_rnea_and_equals_d(fish3d) -> None:
    _model, dyn = fish3d
    rng = np.random.default_rng(3)
    nj = dyn.n_q - 6
    for _ in range(5):
        qj, u, tau = rng.uniform(-0.8, 0.8, nj), rng.normal(size=6 + nj), rng.normal(size=nj)
        up = rng.normal(size=3)
        up /= np.linalg.norm(up)
        w, fu = 0.1 * rng.normal(size=(6, nj + 1)), 0.1 * rng.normal(size=6 + nj)
        du = np.asarray(dyn.forward_dynamics_body(qj, u, tau, up, w, fu)).ravel()
        rhs = np.r_[np.zeros(6), tau] + fu
        lhs = np.asarray(dyn.inverse_dynamics_body(qj, u, du, up, w)[0]).ravel()
        assert np.abs(lhs - rhs).max() <= 1e-12 * max(1.0, np.abs(rhs).max())
        D0 = np.asarray(dyn.mass_matrix(np.r_[np.zeros(6), qj]))
        b = np.asarray(dyn.inverse_dynamics_body(qj, u, np.zeros(6 + nj), up, w)[0]).ravel()
        assert np.abs(du - np.linalg.solve(D0, rhs - b)).max() <= 1e-11 * np.abs(du).max()


@pytest.mark.parametrize("own_water", [True, False])
def test_torque_rhs_satisfies_the_world_frame_equations(fish3d, own_water: bool) -> None:
    model, dyn = fish3d
    hydro = build_hydro(model, dyn)
    system = compose_swim(
        SwimSpec(model, dyn, wave_joint_motion(model, "helical"), mode="torque", hydro=None if own_water else hydro)
    )
    p = wave_for(model.body_length_m, "helical", {"handedness": 1.0}).p
    rng = np.random.default_rng(11)
    nq, s = dyn.n_q, system.output_slices
    for _ in range(5):
        x = np.r_[rng.uniform(0, 3), rng.normal(size=2 * nq)]
        x[5] = rng.uniform(-1.2, 1.2)  # pitch away from the Euler singularity
        ddq = np.asarray(system.functions["rhs"](x, p)).ravel()[1 + nq : 1 + 2 * nq]
        tau = np.asarray(system.functions["output"](x, p)).ravel()[s["tau"]]
        q, dq = x[1 : 1 + nq], x[1 + nq :]
        lhs = np.asarray(dyn.mass_matrix(q)) @ ddq + np.asarray(dyn.bias(q, dq)).ravel()
        rhs = np.asarray(hydro(q, dq)).ravel() + np.r_[np.zeros(6), tau]
        assert np.abs(lhs - rhs).max() <= 1e-10 * max(1.0, np.abs(rhs).max())


def test_swim_equals_the_factorised_d_swim(fish3d) -> None:
    """The coefficient-input system at the file's coefficients still solves with D(q₀)."""
    model, dyn = fish3d
    motion = wave_joint_motion(model, "helical")
    p = wave_for(model.body_length_m, "helical", {"handedness": 1.0}).p
    aba = simulate(compose_swim(SwimSpec(model, dyn, motion, mode="torque")), p, 1.0, method="rk4")
    ldl = simulate(compose_swim(SwimSpec(model, dyn, motion, mode="torque", coefficients=True)), p, 1.0, method="rk4")
    assert np.abs(aba.q - ldl.q).max() <= 1e-9 and np.abs(aba.tau - ldl.tau).max() <= 1e-9
