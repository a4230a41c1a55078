"""MJCF export against MuJoCo: ``mj_fullM`` equals symfish's water-off mass matrix.

Planar models: MuJoCo's coordinates (slide x, slide y, hinge z, joints) are
symfish's, so ``mj_fullM`` must equal ``D(q)`` and ``qfrc_bias`` the
water-off ``h + c`` (MuJoCo's fluid forces are passive forces, not bias) to
≤ 1e-10. 6-DOF models get a ``freejoint``: qpos holds the head's position and
the quaternion of ``Rz(ψ) Ry(θ) Rx(φ)``, and qvel the world linear velocity
and the body angular velocity ``ω_b = E(θ, φ) · (ψ̇, θ̇, φ̇)``; symfish's
``D = Jᵀ M_mj J`` with ``J = diag(I₃, E, I_n)``.
"""

from __future__ import annotations

import numpy as np
import pytest

from symfish.interop.frames import quat_of, rot_x, rot_y, rot_z
from symfish.interop.mjcf import mjcf_text, write_mjcf
from symfish.model import load_model
from tests.helpers.derive import chain_model
from tests.helpers.interop import random_states, relative, symfish_terms

mujoco = pytest.importorskip("mujoco")

RTOL = 1e-10
N_STATES = 30


def _euler_rate_map(theta: float, phi: float) -> np.ndarray:
    """Body angular velocity per (ψ̇, θ̇, φ̇) for R = Rz(ψ) Ry(θ) Rx(φ)."""
    Rx, Ry = rot_x(phi), rot_y(theta)
    ez, ey, ex = np.eye(3)[2], np.eye(3)[1], np.eye(3)[0]
    return np.column_stack([Rx.T @ Ry.T @ ez, Rx.T @ ey, ex])


def _mujoco_terms(m, d, model, q: np.ndarray, dq: np.ndarray) -> tuple[np.ndarray, np.ndarray | None]:
    """(D in symfish's coordinates, bias or None for the free joint)."""
    if model.base == "planar":
        d.qpos[:], d.qvel[:] = q, dq
    else:
        psi, theta, phi = q[3:6]
        d.qpos[:] = np.concatenate([q[:3], quat_of(rot_z(psi) @ rot_y(theta) @ rot_x(phi)), q[6:]])
    mujoco.mj_forward(m, d)
    M = np.zeros((m.nv, m.nv))
    mujoco.mj_fullM(m, d, M)  # MuJoCo ≥ 3.3 signature (m, d, dst)
    if model.base == "planar":
        return M, d.qfrc_bias.copy()
    J = np.eye(model.n_q)
    J[3:6, 3:6] = _euler_rate_map(q[4], q[5])
    return J.T @ M @ J, None


def worst_against_mujoco(model, seed: int) -> dict[str, float]:
    m = mujoco.MjModel.from_xml_string(mjcf_text(model))
    d = mujoco.MjData(m)
    assert m.nv == model.n_q
    worst = {"D": 0.0, "bias": 0.0} if model.base == "planar" else {"D": 0.0}
    for q, dq, ddq in random_states(model, N_STATES, seed):
        D, bias = _mujoco_terms(m, d, model, q, dq)
        ours = symfish_terms(model, q, dq, ddq)
        worst["D"] = max(worst["D"], relative(ours[0], D))
        if bias is not None:
            worst["bias"] = max(worst["bias"], relative(ours[1], bias))
    return worst


@pytest.mark.parametrize(("n", "base"), [(1, "planar"), (3, "planar"), (2, "6dof"), (3, "6dof")])
def test_random_chain_mjcf_matches_mujoco(n: int, base: str) -> None:
    worst = worst_against_mujoco(chain_model(n, base, seed=70 + n), seed=n)
    print(f"MJCF vs MuJoCo, {base} n={n}: {worst}")
    assert max(worst.values()) <= RTOL, worst


@pytest.mark.parametrize("name", ["paper_fish", "fish_4link"])
def test_bundled_fish_mjcf_matches_mujoco(name: str) -> None:
    worst = worst_against_mujoco(load_model(name), seed=5)
    print(f"MJCF vs MuJoCo, {name}: {worst}")
    assert max(worst.values()) <= RTOL, worst


def test_a_dropped_theta_offset_is_detected() -> None:
    """The comparison can fail: the same text with every body quaternion reset disagrees."""
    model = chain_model(2, "planar", seed=72)
    text = mjcf_text(model)
    for joint in model.joints:  # only the body placements carry θ0 (and α of the previous row)
        assert joint.theta_offset_rad != 0.0
    import re

    wrong = re.sub(r'(<body name="link\d" pos="[^"]*") quat="[^"]*"', r'\1 quat="1 0 0 0"', text)
    assert wrong != text
    m = mujoco.MjModel.from_xml_string(wrong)
    q, dq, ddq = next(random_states(model, 1, 0))
    D, _ = _mujoco_terms(m, mujoco.MjData(m), model, q, dq)
    assert relative(symfish_terms(model, q, dq, ddq)[0], D) > 1e-3


def test_mjcf_option_actuators_and_determinism(tmp_path) -> None:
    model = load_model("paper_fish")
    m = mujoco.MjModel.from_xml_path(str(write_mjcf(model, tmp_path / "fish.xml")))
    assert m.opt.density == model.water.density_kg_m3
    assert tuple(m.opt.gravity) == (0.0, 0.0, -model.water.gravity_m_s2)
    assert m.nu == model.n_joints
    limit = 0.5 * 1.108
    np.testing.assert_allclose(m.actuator_forcerange, [[-limit, limit]] * 2, rtol=1e-15)
    np.testing.assert_array_equal(m.actuator_ctrlrange, [[-0.9, 0.9]] * 2)
    np.testing.assert_array_equal(m.jnt_range[3:], [[-0.9, 0.9]] * 2)
    assert (tmp_path / "fish.xml").read_text() == mjcf_text(load_model("paper_fish"))
