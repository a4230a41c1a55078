"""What a swim reports per sample, as SX of its configuration, speeds and loads.

``t`` (s), ``q``, ``dq`` (m, rad; m/s, rad/s), joint torques ``tau`` (N·m),
hydrodynamic generalised forces ``Q`` (N, N·m), servo power ``Σ τ q̇_j`` (W),
water power ``Qᵀ q̇`` (W), centre of mass of the rigid fish ``com`` (m: x y for
a planar fish, x y z on a 6-DOF base), tail tip ``tip`` (m, the same columns)
and heading offset ``delta`` (rad, 0 without a controller).
"""

from __future__ import annotations

import casadi as ca
import numpy as np

from symfish.compile.functionset import Dynamics
from symfish.model.fish import FishModel

__all__ = ["com_rate", "fish_com", "output_rows", "position_rows", "row_slices"]


def position_rows(model: FishModel) -> int:
    """Rows of a position output: 2 (x, y) for a planar fish, 3 (x, y, z) on a 6-DOF base."""
    return 2 if model.base == "planar" else 3


def fish_com(model: FishModel, com: ca.SX) -> ca.SX:
    """Centre of mass (m) of the rigid fish from the per-link COM columns (3×(n+1)):
    (x, y) for a planar fish, (x, y, z) on a 6-DOF base."""
    masses = np.array([link.mass_kg for link in model.links])
    return (com[: position_rows(model), :] @ ca.DM(masses)) / masses.sum()


def com_rate(model: FishModel, dyn: Dynamics) -> ca.Function:
    """``(q, q̇) → d/dt com`` (m/s) of the rigid fish (for the depth controller)."""
    q, dq = ca.SX.sym("q", dyn.n_q), ca.SX.sym("dq", dyn.n_q)
    com = fish_com(model, dyn.link_poses(q)[2])
    return ca.Function("com_rate", [q, dq], [ca.jtimes(com, q, dq)], ["q", "dq"], ["com_rate"])


def output_rows(
    model: FishModel, dyn: Dynamics, t: ca.SX, q: ca.SX, dq: ca.SX, tau: ca.SX, Q: ca.SX, delta: ca.SX
) -> dict[str, ca.SX]:
    """The outputs of the module docstring, by name, in the order of a swim's ``y``."""
    nb = dyn.n_base
    _o, rot, com_links, centre = dyn.link_poses(q)
    tail = model.links[-1].wetted_m / 2  # the wetted part ends at the tip (model validation)
    rows = position_rows(model)
    tip = centre[:rows, -1] - rot[:rows, 3 * (len(model.links) - 1)] * tail
    return {
        "t": t,
        "q": q,
        "dq": dq,
        "tau": tau,
        "Q": Q,
        "servo_power": ca.dot(tau, dq[nb:]),
        "water_power": ca.dot(Q, dq),
        "com": fish_com(model, com_links),
        "tip": tip,
        "delta": delta,
    }


def row_slices(parts: dict[str, ca.SX]) -> dict[str, slice]:
    """Each output's rows in ``vertcat(*parts.values())``."""
    slices, start = {}, 0
    for k, v in parts.items():
        slices[k] = slice(start, start + v.numel())
        start += v.numel()
    return slices
