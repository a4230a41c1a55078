"""The controller's parameters are a named layout (issue 24 item 1): the simulator's vector, the
ODE's reading of it and the optimiser's copy all go by the names in symfish.swim.control."""

from __future__ import annotations

import casadi as ca
import pytest

from symfish.swim.control import (
    CONTROL_PARAMS,
    CONTROL_PARAMS_6DOF,
    HeadingController,
    control_params,
    control_sizes,
    control_vector,
    controller_rhs,
)


@pytest.mark.parametrize("n_base", [3, 6])
def test_vector_follows_the_names(n_base):
    ctrl = HeadingController(
        target_m=(1.0, 2.0, -0.5) if n_base == 6 else (1.0, 2.0),
        kp=3.0,
        ki=0.2,
        max_offset_rad=0.4,
        kp_pitch=0.9,
        ki_pitch=0.1,
        max_pitch_offset_rad=0.15,
    )
    named = dict(zip(control_params(n_base), ctrl.params(n_base), strict=True))
    assert named["target_x"] == 1.0 and named["target_y"] == 2.0 and named["kp"] == 3.0
    assert named["ki"] == 0.2 and named["max_offset"] == 0.4 and named["on"] == 1.0
    if n_base == 6:
        assert (named["target_z"], named["kp_pitch"], named["ki_pitch"], named["max_pitch_offset"]) == (
            -0.5,
            0.9,
            0.1,
            0.15,
        )
    assert control_sizes(n_base)[1] == len(control_params(n_base))
    assert control_vector(named, n_base) == ctrl.params(n_base)


def test_the_ode_reads_the_names():
    """k_p and the target reach the heading channel by name: a zero gain gives no offset command."""
    c, pos, psi = ca.DM([0.0, 0.0, 0.0, 0.0]), ca.DM([0.0, 0.0]), 0.0
    base = dict(zip(CONTROL_PARAMS, HeadingController(target_m=(0.0, 1.0)).params(3), strict=True))
    accel = [
        float(controller_rhs(HeadingController(), c, pos, psi, ca.DM(control_vector({**base, "kp": kp}, 3)))[0][3])
        for kp in (0.0, 4.0)
    ]
    assert accel[0] == 0.0 and accel[1] != 0.0
    assert CONTROL_PARAMS_6DOF[: len(CONTROL_PARAMS)] == CONTROL_PARAMS
