"""Torques of a gait: against Pinocchio's RNEA (water off), batching, the hydro split.

Pinocchio chain: root joints PX, PY, RZ; revolute RZ joint i placed in joint
i-1's frame at ``F_{i-1} · Rz(θ0_i)`` (``F`` = the fixed part ``Tz(d) Tx(a)
Rx(α)`` of a DH row, identity before joint 1); link i's inertia, given in DH
frame i (after the whole row), is attached to joint i through ``F_i``.
"""

from __future__ import annotations

import numpy as np
import pytest

from symfish.compile.build import build_dynamics
from symfish.errors import GaitError
from symfish.gait import gait_torques, prescribed_states, solve_gait
from symfish.hydro import HydroOptions

pin = pytest.importorskip("pinocchio")


def _rz(a: float) -> np.ndarray:
    c, s = np.cos(a), np.sin(a)
    return np.array([[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]])


def _rx(a: float) -> np.ndarray:
    c, s = np.cos(a), np.sin(a)
    return np.array([[1.0, 0.0, 0.0], [0.0, c, -s], [0.0, s, c]])


def _inertia(link) -> pin.Inertia:
    ixx, iyy, izz, ixy, ixz, iyz = link.inertia_kg_m2
    inertia = np.array([[ixx, ixy, ixz], [ixy, iyy, iyz], [ixz, iyz, izz]])
    return pin.Inertia(link.mass_kg, np.array(link.com_m), inertia)


def pinocchio_planar_chain(model) -> pin.Model:
    pm = pin.Model()
    pm.gravity.linear = np.array([0.0, 0.0, -model.water.gravity_m_s2])
    parent = 0
    for k, jm in enumerate([pin.JointModelPX(), pin.JointModelPY(), pin.JointModelRZ()]):
        parent = pm.addJoint(parent, jm, pin.SE3.Identity(), f"root{k}")
    pm.appendBodyToJoint(parent, _inertia(model.links[0]), pin.SE3.Identity())
    previous = pin.SE3.Identity()
    for i, joint in enumerate(model.joints):
        placement = previous * pin.SE3(_rz(joint.theta_offset_rad), np.zeros(3))
        parent = pm.addJoint(parent, pin.JointModelRZ(), placement, joint.name)
        fixed = pin.SE3(_rx(joint.alpha_rad), np.array([joint.a_m, 0.0, joint.d_m]))
        pm.appendBodyToJoint(parent, _inertia(model.links[i + 1]), fixed)
        previous = fixed
    return pm


@pytest.fixture(scope="module")
def gait(model, cubic):
    return solve_gait(model, cubic, rate_hz=200.0, method="closed-form")


def test_torques_match_pinocchio_with_water_off(model, gait):
    dry = build_dynamics(model, water=False)
    U = 0.15
    torques = gait_torques(model, gait, forward_speed_m_s=U, hydro=False, dynamics=dry)
    pm = pinocchio_planar_chain(model)
    data = pm.createData()
    q, dq, ddq = prescribed_states(gait, 3, U)
    ref = np.array([pin.rnea(pm, data, q[:, k], dq[:, k], ddq[:, k])
                    for k in range(gait.n_samples)])
    assert np.abs(torques.tau - ref[:, 3:]).max() <= 1e-9
    assert np.abs(torques.base_force - ref[:, :3]).max() <= 1e-9
    # the mass matrix too (Pinocchio's CRBA fills only the upper triangle)
    k = gait.n_samples // 3
    M = pin.crba(pm, data, q[:, k])
    M = np.triu(M) + np.triu(M, 1).T
    assert np.abs(np.asarray(dry.mass_matrix(q[:, k])) - M).max() <= 1e-9


def test_batched_equals_per_sample(model, gait):
    torques = gait_torques(model, gait, forward_speed_m_s=0.1)
    dyn = build_dynamics(model)
    q, dq, ddq = prescribed_states(gait, dyn.n_base, 0.1)
    k = 17
    one = np.asarray(dyn.inverse_dynamics(q[:, k], dq[:, k], ddq[:, k])).ravel()
    assert np.allclose(torques.tau_inertial[k], one[3:], rtol=0, atol=1e-12)
    assert np.allclose(torques.tau, torques.tau_inertial + torques.tau_hydro, atol=1e-12)


def test_hydro_switches(model, gait):
    none = gait_torques(model, gait, forward_speed_m_s=0.15, hydro=False)
    assert not none.hydro and np.abs(none.tau_hydro).max() == 0.0
    drag_only = gait_torques(model, gait, forward_speed_m_s=0.15,
                             hydro=HydroOptions(trailing_edge=False, friction=False))
    full = gait_torques(model, gait, forward_speed_m_s=0.15)
    assert np.abs(drag_only.tau_hydro).max() > 0.0
    assert not np.allclose(drag_only.tau, full.tau)
    assert np.allclose(none.tau_inertial, full.tau_inertial, atol=1e-12)
    assert full.peak_N_m.shape == (2,) and np.isfinite(full.tau).all()


def test_bad_input(model, gait, cubic):
    with pytest.raises(GaitError, match="forward_speed_m_s"):
        gait_torques(model, gait, forward_speed_m_s=float("inf"))
    from symfish.model import load_model

    other = load_model("fish_4link")
    with pytest.raises(GaitError, match="does not belong"):
        gait_torques(other, gait)


def test_six_dof_base_gives_the_planar_torques(model, cubic):
    import tomllib

    from symfish.model import bundled_model_path, parse_model

    data = tomllib.loads(bundled_model_path("paper_fish").read_text())
    data["model"]["base"] = "6dof"
    spatial = parse_model(data)
    gait = solve_gait(model, cubic, rate_hz=100.0)
    gait6 = solve_gait(spatial, cubic, rate_hz=100.0)
    planar = gait_torques(model, gait, forward_speed_m_s=0.15)
    six = gait_torques(spatial, gait6, forward_speed_m_s=0.15)
    assert six.base_force.shape == (gait.n_samples, 6)
    assert np.abs(six.tau - planar.tau).max() <= 1e-12
