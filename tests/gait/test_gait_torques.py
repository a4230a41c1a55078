"""Torques of a gait: against Pinocchio's RNEA (water off), batching, the hydro split.

Pinocchio chain: :func:`symfish.reference.pinocchio_chain` (root joints PX, PY,
RZ, then the DH joints; link inertias after the whole DH row).
"""

from __future__ import annotations

import numpy as np
import pytest

from symfish.compile.build import build_dynamics
from symfish.gait import gait_torques, prescribed_states, solve_gait
from symfish.infra.errors import GaitError
from symfish.reference.pinocchio import pinocchio_chain
from symfish.water.hydro import HydroOptions

pin = pytest.importorskip("pinocchio")


@pytest.fixture(scope="module")
def gait(model, cubic):
    return solve_gait(model, cubic, rate_hz=200.0, method="closed-form")


def test_torques_match_pinocchio_with_water_off(model, gait):
    dry = build_dynamics(model, water=False)
    U = 0.15
    torques = gait_torques(model, gait, forward_speed_m_s=U, hydro=False, dynamics=dry)
    pm = pinocchio_chain(model)
    data = pm.createData()
    q, dq, ddq = prescribed_states(gait, 3, U)
    ref = np.array([pin.rnea(pm, data, q[:, k], dq[:, k], ddq[:, k]) for k in range(gait.n_samples)])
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
    drag_only = gait_torques(
        model, gait, forward_speed_m_s=0.15, hydro=HydroOptions(trailing_edge=False, friction=False)
    )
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
