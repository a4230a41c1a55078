"""Compiled link poses and Jacobians against an independent numpy DH chain.

Poses: ``T_world_i = T_base · Π Rz(θ0_j + q_j) Tz(d_j) Tx(a_j) Rx(α_j)``,
COM/centre at ``T_world_i · com_i``; agreement 1e-13 m. Jacobians: the COM
Jacobian must equal the central finite difference of the COM positions
(step 1e-6, tolerance 1e-8 m per unit speed, i.e. well above the FD error
~1e-11 and far below any real mistake).
"""

from __future__ import annotations

import numpy as np
import pytest

from symfish.model import FishModel, load_model
from tests.helpers.derive import chain_model, compiled

CASES = [
    ("paper_fish", lambda: load_model("paper_fish")),
    ("planar3", lambda: chain_model(3, "planar", seed=71)),
    ("6dof2", lambda: chain_model(2, "6dof", seed=72)),
]


def _rot(axis: str, a: float) -> np.ndarray:
    c, s = np.cos(a), np.sin(a)
    if axis == "x":
        return np.array([[1, 0, 0], [0, c, -s], [0, s, c]])
    if axis == "y":
        return np.array([[c, 0, s], [0, 1, 0], [-s, 0, c]])
    return np.array([[c, -s, 0], [s, c, 0], [0, 0, 1]])


def _h(R: np.ndarray, p) -> np.ndarray:
    T = np.eye(4)
    T[:3, :3], T[:3, 3] = R, p
    return T


def reference_frames(model: FishModel, q: np.ndarray) -> list[np.ndarray]:
    """World transforms of frames 0..n, computed directly from the DH rows."""
    if model.base == "planar":
        T = _h(_rot("z", q[2]), [q[0], q[1], 0.0])
        nb = 3
    else:
        T = _h(_rot("z", q[3]) @ _rot("y", q[4]) @ _rot("x", q[5]), q[:3])
        nb = 6
    frames = [T]
    for i, j in enumerate(model.joints):
        row = (
            _h(_rot("z", j.theta_offset_rad + q[nb + i]), [0, 0, 0])
            @ _h(np.eye(3), [0, 0, j.d_m])
            @ _h(np.eye(3), [j.a_m, 0, 0])
            @ _h(_rot("x", j.alpha_rad), [0, 0, 0])
        )
        frames.append(frames[-1] @ row)
    return frames


@pytest.mark.parametrize(("name", "make"), CASES)
def test_link_poses_match_dh_chain(name, make) -> None:
    model = make()
    dyn = compiled(model)
    rng = np.random.default_rng(1)
    for _ in range(10):
        q = rng.uniform(-np.pi, np.pi, dyn.n_q)
        origin, rotation, com, centre = (np.array(x) for x in dyn.link_poses(q))
        for i, T in enumerate(reference_frames(model, q)):
            link = model.links[i]
            np.testing.assert_allclose(origin[:, i], T[:3, 3], atol=1e-13)
            np.testing.assert_allclose(rotation[:, 3 * i : 3 * i + 3], T[:3, :3], atol=1e-13)
            np.testing.assert_allclose(com[:, i], T[:3, :3] @ link.com_m + T[:3, 3], atol=1e-13)
            np.testing.assert_allclose(centre[:, i], T[:3, :3] @ link.centre_m + T[:3, 3], atol=1e-13)


def _com_jacobian_fd(dyn, q: np.ndarray, eps: float = 1e-6) -> np.ndarray:
    def com(qq):
        return np.array(dyn.link_poses(qq)[2]).T.ravel()  # link by link, x y z

    columns = [(com(q + eps * e) - com(q - eps * e)) / (2 * eps) for e in np.eye(dyn.n_q)]
    return np.column_stack(columns)


def test_com_jacobian_check_passes_on_symbolic_kinematics() -> None:
    """The symbolic Jv_com (before compilation) equals the FD of the compiled COM positions."""
    import symengine as se

    from symfish.derive import derive_dynamics

    model = load_model("paper_fish")
    sym = derive_dynamics(model)
    dyn = compiled(model)
    J = se.Lambdify(list(sym.kin.q), [e for Jv in sym.kin.Jv_com for e in Jv])
    q = np.random.default_rng(2).uniform(-1, 1, dyn.n_q)
    J_sym = np.asarray(J(q), dtype=float).reshape(-1, dyn.n_q)
    np.testing.assert_allclose(J_sym, _com_jacobian_fd(dyn, q), atol=1e-8)


@pytest.mark.parametrize(("name", "make"), CASES)
def test_compiled_com_jacobian_matches_finite_differences(name, make) -> None:
    dyn = compiled(make())
    q = np.random.default_rng(3).uniform(-1, 1, dyn.n_q)
    Jv_com = np.array(dyn.jacobians(q)[0])
    np.testing.assert_allclose(Jv_com, _com_jacobian_fd(dyn, q), atol=1e-8)


def test_compiled_angular_jacobian_of_a_horizontal_fish() -> None:
    model = load_model("paper_fish")
    dyn = compiled(model)
    q = np.array([0.1, 0.2, 0.3, -0.4, 0.5])
    Jw = np.array(dyn.jacobians(q)[1])
    expected = np.zeros((3 * len(model.links), dyn.n_q))
    for i in range(len(model.links)):
        expected[3 * i + 2, 2 : 3 + i] = 1.0  # z row: psi and joints 1..i
    np.testing.assert_allclose(Jw, expected, atol=1e-13)
