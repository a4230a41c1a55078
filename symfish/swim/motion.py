"""Joint motion sources for the swimmer: wave → ``joint_motion(t, p) → (q, dq, ddq)``.

:func:`wave_joint_motion` uses the gait stage's chain fit
(:func:`symfish.gait.motion.build_joint_motion`, ``method="chain"``) or a cheaper
fit with the same signature: joints at the fixed
stations ``x_i`` (cumulative link lengths from the nose), the head held on the
body axis with joint 1 at ``(ℓ_head, 0)`` as in :mod:`symfish.gait.chain`,
later joints at ``y_i = h(x_i)``, segment angles from the chords
``φ_i = atan2(y_{i+1} − y_i, ℓ_i)`` and ``q_i = φ_i − φ_{i−1}``. It differs
from the chain fit (joints on the midline at exact segment length) at second
order in the body slope (≈ 1.5 % of the joint amplitude at a 0.06 L tail
amplitude, 5 % at 0.12 L), and costs ~20× fewer operations, which is what makes a 60 s,
1 ms-step swim run in under 0.1 s; ``method="chain"`` selects the fit.

A model with pitch joints (``FishModel.joint_kinds``, e.g. ``paper_fish_3d``)
takes the 3-D versions of both fits (:mod:`symfish.gait.motion3d`), for
planar and 3-D families alike: the Function gives all joints in model order,
and a planar family leaves the pitch joints at 0. A yaw-only model and a 3-D
family is a GaitError (its joints cannot follow h_z).

:func:`scaled_family` (:mod:`symfish.waves.scaled`, re-exported here) registers
a copy of a family with an extra ``gain`` parameter multiplying ``h`` — used to
give every family the same tail amplitude in a comparison — and :func:`ramped` multiplies a motion by a
C³ smoother-step ramp ``r(t)`` over ``ramp_s`` seconds so a swim starts from
rest without an impulsive start.
"""

from __future__ import annotations

import casadi as ca
import numpy as np

from symfish.gait.chord3d import chord_spatial_motion
from symfish.gait.dimension import spatial_fit_needed
from symfish.gait.motion import build_joint_motion
from symfish.infra.errors import BadValue, GaitError
from symfish.model.fish import FishModel
from symfish.waves import get_family, make_wave
from symfish.waves.scaled import scaled_family

__all__ = ["wave_joint_motion", "chord_joint_motion", "scaled_family", "ramped", "tail_amplitude", "METHODS"]

#: The wave → joints fits of :func:`wave_joint_motion`.
METHODS = ("chord", "chain")


def chord_joint_motion(model: FishModel, family: str, direction: str = "tailward") -> ca.Function:
    """The chord fit's "joint_motion" ``(t, p) → (q, dq, ddq)`` (rad, rad/s, rad/s²).

    A model with pitch joints takes the 3-D chord fit
    (:func:`symfish.gait.chord3d.chord_spatial_motion`).
    """
    spatial = spatial_fit_needed(model, family)
    if spatial is not None:
        return chord_spatial_motion(spatial, family, model.body_length_m, direction)
    fam = get_family(family)
    t, p = ca.SX.sym("t"), ca.SX.sym("p", len(fam.param_names))
    L = model.body_length_m
    stations = [model.links[0].length_m]
    for link in model.links[1:]:
        stations.append(stations[-1] + link.length_m)
    h = [ca.SX(0.0)] + [fam.expr(ca.SX(x), t, p, L, direction) for x in stations[1:]]
    phi_prev, q = 0.0, []
    for i, link in enumerate(model.links[1:]):
        phi = ca.atan2(h[i + 1] - h[i], link.length_m)
        q.append(phi - phi_prev)
        phi_prev = phi
    qv = ca.vertcat(*q)
    dq = ca.jtimes(qv, t, ca.SX(1))
    ddq = ca.jtimes(dq, t, ca.SX(1))
    return ca.Function("joint_motion", [t, p], [qv, dq, ddq], ["t", "p"], ["q", "dq", "ddq"])


def wave_joint_motion(model: FishModel, family: str, direction: str = "tailward", method: str = "chord") -> ca.Function:
    """Joint motion ``(t, p) → (q, dq, ddq)`` (rad, rad/s, rad/s²) of every joint for a wave.

    ``method="chord"`` (fast) or ``"chain"`` (the gait stage's fit); ``p``
    the family's parameters in ``param_names`` order.
    """
    if method not in METHODS:
        raise GaitError("unknown wave → joints fit", [BadValue("method", method, f"one of {METHODS}")])
    if method == "chord":
        return chord_joint_motion(model, family, direction)
    return build_joint_motion(model, family, L=model.body_length_m, direction=direction)


def tail_amplitude(family: str, params: dict[str, float], L: float, periods: float = 2.0) -> float:
    """Peak |h(L, t)| (m; the norm of (h_y, h_z) for a 3-D wave) over ``periods`` periods (512 samples)."""
    wave = make_wave(family, L=L, **params)
    f = wave.frequency_hz or 1.0  # a family without a frequency: 2 s
    t = np.linspace(0.0, periods / f, 512)
    h_y, h_z = wave.components(np.full_like(t, L), t)
    return float(np.max(np.hypot(h_y, h_z)))


def ramped(motion: ca.Function, ramp_s: float) -> ca.Function:
    """``motion`` times ``r(t) = 35s⁴ − 84s⁵ + 70s⁶ − 20s⁷``, ``s = clip(t/ramp_s, 0, 1)``.

    A C³ ramp: its third derivative vanishes at both ends, so the joint
    accelerations stay C¹ in t and a swim's cost has no kink in the duration
    when a step lands on the end of the ramp (the optimiser differentiates it).
    """
    if ramp_s <= 0:
        return motion
    t, p = ca.SX.sym("t"), ca.SX.sym("p", motion.size1_in(1))
    q, dq, ddq = motion(t, p)
    s = ca.fmin(ca.fmax(t / ramp_s, 0), 1)
    r = s**4 * (35 - 84 * s + 70 * s**2 - 20 * s**3)
    r1 = 140 * s**3 * (1 - s) ** 3 / ramp_s
    r2 = 420 * s**2 * (1 - s) ** 2 * (1 - 2 * s) / ramp_s**2
    outs = [r * q, r1 * q + r * dq, r2 * q + 2 * r1 * dq + r * ddq]
    return ca.Function("joint_motion", [t, p], outs, ["t", "p"], ["q", "dq", "ddq"])
