"""Recursive Newton–Euler inverse dynamics written directly in CasADi SX.

An independent second derivation of ``inverse_dynamics`` (no SymEngine, no
Lagrangian): spatial vectors ``(ω, v)`` in each link's own DH frame, about its
origin (Featherstone's conventions, angular part first).

* The base is a chain of massless joints: PX, PY, RZ (planar) or PX, PY, PZ,
  RZ, RY, RX (6-DOF, ``R = Rz(ψ) Ry(θ) Rx(φ)``), then the head (frame 0).
* DH joint i maps frame i-1 to frame i by ``Rz(θ0_i + q_i) Tz(d_i) Tx(a_i)
  Rx(α_i)``; its motion subspace in frame i is constant:
  ``S = (0, sin α, cos α, 0, a cos α, −a sin α)``.
* Each link carries a constant 6×6 spatial inertia in its frame: the rigid
  body (mass at the COM, rotational inertia about the COM) plus, with
  ``water=True``, the entrained water (added mass ``(0, m_a, m_a)`` at the
  geometric centre along the link axes and added inertia ``(0, I_a, I_a)``,
  :func:`symfish.derive.params.added_mass`). Because ``M`` is constant in the
  body frame the Newton–Euler (Kirchhoff) equation ``f = M a + v ×* M v``
  holds for the non-rigid water inertia too.
* Gravity minus buoyancy, ``w_i = g (m_i − ρ V_i)`` (``g m_i`` without water),
  pulls each COM along world −z, as in :mod:`symfish.derive.dynamics`.

Parameters are baked in as numbers, so CasADi folds every constant; the
result is about 2–3× smaller than the AD of the Lagrangian.
"""

from __future__ import annotations

import math

import casadi as ca
import numpy as np

from symfish.derive.params import added_mass
from symfish.errors import DerivationError
from symfish.model import FishModel

__all__ = ["build_rnea", "spatial_inertia"]

_AXES = {"X": 0, "Y": 1, "Z": 2}
_BASES = {"planar": ("PX", "PY", "RZ"), "6dof": ("PX", "PY", "PZ", "RZ", "RY", "RX")}


def _skew(c: np.ndarray) -> np.ndarray:
    return np.array([[0.0, -c[2], c[1]], [c[2], 0.0, -c[0]], [-c[1], c[0], 0.0]])


def _inertia_at(point: np.ndarray, rotational: np.ndarray, linear: np.ndarray) -> np.ndarray:
    """6×6 inertia of ``½ ωᵀ I ω + ½ v_pᵀ M v_p`` with ``v_p = v + ω × point``."""
    B = np.eye(6)
    B[3:, :3] = -_skew(point)
    return B.T @ np.block([[rotational, np.zeros((3, 3))], [np.zeros((3, 3)), linear]]) @ B


def spatial_inertia(model: FishModel, link_index: int, water: bool = True) -> np.ndarray:
    """Constant 6×6 spatial inertia of one link (+ its water) in its DH frame (SI).

    Ordered (angular, linear) about the frame origin: ``f = M a`` for a body at rest.
    """
    link = model.links[link_index]
    ixx, iyy, izz, ixy, ixz, iyz = link.inertia_kg_m2
    inertia = np.array([[ixx, ixy, ixz], [ixy, iyy, iyz], [ixz, iyz, izz]])
    M = _inertia_at(np.array(link.com_m), inertia, link.mass_kg * np.eye(3))
    if water:
        ma, ia = added_mass(model, link_index)
        M = M + _inertia_at(np.array(link.centre_m), np.diag([0.0, ia, ia]), np.diag([0.0, ma, ma]))
    return M


def _rot(axis: int, angle: ca.SX | float) -> ca.SX:
    c, s = ca.cos(angle), ca.sin(angle)
    i, j = (axis + 1) % 3, (axis + 2) % 3
    R = ca.SX.eye(3)
    R[i, i], R[i, j], R[j, i], R[j, j] = c, -s, s, c
    return R


def _cross(a: ca.SX, b: ca.SX) -> ca.SX:
    return ca.vertcat(a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2],
                      a[0] * b[1] - a[1] * b[0])


def _motion_cross(v: ca.SX, m: ca.SX) -> ca.SX:
    """``v ×m m`` for spatial motion vectors (ω, v)."""
    return ca.vertcat(_cross(v[:3], m[:3]), _cross(v[:3], m[3:]) + _cross(v[3:], m[:3]))


def _force_cross(v: ca.SX, f: ca.SX) -> ca.SX:
    """``v ×* f`` for a motion vector (ω, v) and a force vector (n, f)."""
    return ca.vertcat(_cross(v[:3], f[:3]) + _cross(v[3:], f[3:]), _cross(v[:3], f[3:]))


def _joints(model: FishModel, q: ca.SX) -> list[tuple[ca.SX, ca.SX, ca.DM]]:
    """Per joint: rotation R and offset p of the child frame in the parent, and S (child frame)."""
    out = []
    for k, kind in enumerate(_BASES[model.base]):
        axis, S = _AXES[kind[1]], np.zeros(6)
        if kind[0] == "P":
            p = ca.SX.zeros(3)
            p[axis] = q[k]
            S[3 + axis] = 1.0
            out.append((ca.SX.eye(3), p, S))
        else:
            S[axis] = 1.0
            out.append((_rot(axis, q[k]), ca.SX.zeros(3), S))
    for i, j in enumerate(model.joints):
        Rz = _rot(2, j.theta_offset_rad + q[model.n_base + i])
        R = Rz @ _rot(0, j.alpha_rad) if j.alpha_rad else Rz
        p = Rz @ ca.vertcat(j.a_m, 0.0, j.d_m)
        sa, cal = math.sin(j.alpha_rad), math.cos(j.alpha_rad)
        out.append((R, p, np.array([0.0, sa, cal, 0.0, j.a_m * cal, -j.a_m * sa])))
    return out


def _to_child(R: ca.SX, p: ca.SX, m: ca.SX) -> ca.SX:
    """Motion vector (ω, v) at the parent origin → child frame and origin."""
    w = R.T @ m[:3]
    return ca.vertcat(w, R.T @ (m[3:] + _cross(m[:3], p)))


def _to_parent(R: ca.SX, p: ca.SX, f: ca.SX) -> ca.SX:
    """Force vector (n, f) at the child origin → parent frame and origin."""
    lin = R @ f[3:]
    return ca.vertcat(R @ f[:3] + _cross(p, lin), lin)


def _link_inertias(model: FishModel, water: bool) -> list[tuple[np.ndarray, np.ndarray, float] | None]:
    """Per joint: the body it carries (6×6 inertia, COM, weight in N) or None (massless)."""
    g, rho = model.water.gravity_m_s2, model.water.density_kg_m3
    bodies: list[tuple[np.ndarray, np.ndarray, float] | None] = [None] * (model.n_base - 1)
    for i, link in enumerate(model.links):
        weight = g * (link.mass_kg - (rho * link.volume_m3 if water else 0.0))
        bodies.append((spatial_inertia(model, i, water), np.array(link.com_m), weight))
    return bodies


def _velocity_product(v: ca.SX, M: np.ndarray) -> ca.SX:
    """``v ×* (M v)`` for a spatial inertia whose linear block is diagonal (N, N·m).

    The linear part enters as the Munk term ``v × (diag(m) v) = (v₂v₃(m₃−m₂), …)``,
    so a pure translation of a rigid body (m₁ = m₂ = m₃) gives exactly zero, not
    rounding noise.
    """
    if np.count_nonzero(M[3:, 3:] - np.diag(np.diag(M[3:, 3:]))):
        raise DerivationError("RNEA needs a diagonal linear inertia block (link frame)")
    w, vl, m = v[:3], v[3:], np.diag(M[3:, 3:])
    f = ca.DM(ca.sparsify(ca.DM(M))) @ v
    munk = ca.vertcat(vl[1] * vl[2] * (m[2] - m[1]), vl[2] * vl[0] * (m[0] - m[2]),
                      vl[0] * vl[1] * (m[1] - m[0]))
    coupling = ca.DM(ca.sparsify(ca.DM(M[3:, :3]))) @ w  # linear force from ω
    return ca.vertcat(_cross(w, f[:3]) + _cross(vl, coupling) + munk, _cross(w, f[3:]))


Joint = tuple[ca.SX, ca.SX, np.ndarray]
Body = tuple[np.ndarray, np.ndarray, float] | None


def rnea_tau(joints: list[Joint], bodies: list[Body], dq: ca.SX, ddq: ca.SX) -> ca.SX:
    """The recursive Newton–Euler passes: generalised forces τ (N, N·m) of a chain.

    ``joints[k] = (R, p, S)``: rotation and position of joint k's frame in its
    parent's, and its motion axis (6, angular first); ``bodies[k] = (M, com,
    weight)``: the 6×6 spatial inertia at the frame origin, the COM (m) where the
    weight (N, along world −z) acts, or None for a massless joint.
    """
    nq = len(joints)
    v, a, up, forces = ca.SX.zeros(6), ca.SX.zeros(6), ca.SX([0.0, 0.0, 1.0]), []
    for k, ((R, p, S), body) in enumerate(zip(joints, bodies, strict=True)):
        axis = ca.SX(ca.DM(S))
        v = _to_child(R, p, v) + axis * dq[k]
        a = _to_child(R, p, a) + axis * ddq[k] + _motion_cross(v, axis * dq[k])
        up = R.T @ up
        if body is None:
            forces.append(ca.SX.zeros(6))
            continue
        M, com, weight = body
        gravity = -weight * up
        forces.append(ca.DM(ca.sparsify(ca.DM(M))) @ a + _velocity_product(v, M)
                      - ca.vertcat(_cross(ca.SX(ca.DM(com)), gravity), gravity))
    tau = [None] * nq
    for k in range(nq - 1, -1, -1):
        R, p, S = joints[k]
        tau[k] = ca.dot(ca.SX(ca.DM(S)), forces[k])
        if k > 0:
            forces[k - 1] = forces[k - 1] + _to_parent(R, p, forces[k])
    return ca.vertcat(*tau)


def build_rnea(model: FishModel, water: bool = True) -> ca.Function:
    """``inverse_dynamics_rnea(q, dq, ddq) → tau`` (SI; q = base then joints, ``Dynamics.names``).

    Same inputs, outputs and physics as ``Dynamics.inverse_dynamics`` from
    :func:`symfish.compile.build.build_dynamics` with the same ``water`` flag.
    """
    nq = model.n_q
    q, dq, ddq = ca.SX.sym("q", nq), ca.SX.sym("dq", nq), ca.SX.sym("ddq", nq)
    tau = rnea_tau(_joints(model, q), _link_inertias(model, water), dq, ddq)
    return ca.Function("inverse_dynamics_rnea", [q, dq, ddq], [tau], ["q", "dq", "ddq"], ["tau"])
