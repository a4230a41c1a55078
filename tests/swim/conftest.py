"""Shared, module-scoped fixtures: the paper fish compiled once per session."""

from __future__ import annotations

import casadi as ca
import numpy as np
import pytest

from symfish.compile import compile_dynamics
from symfish.derive import derive_dynamics
from symfish.model import load_model
from symfish.swim.motion import chord_joint_motion, ramped, scaled_family


@pytest.fixture(scope="session")
def model():
    return load_model("paper_fish")


@pytest.fixture(scope="session")
def dyn(model):
    return compile_dynamics(derive_dynamics(model))


@pytest.fixture(scope="session")
def dry_dyn(model):
    return compile_dynamics(derive_dynamics(model, water=False))


@pytest.fixture(scope="session")
def no_hydro(dyn):
    q, dq = ca.SX.sym("q", dyn.n_q), ca.SX.sym("dq", dyn.n_q)
    return ca.Function("hydro_forces", [q, dq], [ca.SX.zeros(dyn.n_q)], ["q", "dq"], ["Q"])


@pytest.fixture(scope="session")
def motion(model):
    """Ramped Lighthill-quadratic joint motion, parameters (c1, c2, k, f, gain)."""
    return ramped(chord_joint_motion(model, scaled_family("lh-quadratic")), 0.5)


@pytest.fixture(scope="session")
def gait(model):
    """Paper coefficients ×10 (tail amplitude ≈ 0.06 L), λ = 0.95 L, 1.1 Hz."""
    L = model.body_length_m
    return np.array([0.002, 0.00835, 2 * np.pi / (0.95 * L), 1.1, 10.0])
