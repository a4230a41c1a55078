"""Recursive Newton–Euler inverse dynamics written directly in CasADi SX.

An independent second derivation of ``inverse_dynamics`` (no SymEngine, no
Lagrangian): spatial vectors ``(ω, v)`` in each link's own DH frame, about its
origin (Featherstone's conventions, angular part first).

* The base is a chain of massless joints: PX, PY, RZ (planar) or PX, PY, PZ,
  RZ, RY, RX (6-DOF, ``R = Rz(ψ) Ry(θ) Rx(φ)``), then the head (frame 0).
  :func:`rnea_body_chain` is the 6-DOF chain's other form: the passes start
  at the head, given its twist and acceleration in its own frame and world up
  there, with external wrenches on every link (the water's) and the links'
  twists as a second output.
* DH joint i maps frame i-1 to frame i by ``Rz(θ0_i + q_i) Tz(d_i) Tx(a_i)
  Rx(α_i)``; its motion subspace in frame i is constant:
  ``S = (0, sin α, cos α, 0, a cos α, −a sin α)``.
* Each link carries a constant 6×6 spatial inertia in its frame: the rigid
  body (mass at the COM, rotational inertia about the COM) plus, with
  ``water=True``, the entrained water (added mass ``(0, m_y, m_z)`` at the
  geometric centre along the link axes and added inertia ``(I_x, I_y, I_z)``,
  :func:`symfish.derive.params.entrained_water`). Because ``M`` is constant in the
  body frame the Newton–Euler (Kirchhoff) equation ``f = M a + v ×* M v``
  holds for the non-rigid water inertia too.
* Gravity minus buoyancy, ``w_i = g (m_i − ρ V_i)`` (``g m_i`` without water),
  pulls each COM along world −z; buoyancy acting at the centre of buoyancy
  instead adds the couple ``b_i × (B_i up)`` (``B_i = ρ g V_i``, ``b_i`` the
  centre of buoyancy minus the COM), as in :mod:`symfish.derive.dynamics`.

Parameters are baked in as numbers, so CasADi folds every constant; the
result is about 2–3× smaller than the AD of the Lagrangian.
"""

from __future__ import annotations

from collections.abc import Sequence

import casadi as ca
import numpy as np

from symfish.compile.rnea_planar import is_level_planar, planar_tau
from symfish.compile.spatial_algebra import (
    _BASES,
    Body,
    DHRow,
    Joint,
    LinkBody,
    _body_force,
    _dh_joints,
    _joints,
    _motion_cross,
    _to_child,
    _to_parent,
)
from symfish.derive.params import entrained_water, net_weight
from symfish.infra.errors import DerivationError
from symfish.model.fish import FishModel

__all__ = ["build_rnea", "model_chain", "rnea_body_chain", "rnea_chain", "rnea_tau", "spatial_inertia"]


def model_chain(model: FishModel, water: bool = True) -> tuple[list[DHRow], list[LinkBody]]:
    """The model's DH rows (one per joint) and link bodies (head first; ``water=False``: dry)."""
    g, rho = model.water.gravity_m_s2, model.water.density_kg_m3
    dh = [(j.theta_offset_rad, j.d_m, j.a_m, j.alpha_rad) for j in model.joints]
    bodies = []
    for i, link in enumerate(model.links):
        ixx, iyy, izz, ixy, ixz, iyz = link.inertia_kg_m2
        w = entrained_water(model, i) if water else None
        madd = (w.mass_x, w.mass_y, w.mass_z) if w else (0.0, 0.0, 0.0)
        iadd = (w.inertia_x, w.inertia_y, w.inertia_z) if w else (0.0, 0.0, 0.0)
        offset = tuple(b - c for b, c in zip(link.buoyancy_centre, link.com_m, strict=True))
        bodies.append(
            LinkBody(
                link.mass_kg,
                tuple(link.com_m),
                np.array([[ixx, ixy, ixz], [ixy, iyy, iyz], [ixz, iyz, izz]]),
                tuple(link.centre_m),
                madd,
                iadd,
                net_weight(model, i, water),
                g * rho * link.volume_m3 if water else 0.0,
                offset if water else (0.0, 0.0, 0.0),
            )
        )
    return dh, bodies


def spatial_inertia(model: FishModel, link_index: int, water: bool = True) -> np.ndarray:
    """Constant 6×6 spatial inertia of one link (+ its water) in its DH frame (SI).

    Ordered (angular, linear) about the frame origin: ``f = M a`` for a body at rest.
    """
    return model_chain(model, water)[1][link_index].spatial_inertia


def rnea_tau(joints: list[Joint], bodies: list[Body], dq: ca.SX, ddq: ca.SX) -> ca.SX:
    """The recursive Newton–Euler passes: generalised forces τ (N, N·m) of a chain.

    ``joints[k] = (R, p, S)``: rotation and position of joint k's frame in its
    parent's, and its motion axis (6, angular first); ``bodies[k] = (M, com,
    weight, offset, buoyancy)``: the 6×6 spatial inertia at the frame origin, the COM
    (m) where the weight (N, along world −z) acts, the centre of buoyancy minus the
    COM (m) and the buoyancy (N, up) whose couple that offset gives, or None for a
    massless joint.
    """
    return _passes(joints, bodies, dq, ddq, ca.SX.zeros(6), ca.SX.zeros(6), ca.SX([0.0, 0.0, 1.0]))[0]


def _passes(
    joints: list[Joint],
    bodies: list[Body],
    dq: ca.SX,
    ddq: ca.SX,
    v: ca.SX,
    a: ca.SX,
    up: ca.SX,
    root: Body = None,
    external: list[ca.SX] | None = None,
) -> tuple[ca.SX, ca.SX, list[ca.SX]]:
    """Both passes from a root moving with twist ``v``, acceleration ``a`` (its frame), world up ``up``.

    ``root`` (a body or None) rides on the root frame itself; ``external`` (root
    first, then one per joint) are wrenches (n, f) applied to the bodies at their
    frame origins, in their frames. Returns τ of every joint, the wrench (n, f)
    the root must exert on its own frame, and the twists (root first).
    """
    nq = len(joints)
    external = external or [None] * (nq + 1)

    def net(body: Body, v: ca.SX, a: ca.SX, up: ca.SX, w: ca.SX | None) -> ca.SX:
        f = _body_force(body, v, a, up)
        return f if w is None else f - w

    root_force, forces, twists = net(root, v, a, up, external[0]), [], [v]
    for k, ((R, p, S), body) in enumerate(zip(joints, bodies, strict=True)):
        axis = ca.SX(ca.DM(S))
        v = _to_child(R, p, v) + axis * dq[k]
        a = _to_child(R, p, a) + axis * ddq[k] + _motion_cross(v, axis * dq[k])
        up = R.T @ up
        forces.append(net(body, v, a, up, external[k + 1]))
        twists.append(v)
    tau = [None] * nq
    for k in range(nq - 1, -1, -1):
        R, p, S = joints[k]
        tau[k] = ca.dot(ca.SX(ca.DM(S)), forces[k])
        if k > 0:
            forces[k - 1] = forces[k - 1] + _to_parent(R, p, forces[k])
        else:
            root_force = root_force + _to_parent(R, p, forces[0])
    return ca.vertcat(*tau), root_force, twists


def rnea_chain(
    base: str, dh: Sequence[DHRow], bodies: Sequence[LinkBody], name: str = "inverse_dynamics_rnea"
) -> ca.Function:
    """``name(q, dq, ddq) → tau`` (N, N·m) of a chain given in numbers; q = base then joints.

    ``base``: "planar" or "6dof" (the massless base joints); ``dh``: one DH row
    per joint; ``bodies``: the head (carried by the last base joint) then one
    link per joint. The one chain assembly both :func:`build_rnea` (from a
    model file) and :func:`symfish.compile.functions.rnea_function` (from a
    derivation's parameters) use; a planar chain with vertical joint axes
    takes the in-plane passes of :mod:`symfish.compile.rnea_planar`.
    """
    if len(bodies) != len(dh) + 1:
        raise DerivationError(f"RNEA chain: {len(bodies)} bodies for {len(dh)} joints (need joints + 1)")
    n_base = len(_BASES[base])
    nq = n_base + len(dh)
    q, dq, ddq = ca.SX.sym("q", nq), ca.SX.sym("dq", nq), ca.SX.sym("ddq", nq)
    if is_level_planar(base, dh):  # the in-plane passes: the same τ with the zero terms left out
        return ca.Function(
            name,
            [q, dq, ddq],
            [planar_tau(dh, [b.spatial_inertia for b in bodies], q, dq, ddq)],
            ["q", "dq", "ddq"],
            ["tau"],
        )
    carried: list[Body] = [None] * (n_base - 1)
    carried += [
        (b.spatial_inertia, np.array(b.com_m), b.weight_N, np.array(b.buoyancy_offset_m), b.buoyancy_N) for b in bodies
    ]
    tau = rnea_tau(_joints(base, dh, q), carried, dq, ddq)
    return ca.Function(name, [q, dq, ddq], [tau], ["q", "dq", "ddq"], ["tau"])


def rnea_body_chain(
    dh: Sequence[DHRow], bodies: Sequence[LinkBody], name: str = "inverse_dynamics_body"
) -> ca.Function:
    """``name(qj, u, du, up, w) → (tau, twists)``: a 6-DOF chain's RNEA in the head's own frame.

    The head moves with body twist ``ν = (ω, v)`` (its frame's components), given
    in the level fish's generalised speeds ``u = (v, S ω, q̇_j)``, ``S ω =
    (ω_z, ω_y, ω_x)`` (:mod:`symfish.swim.base6`), ``du`` their time derivatives
    (``ν̇`` is the head's spatial acceleration in its frame), ``up`` world up in
    the head frame (``Rᵀ e_z``: gravity and buoyancy point along it), ``w``
    (6×(n+1), head first) external wrenches (n, f) on each link at its frame
    origin, in its frame (N·m, N; the water's, :func:`symfish.water.hydro.build_link_water`).
    ``tau`` (N, N·m) is ordered as ``u``: the force and the reordered moment
    ``S n`` the head needs, then the joints' τ; ``twists`` (6×(n+1)) every
    link's (ω, v) in its frame. With ``w = 0`` and ``u = G q̇``,
    ``du = G q̈ + Ġ q̇``, ``tau = G⁻ᵀ inverse_dynamics(q, q̇, q̈)`` at any pose.
    The joint transforms depend on ``qj`` alone, so a swim whose joints are
    prescribed shares them between the RK4 stages at one time.
    """
    if len(bodies) != len(dh) + 1:
        raise DerivationError(f"RNEA chain: {len(bodies)} bodies for {len(dh)} joints (need joints + 1)")
    nj = len(dh)
    qj, u, du, up = ca.SX.sym("qj", nj), ca.SX.sym("u", 6 + nj), ca.SX.sym("du", 6 + nj), ca.SX.sym("up", 3)
    w = ca.SX.sym("w", 6, nj + 1)

    def twist(x: ca.SX) -> ca.SX:
        return ca.vertcat(x[5], x[4], x[3], x[0], x[1], x[2])

    carried = [
        (b.spatial_inertia, np.array(b.com_m), b.weight_N, np.array(b.buoyancy_offset_m), b.buoyancy_N) for b in bodies
    ]
    tau, root, twists = _passes(
        _dh_joints(dh, qj),
        carried[1:],
        u[6:],
        du[6:],
        twist(u),
        twist(du),
        up,
        carried[0],
        [w[:, i] for i in range(nj + 1)],
    )
    out = ca.vertcat(root[3:], root[2], root[1], root[0], tau)
    return ca.Function(
        name, [qj, u, du, up, w], [out, ca.horzcat(*twists)], ["qj", "u", "du", "up", "w"], ["tau", "twists"]
    )


def build_rnea(model: FishModel, water: bool = True) -> ca.Function:
    """``inverse_dynamics_rnea(q, dq, ddq) → tau`` (SI; q = base then joints, ``Dynamics.names``).

    Same inputs, outputs and physics as ``Dynamics.inverse_dynamics`` from
    :func:`symfish.compile.build.build_dynamics` with the same ``water`` flag.
    """
    return rnea_chain(model.base, *model_chain(model, water))
